"""Engines pooled by shape: compiling the step kernel for a new engine takes
seconds (its fields are new), so engines whose owner has been garbage collected
are kept and reused by later scenes of the same shape (test suites, sweep cases
in one process). The key is the engine's Shape (shape.py): everything the kernels
depend on (sizes, switches, the CPU thread count); a process holds one Taichi runtime
(runtime.init refuses a second arch), so the pool never mixes archs."""
import weakref

from .core import Engine

_POOL = {}


def acquire(owner, shape, walls):
    """An engine of this shape (shape.Shape) for ``owner``: a free pooled one (reset for
    these walls), or a new one. Compiling the step kernel for a new engine takes seconds
    (its fields are new), so engines whose owner has been garbage collected are kept and
    reused by later scenes of the same shape (test suites, sweep cases in one process).
    """
    for engine, ref in _POOL.get(shape, []):
        if ref() is None:
            engine.reset(walls)
            _POOL[shape] = [(e, r) for e, r in _POOL[shape] if e is not engine] + \
                           [(engine, weakref.ref(owner))]
            return engine
    engine = Engine(shape, walls)
    _POOL.setdefault(shape, []).append((engine, weakref.ref(owner)))
    return engine
