"""Checkpoints: the whole state of a running case, written atomically, so that a case
killed at any moment continues from its newest checkpoint and ends with tables
byte-identical to a run straight through (serial mode; docs/checkpoint.md).

Format (version FORMAT): one ``.npz`` file, ``checkpoints/step_<steps>.npz`` in the
case's output folder, readable with ``numpy.load``:

- ``meta.json`` (bytes of a UTF-8 JSON object, as a uint8 array): format version,
  package version and source hash, the scene, the resolved configuration, the
  engine's capacities, simulated time and step count;
- ``host.json`` (likewise): the run's host state: its phase, the tables written so
  far (product rows, time-series rows, breakage events), random generator states,
  the feeder's state, counters; floats in JSON keep every bit (shortest repr);
- ``field/<owner>.<name>``: every Taichi field of the engine (``engine.``), its
  particle store (``p.``) and its wall set (``walls.``) as numpy arrays (struct
  fields as ``<name>.<member>``): per-ball arrays for the allocated slots, the
  neighbour-list arrays up to the longest list built, the rest whole; not the
  grid's counting-sort scratch, which every neighbour-list build rewrites first.

``open_checkpoint(path)`` reads one for inspection. The newest two are kept; a
truncated or unreadable one is skipped for the one before it.
"""
import glob
import hashlib
import json
import os
import time as wallclock
import zipfile

import numpy as np

from . import __version__, io
from . import config as cfg

FORMAT = 2
FOLDER = "checkpoints"
KEEP = 2
#: config keys a resumed run may change: where and how often checkpoints go
FREE_KEYS = ("output.checkpoint_every_s", "output.checkpoint_every_wall_s")


class CheckpointError(ValueError):
    """A checkpoint that cannot be used (missing, unreadable, or another run's)."""


def source_hash():
    """SHA-256 (first 16 hex digits) of the package's Python sources: a checkpoint
    resumes bit-identically only in the code that wrote it."""
    root = os.path.dirname(os.path.abspath(__file__))
    h = hashlib.sha256()
    for path in sorted(glob.glob(os.path.join(root, "**", "*.py"), recursive=True)):
        h.update(os.path.relpath(path, root).encode())
        with open(path, "rb") as fh:
            h.update(fh.read())
    return h.hexdigest()[:16]


def _jsonable(o):
    if isinstance(o, np.integer):
        return int(o)
    if isinstance(o, np.bool_):
        return bool(o)
    if isinstance(o, np.floating):
        return float(o)
    if isinstance(o, np.ndarray):
        return o.tolist()
    if isinstance(o, (set, tuple)):
        return list(o)
    raise TypeError(f"checkpoint: cannot store {type(o).__name__} {o!r}")


def _blob(obj):
    return np.frombuffer(json.dumps(obj, default=_jsonable).encode(), np.uint8)


def rng_state(rng):
    return rng.bit_generator.state


def set_rng_state(rng, state):
    rng.bit_generator.state = state


class Checkpointer:
    """Writes checkpoints of one case into ``out_dir/checkpoints`` every ``every_s`` of
    simulated time and / or ``every_wall_s`` of wall clock (None: not by that clock);
    callers call ``maybe(sim, host)`` where the run can resume (host: a callable
    returning the run's host state)."""

    def __init__(self, out_dir, conf_dict, scene, every_s=None, every_wall_s=None):
        self.folder = os.path.join(str(out_dir), FOLDER)
        self.conf_dict, self.scene = conf_dict, scene
        self.every_s, self.every_wall_s = every_s, every_wall_s
        self.next_t = None
        self.last_wall = wallclock.time()
        self.written = 0
        self.write_s = 0.0              # wall time spent writing (s)

    @property
    def enabled(self):
        return self.every_s is not None or self.every_wall_s is not None

    def due(self, t):
        if self.every_s is not None:
            if self.next_t is None:
                self.next_t = (np.floor(t / self.every_s + 1e-9) + 1) * self.every_s
            if t >= self.next_t - 1e-9 * self.every_s:
                return True
        return (self.every_wall_s is not None
                and wallclock.time() - self.last_wall >= self.every_wall_s)

    def maybe(self, sim, host):
        if self.enabled and self.due(sim.time):
            self.write(sim, host())
            return True
        return False

    def write(self, sim, host):
        started = wallclock.time()
        state, fields = sim.checkpoint_state()
        meta = dict(format=FORMAT, version=__version__, source=source_hash(), scene=self.scene,
                    config=self.conf_dict, time_s=sim.time, steps=sim.steps,
                    written=wallclock.strftime("%Y-%m-%dT%H:%M:%S"))
        arrays = {"meta.json": _blob(meta), "host.json": _blob(dict(host, sim=state))}
        arrays.update({f"field/{name}": values for name, values in fields.items()})
        path = os.path.join(self.folder, f"step_{sim.steps:012d}.npz")
        io.write_npz(arrays, path)
        for old in listed(os.path.dirname(self.folder))[:-KEEP]:
            os.unlink(old)
        self.written += 1
        self.last_wall = wallclock.time()
        if self.every_s is not None:
            self.next_t = (np.floor(sim.time / self.every_s + 1e-9) + 1) * self.every_s
        self.write_s += wallclock.time() - started
        return path

    def remove(self):
        """Delete this case's checkpoints (the case has finished)."""
        for path in listed(os.path.dirname(self.folder)):
            os.unlink(path)
        if os.path.isdir(self.folder) and not os.listdir(self.folder):
            os.rmdir(self.folder)


def listed(out_dir):
    """Checkpoint files of a case folder, oldest first."""
    return sorted(glob.glob(os.path.join(str(out_dir), FOLDER, "step_*.npz")))


def checkpointer(conf, out_dir, scene):
    """A run's Checkpointer from its config (output.checkpoint_every_s / _wall_s)."""
    o = conf.output
    return Checkpointer(out_dir, cfg.to_dict(conf), scene, o.checkpoint_every_s,
                        o.checkpoint_every_wall_s)


def resume_point(conf, out_dir, scene, resume):
    """The newest usable checkpoint of out_dir when resuming (latest), else None; called
    before the scene is built, so that a refusal costs nothing."""
    return latest(out_dir, cfg.to_dict(conf), scene) if resume else None


class Checkpoint:
    """An opened checkpoint: ``meta`` and ``host`` (dicts), ``fields`` ({name: array})."""

    def __init__(self, path):
        self.path = path
        try:
            with np.load(path) as z:
                data = {k: z[k] for k in z.files}
            self.meta = json.loads(bytes(data.pop("meta.json")).decode())
            self.host = json.loads(bytes(data.pop("host.json")).decode())
        except (OSError, ValueError, KeyError, EOFError, zipfile.BadZipFile) as exc:
            raise CheckpointError(f"{path}: unreadable checkpoint ({exc})") from exc
        self.fields = {k[len("field/"):]: v for k, v in data.items() if k.startswith("field/")}


def open_checkpoint(path):
    """Read a checkpoint for inspection (Checkpoint)."""
    return Checkpoint(path)


def _flat(d, prefix=""):
    out = {}
    for k, v in d.items():
        key = f"{prefix}{k}"
        if isinstance(v, dict):
            out.update(_flat(v, key + "."))
        else:
            out[key] = v
    return out


def check(ck, conf_dict, scene):
    """Refuse a checkpoint of another format, package, scene or configuration, naming
    what differs."""
    m = ck.meta
    if m.get("format") != FORMAT:
        raise CheckpointError(f"{ck.path}: checkpoint format {m.get('format')}, this package "
                              f"reads format {FORMAT}")
    if (m.get("version"), m.get("source")) != (__version__, source_hash()):
        raise CheckpointError(
            f"{ck.path}: written by taichi_crusher {m.get('version')} (source {m.get('source')}), "
            f"this is {__version__} (source {source_hash()}): a run resumes exactly only in "
            f"the code that wrote it")
    if m.get("scene") != scene:
        raise CheckpointError(f"{ck.path}: a checkpoint of the {m.get('scene')} scene, "
                              f"not {scene}")
    old = _flat(json.loads(json.dumps(m["config"], default=_jsonable)))
    new = _flat(json.loads(json.dumps(conf_dict, default=_jsonable)))
    diff = [k for k in sorted(set(old) | set(new)) if k not in FREE_KEYS and old.get(k) != new.get(k)]
    if diff:
        shown = ", ".join(f"{k}: {old.get(k)!r} in the checkpoint, {new.get(k)!r} now"
                          for k in diff[:6])
        raise CheckpointError(f"{ck.path}: written for another configuration ({shown}"
                              f"{', ...' if len(diff) > 6 else ''})")


def latest(out_dir, conf_dict, scene, warn=print):
    """The newest usable checkpoint of a case folder (a truncated one is skipped for the
    one before it, with a warning); CheckpointError if there is none, or if the newest
    readable one belongs to another package or configuration."""
    paths = listed(out_dir)
    if not paths:
        raise CheckpointError(f"{out_dir}: no checkpoint to resume from "
                              f"({os.path.join(str(out_dir), FOLDER)}/step_*.npz)")
    errors = []
    for path in reversed(paths):
        try:
            ck = Checkpoint(path)
        except CheckpointError as exc:
            errors.append(str(exc))
            warn(f"warning: {exc}; trying the one before")
            continue
        check(ck, conf_dict, scene)
        return ck
    raise CheckpointError("no readable checkpoint: " + "; ".join(errors))


def restore(sim, ck):
    """Load a checkpoint's engine fields and Simulation state into ``sim``, a scene built
    from the same configuration (the engine grows to the checkpoint's capacities)."""
    try:
        sim.restore_state(ck.host["sim"], ck.fields)
    except KeyError as exc:
        raise CheckpointError(f"{ck.path}: no field {exc.args[0]}") from exc
