"""taichi_crusher: batch DEM simulation of a rock cone crusher on Taichi.

Nothing here initialises Taichi: call :func:`taichi_crusher.runtime.init` (or let
:class:`taichi_crusher.simulation.Simulation` do it) once per process.
"""
__version__ = "0.1.0"
