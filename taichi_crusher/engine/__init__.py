"""The DEM engine: Taichi fields, neighbour list, contact forces and the time step.

One :class:`Engine` owns the fields of one scene at a fixed capacity (core.py), in
three objects (fields.py: Model, State, Scratch);
its components each have one job: grid.py (broadphase and neighbour list),
forces.py (contacts and ball stress), step.py (the step's phases, in order, the
one place the step is written), drivers.py (serial, threaded and parallel-task
drivers that run those phases), diagnostics.py (energies, stresses, stiffness
modes, fragment queries), host.py (clock, reset, renumbering, growth copies),
pool.py (engines reused by shape), status.py (status codes, compiled-in criteria,
SimulationError).

Slot order matters for speed: ``Simulation.sort_balls`` renumbers the slots in
grid-cell order (:meth:`Engine.permute`), so that neighbours lie close in memory
and each worker's range is a compact region with few cross contacts.
"""
from .core import Engine
from .drivers import (KERNEL_MODES, SERIAL_BELOW, SPIN_LIMIT, THREAD_CHUNK, THREADS_FROM,
                      DriverChoice, default_workers)
from .pool import acquire
from .shape import Shape
from .status import (COMPLETE, ESCAPED, FORCE_CRITERION, NO_BREAKAGE, NON_FINITE, OK,
                     OUT_OF_DOMAIN, PAIR_OVERFLOW, PRIME, Q_CRITERION, Q_OVER_SIGMA, STALLED,
                     STATUS_TEXT, STEP, TOO_FAST, SimulationError)

__all__ = ["Engine", "Shape", "acquire", "default_workers", "DriverChoice", "KERNEL_MODES",
           "SERIAL_BELOW", "SPIN_LIMIT", "THREAD_CHUNK", "THREADS_FROM", "COMPLETE", "ESCAPED",
           "FORCE_CRITERION",
           "NO_BREAKAGE", "NON_FINITE", "OK", "OUT_OF_DOMAIN", "PAIR_OVERFLOW", "PRIME",
           "Q_CRITERION", "Q_OVER_SIGMA", "STALLED", "STATUS_TEXT", "STEP", "TOO_FAST",
           "SimulationError"]
