"""Fill a sweep's output folder with the cases results/fidelity_memory has already run.

    python results/reuse_cases.py css --jobs 2       (results/css from results/fidelity_memory)

A case of configs/sweeps/<name>.yaml is the same case as a finished case of
results/fidelity_memory when their resolved configurations agree on every key but how the
kernels are scheduled (numerics.kernel_mode, numerics.threads), and both run the
serial kernels: the fidelity cases run kernel_mode serial, and a sweep case runs
serial when its mode is serial, or auto with one thread per process (``--jobs`` as
many as the cores: sweep.share_cores; with --jobs 1 on 2 cores nothing is reused).
Then the two runs step the same arithmetic on the same package (the one reduction
whose order follows the thread setting, the kinetic energy, is a diagnostic and the
settling test, which could differ only if it fell within round-off of its threshold),
and the sweep takes the finished case folder as it is (its
summary.csv keeps its own wall and CPU time) instead of running it again; `taichi-crusher
sweep --resume` runs the rest. Only when the source's README names the package commit
its cases ran with, or, for a folder of single cases (<source>/cases/<case>, each with
the run.md of a queue of single cases), when each case's run.md says "package identical
to <commit>", and taichi_crusher/ is the same in this checkout. --source may be given
more than once (the first source that has a case gives it). Writes
<out>/reused.csv (case, source folder, package commit) and prints one line per case
reused. Copies nothing into a folder that holds another
sweep (sweep_resolved.yaml differs) and never overwrites a case folder.
"""
import argparse
import glob
import os
import re
import shutil
import subprocess
import sys

import pandas as pd
import yaml

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
sys.path.insert(0, ROOT)
from taichi_crusher import config as cfg, sweep  # noqa: E402

SCHEDULING = ("kernel_mode", "threads")
#: --check's exit status for a folder made otherwise (1 is Python's for a traceback)
STALE = 3


def physics(data):
    """The resolved configuration without the kernel scheduling keys, as a comparable
    string."""
    full = cfg.to_dict(cfg.build(cfg.CrusherConfig, data))
    full["numerics"] = {k: v for k, v in full["numerics"].items() if k not in SCHEDULING}
    return yaml.safe_dump(full, sort_keys=True)


def serial_physics(data):
    """physics(data); None unless the case runs the serial kernels on the CPU throughout
    (auto on a GPU decides by size instead)."""
    n = cfg.to_dict(cfg.build(cfg.CrusherConfig, data))["numerics"]
    if not (n["arch"] == "cpu" and (n["kernel_mode"] == "serial" or
                                    (n["kernel_mode"] == "auto" and n["threads"] == 1))):
        return None
    return physics(data)


def made_otherwise(sweep_file, out):
    """The case folders under out whose config_resolved.yaml is not the case the sweep
    file resolves to now (kernel scheduling aside): a sweep_resolved.yaml names the base
    config's file, not what it holds, so a changed base (configs/fast.yaml) leaves the
    marker as it was while every case it made is another case."""
    sw = sweep.Sweep(sweep_file)
    wanted = {c["case"]: c["data"] for c in sw.cases}
    stale = []
    for path in sorted(glob.glob(os.path.join(out, "cases", "*", "config_resolved.yaml"))):
        case = os.path.basename(os.path.dirname(path))
        with open(path) as fh:
            data = yaml.safe_load(fh)
        try:
            same = case in wanted and physics(data) == physics(wanted[case])
        except cfg.ConfigError:           # a case of an older configuration schema
            same = False
        if not same:
            stale.append(case)
    return stale


def finished_cases(source):
    """{physics key: case folder} of the finished, not failed, serial cases under source."""
    found = {}
    paths = (glob.glob(os.path.join(source, "cases", "*", "summary.csv"))
             + glob.glob(os.path.join(source, "*", "cases", "*", "summary.csv")))
    for path in sorted(paths):
        folder = os.path.dirname(path)
        if str(pd.read_csv(path)["stop_reason"].iloc[0]).startswith("error"):
            continue
        with open(os.path.join(folder, "config_resolved.yaml")) as fh:
            data = yaml.safe_load(fh)
        try:
            key = serial_physics(data)
        except cfg.ConfigError:           # a case of an older configuration schema
            continue
        if key is not None:
            found.setdefault(key, folder)
    return found


def same_package(commit):
    """commit if taichi_crusher/ there is the same as in this checkout, else None."""
    same = subprocess.run(["git", "diff", "--quiet", commit, "--", "taichi_crusher"],
                          cwd=ROOT, capture_output=True).returncode == 0
    return commit if same else None


def package_commit(source):
    """The package commit the source's README says its cases ran with, if taichi_crusher/
    is the same in this checkout (else None)."""
    path = os.path.join(source, "README.md")
    text = open(path).read() if os.path.exists(path) else ""
    m = re.search(r"ran with the package at commit ([0-9a-f]{7,40})", text)
    return same_package(m.group(1)) if m else None


def case_commit(folder, readme_commit):
    """The package commit a case ran with: its run.md's "package identical to <commit>"
    (a case of a queue of single cases), else its source README's; None unless
    taichi_crusher/ is the same in this checkout."""
    path = os.path.join(folder, "run.md")
    m = re.search(r"package identical to ([0-9a-f]{7,40})",
                  open(path).read() if os.path.exists(path) else "")
    return same_package(m.group(1)) if m else readme_commit


def reuse(sweep_file, source, jobs, out):
    """Copy into out the cases of sweep_file that source has finished; returns the rows
    of reused.csv written for this call."""
    readme_commit = package_commit(source)
    sw = sweep.Sweep(sweep_file)
    marker = os.path.join(out, "sweep_resolved.yaml")
    if os.path.exists(marker):
        with open(marker) as fh:
            if yaml.safe_load(fh) != yaml.safe_load(yaml.safe_dump(sw.resolved(), sort_keys=False)):
                raise SystemExit(f"{out} holds another sweep: nothing copied")
    found = finished_cases(source)
    rows = []
    for c in sw.cases:
        key = serial_physics(sweep.share_cores(c["data"], jobs))
        dest = os.path.join(out, "cases", c["case"])
        src = found.get(key) if key is not None else None
        if src is None or os.path.exists(dest):
            continue
        commit, rel = case_commit(src, readme_commit), os.path.relpath(src, ROOT)
        if commit is None:
            print(f"{c['case']}: {rel} ran with another package than this checkout's (or "
                  f"names none): not reused")
            continue
        shutil.copytree(src, dest)
        rows.append({"case": c["case"], "source": rel, "package_commit": commit})
        print(f"{c['case']}: reused {rel}")
    if rows:
        path = os.path.join(out, "reused.csv")
        old = pd.read_csv(path) if os.path.exists(path) else pd.DataFrame()
        both = pd.concat([old, pd.DataFrame(rows)]).drop_duplicates("case", keep="last")
        both.to_csv(path, index=False)
    return rows


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("name", help="sweep name: configs/sweeps/<name>.yaml -> results/<name>")
    p.add_argument("--source", action="append",
                   help="a folder of finished cases (default results/fidelity_memory); repeatable")
    p.add_argument("--jobs", type=int, default=int(os.environ.get("JOBS", "1")),
                   help="the --jobs the sweep will run with (decides its threads)")
    p.add_argument("--out", default=None)
    p.add_argument("--check", action="store_true",
                   help="copy nothing; exit 3, naming them, when out holds cases made from "
                        "another configuration than the sweep file resolves to now (any "
                        "other failure exits otherwise)")
    args = p.parse_args(argv)
    if args.check:
        out = args.out or os.path.join(HERE, args.name)
        stale = made_otherwise(os.path.join(ROOT, "configs", "sweeps", f"{args.name}.yaml"), out)
        if stale:
            print(f"{os.path.relpath(out, ROOT)}: {len(stale)} cases made from another "
                  f"configuration ({', '.join(stale[:5])}{', ...' if len(stale) > 5 else ''})")
        raise SystemExit(STALE if stale else 0)
    for source in args.source or [os.path.join(HERE, "fidelity_memory")]:
        reuse(os.path.join(ROOT, "configs", "sweeps", f"{args.name}.yaml"), source, args.jobs,
              args.out or os.path.join(HERE, args.name))


if __name__ == "__main__":
    main()
