"""The only place that calls ``ti.init``.

Taichi keeps one runtime per process. Architecture (cpu, cuda, ...), precision
(f64 or f32) and the CPU thread count are fixed when it starts, so they are
settings of the process, not of a simulation: a second call asking for other
settings is refused with a message instead of silently ignoring them.
"""
import os

import taichi as ti

_ACTIVE = {}
ARCHS = ("cpu", "cuda", "vulkan", "metal", "gpu")
PRECISIONS = ("f64", "f32")


def init(arch="cpu", precision="f64", threads=None, seed=0):
    """Start Taichi once; later calls must ask for the same settings.

    arch: 'cpu' (default), 'cuda', 'vulkan', 'metal' or 'gpu'.
    precision: 'f64' (default: overlaps are micrometres against positions of
    decimetres) or 'f32'.
    threads: CPU threads for parallel kernels (None: all cores).
    """
    if arch not in ARCHS:
        raise ValueError(f"numerics.arch must be one of {ARCHS}, got {arch!r}")
    if precision not in PRECISIONS:
        raise ValueError(f"numerics.precision must be one of {PRECISIONS}, got {precision!r}")
    if threads is not None and (not isinstance(threads, int) or threads < 1):
        raise ValueError(f"numerics.threads must be a positive integer or null, got {threads!r}")
    wanted = {"arch": arch, "precision": precision, "threads": threads}
    if _ACTIVE:
        if wanted != _ACTIVE:
            raise RuntimeError(
                f"Taichi already runs in this process with {_ACTIVE}; {wanted} needs a new "
                "process (a sweep runs such cases in worker processes)")
        return
    kwargs = dict(arch=getattr(ti, arch), default_fp=ti.f64 if precision == "f64" else ti.f32,
                  random_seed=int(seed), log_level=ti.WARN,
                  offline_cache=os.environ.get("TAICHI_CRUSHER_NO_CACHE") is None)
    if threads is not None:
        kwargs["cpu_max_num_threads"] = threads
    ti.init(**kwargs)
    _ACTIVE.update(wanted)


def active():
    """Settings of the running Taichi runtime ({} before init)."""
    return dict(_ACTIVE)
