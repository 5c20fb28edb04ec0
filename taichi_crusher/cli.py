"""Command line: ``taichi-crusher run CONFIG``, ``taichi-crusher calibrate TESTS.csv``.

Every input is checked before any work starts; an error prints ``error: ...``
naming the problem and exits with status 2, leaving existing files alone.
"""
import argparse
import json
import sys

from . import __version__


def _run(args):
    from . import config as cfg
    try:
        conf = cfg.load_run_config(args.config)
    except cfg.ConfigError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    from . import settle
    from .simulation import SimulationError
    out = args.out or "out/settle"
    try:
        summary = settle.run(conf, out, progress=(lambda s: None) if args.quiet else print)
    except (SimulationError, ValueError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 1
    print(json.dumps(summary, indent=1))
    print(f"wrote {out}/timeseries.csv, {out}/balls.csv, {out}/config_resolved.yaml")
    return 0


def _calibrate(args):
    from . import calibrate
    return calibrate.run(args)


def parser():
    p = argparse.ArgumentParser(prog="taichi-crusher",
                                description="DEM cone crusher simulator on Taichi")
    p.add_argument("--version", action="version", version=f"%(prog)s {__version__}")
    sub = p.add_subparsers(dest="command", required=True)
    r = sub.add_parser("run", help="run one simulation from a YAML config",
                       description="Run one simulation from a YAML config and write CSV tables.")
    r.add_argument("config", help="YAML run config (see configs/)")
    r.add_argument("--out", help="output folder (default out/<scene>)")
    r.add_argument("--quiet", action="store_true", help="no progress lines")
    r.set_defaults(func=_run)
    c = sub.add_parser("calibrate", help="fit Weibull strengths to compression tests",
                       description="Weibull calibration from diametrical compression tests.")
    from . import calibrate
    calibrate.add_arguments(c)
    c.set_defaults(func=_calibrate)
    return p


def main(argv=None):
    args = parser().parse_args(argv)
    return args.func(args)


if __name__ == "__main__":
    sys.exit(main())
