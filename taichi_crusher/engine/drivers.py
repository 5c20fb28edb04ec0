"""Drivers: three ways to run the step of step.py (a mixin of Engine).

* ``advance_serial``: many steps in one launch on one thread (no atomics,
  bitwise reproducible); best for small scenes, where starting a parallel task
  (tens of microseconds here) costs more than a whole step.
* ``advance_threads`` (CPU, 2+ threads): one launch, one worker per CPU thread,
  each owning a contiguous range of slots and running the step for its own
  balls, with spin barriers between the phases that read other workers' data;
  it writes only its own balls (no atomic sums): a contact whose partner belongs
  to a later worker leaves the partner's share in a cross slot that the
  partner's owner adds after the pair pass. Deterministic for a given thread
  count; agrees with serial to round-off.
* ``advance_parallel``: one launch per step, each phase a parallel task over all
  balls with atomic sums (the GPU path; on the CPU slower than serial).

Each stops after a step in which a ball reached its strength or the status left OK.
``DriverChoice`` picks between the serial and the threaded driver by measuring both.
"""
import time

import taichi as ti

from .status import COMPLETE, OK, PRIME, STALLED, STEP

#: numerics.kernel_mode: chosen per chunk by measurement, one serial launch, parallel tasks
KERNEL_MODES = ("auto", "serial", "parallel")
#: From this many balls auto runs the threaded workers (Simulation.serial). On the 2-core
#: reference machine 2 threads against serial: 0.91x at 100 balls, 1.51x at 300, 1.78x at
#: 1,000 (the lowest balls of the settled benchmark bed, bench/throughput.py --crossover,
#: bench/results/throughput_crossover.csv), and no gain on the paper case's 200 balls,
#: whose breakage events keep launches short (bench/results/profile_modes.csv).
THREADS_FROM = 500
#: Without threaded workers (a GPU), below this many balls one serial launch of many
#: steps beats parallel (atomic, multi-task) launches (measured on the CPU: serial 6.2 vs
#: parallel tasks 3.3 M particle-steps/s at N = 20,000).
SERIAL_BELOW = 100_000

#: Taichi (1.7, CPU) runs a range-for as one contiguous chunk of iterations per thread,
#: of at least 512 (its IR: max(ceil(n / threads), 512)); a loop of n_workers x
#: THREAD_CHUNK iterations, THREAD_CHUNK >= that floor, thus gives each worker a chunk
#: of its own, started on its own thread. (Were the floor ever larger, workers would
#: share a chunk and the first barrier would give up with STALLED: an error, not a hang.)
THREAD_CHUNK = 4096
#: Spins (atomic reads, ~10 ns each) after which a barrier gives up (status STALLED).
SPIN_LIMIT = 1 << 30
#: DriverChoice: steps of a probe of the driver not in use; the wall clock between probes
#: (from the first, doubled after each probe that keeps the driver up to the last, back to
#: the first after a switch); the fewest steps a timing counts from; the margin the other
#: driver must win by
PROBE_STEPS = 500
PROBE_EVERY_S = (5.0, 80.0)
MIN_TIMED_STEPS = 50
SWITCH_MARGIN = 1.05


class DriverChoice:
    """Runs the faster of the serial and the threaded driver, as measured now (kernel
    mode auto on a CPU with threads, from THREADS_FROM active balls). The threaded
    workers wait for each other at spin barriers; when another process keeps a core busy,
    a worker that loses its core makes every other one wait for it, and the threads lose
    to the serial driver by up to 30x (issue 32, bench/threads_busy.py). So each chunk of
    steps is timed; now and then (PROBE_EVERY_S: 5 s of wall clock, doubling to 80 s while
    the driver in use keeps winning) the other runs PROBE_STEPS steps, and the next
    chunks go to the faster one (the other must win by SWITCH_MARGIN). A driver's
    first chunk on an engine compiles its kernel and is not counted; until both are timed,
    chunks are PROBE_STEPS long, so a losing driver costs little before it is found out. The two drivers
    agree to round-off, not bitwise: a run in auto mode can differ from the same run
    under another load in its last digits, and by chaos in more (kernel_mode serial
    for tables that must repeat)."""

    def __init__(self, clock=time.perf_counter):
        self.clock = clock
        self.engine = None
        self.serial = False                # start threaded: the size rule chose threads
        self.per_step = {}                 # driver (serial?) -> seconds per step, latest
        self.warm = set()
        self.next_probe = None
        self.interval = PROBE_EVERY_S[0]
        self.switches = 0

    def plan(self, engine, todo):
        """(serial?, steps) for the next chunk of at most ``todo`` steps."""
        if engine is not self.engine:      # a new (grown) engine compiles its kernels again
            self.engine, self.per_step, self.warm = engine, {}, set()
        other = not self.serial
        if self.serial not in self.per_step:          # not timed yet: a short chunk
            return self.serial, min(todo, PROBE_STEPS)
        if other not in self.per_step or self.clock() >= self.next_probe:
            return other, min(todo, PROBE_STEPS)
        return self.serial, todo

    def done(self, serial, steps, seconds):
        """Record a chunk: ``steps`` steps of the given driver took ``seconds``."""
        if serial not in self.warm:
            self.warm.add(serial)          # its kernel compiled in this chunk
            return
        if steps < MIN_TIMED_STEPS:        # a chunk cut short by a breakage event
            return
        self.per_step[serial] = seconds / steps
        if serial != self.serial and len(self.per_step) == 2:     # a probe: decide
            if self.per_step[serial] * SWITCH_MARGIN < self.per_step[self.serial]:
                self.serial = serial
                self.switches += 1
                self.interval = PROBE_EVERY_S[0]
            else:
                self.interval = min(2 * self.interval, PROBE_EVERY_S[1])
            self.next_probe = self.clock() + self.interval


def default_workers():
    """Workers of the threaded kernel: the runtime's CPU threads (1 on a GPU)."""
    cfg = ti.lang.impl.current_cfg()
    return int(cfg.cpu_max_num_threads) if cfg.arch == ti.cpu else 1


class Drivers:
    def advance(self, nsteps, serial):
        """``nsteps`` steps: serial-fused, or in parallel (CPU: threaded workers)."""
        if serial:
            self.advance_serial(nsteps, STEP)
        elif self.shape.workers > 1:
            self.advance_threads(nsteps)
        else:
            self.advance_parallel(nsteps)

    def prime(self):
        """Grid, list and forces for the current state (no time passes)."""
        self.advance_serial(1, PRIME)

    def complete_step(self):
        """Finish a step that stopped for a pair overflow (after the host grew the engine)."""
        self.advance_serial(1, COMPLETE)

    # ------------------------------------------------------------ serial
    @ti.kernel
    def advance_serial(self, nsteps: ti.i32, mode: ti.i32):
        """``nsteps`` cycles in one launch on one thread (stops early on a status or
        a breakage). Also serves PRIME and COMPLETE (nsteps = 1), serially so that
        serial runs stay bitwise reproducible."""
        ti.loop_config(serialize=True)
        for _ in range(nsteps):
            if self.state.status[None] == OK and self.state.broken_count[None] == 0:
                self.step_phases(mode, 0, 0, self.state.n_alloc[None], False, 0)

    # ------------------------------------------------------------ parallel tasks
    @ti.kernel
    def parallel_step(self) -> ti.i32:
        """One step, each phase a parallel task; returns 1 on a stop event."""
        self.step_phases(STEP, 0, 0, self.state.n_alloc[None], False, 0)
        return (self.state.status[None] != OK) + (self.state.broken_count[None] > 0)

    def advance_parallel(self, nsteps):
        """``nsteps`` steps, each phase a parallel task (atomic sums: the GPU path)."""
        for _ in range(nsteps):
            if self.parallel_step():
                break

    # ------------------------------------------------------------ threaded workers
    @ti.kernel
    def advance_threads(self, nsteps: ti.i32):
        """``nsteps`` steps by n_workers workers in one launch, one per CPU thread,
        synchronised by spin barriers (a parallel task costs tens of microseconds
        to start on these CPUs; a barrier well under one). Stops early on a status
        or a breakage like advance_serial. Deterministic for a given thread count
        (no atomic sums); agrees with the serial kernel to round-off."""
        # serial task: a worker that left early may have arrived
        self.scratch.bar_count[None] = 0
        ti.loop_config(parallelize=self.shape.workers)
        for slot in range(self.shape.workers * THREAD_CHUNK):
            if slot % THREAD_CHUNK == 0:
                self.worker(slot // THREAD_CHUNK, nsteps)

    @ti.func
    def worker(self, tid, nsteps):
        """Worker tid of advance_threads: the step for its own slots, nsteps times
        (every worker decides to stop at the same barrier)."""
        lo, hi = self.share(tid)
        g = self.scratch.bar_gen[None]
        done = 0
        while done < nsteps:
            if ti.atomic_or(self.state.status[None], 0) != OK or \
                    ti.atomic_or(self.state.broken_count[None], 0) != 0:
                break
            g = self.step_phases(STEP, tid, lo, hi, True, g)
            done += 1

    @ti.func
    def share(self, tid):
        """Slots [lo, hi) of worker tid (contiguous, equal counts)."""
        n = self.state.n_alloc[None]
        per = (n + self.shape.workers - 1) // self.shape.workers
        lo = ti.min(tid * per, n)
        return lo, ti.min(lo + per, n)

    @ti.func
    def barrier(self, g):
        """Spin barrier of the workers of advance_threads (g: barriers this worker
        has passed; returns g + 1). A spinning worker leaves when the status is no
        longer OK, and gives up with STALLED after SPIN_LIMIT spins (a worker that
        never started would otherwise hang the process)."""
        if ti.atomic_add(self.scratch.bar_count[None], 1) == self.shape.workers - 1:
            ti.atomic_sub(self.scratch.bar_count[None], self.shape.workers)
            ti.atomic_add(self.scratch.bar_gen[None], 1)
        else:
            spins = 0
            while ti.atomic_or(self.scratch.bar_gen[None], 0) == g:
                spins += 1
                if ti.atomic_or(self.state.status[None], 0) != OK:
                    break
                if spins > self.model.spin_limit[None]:
                    self.state.status[None] = STALLED
        return g + 1
