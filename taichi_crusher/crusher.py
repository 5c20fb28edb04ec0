"""The cone crusher scene: geometry, gyrating mantle, feed, exit and stop rule.

Procedure (paper, "Simulation procedure"; physics.md §6):

1. ``feed.n`` non-overlapping balls, diameters uniform in [d_min, d_max], are
   placed at random (seeded) in the feed bin above wall 2;
2. they settle under gravity on wall 2, the mantle at rest, until their kinetic
   energy is below ``settle.kinetic_ratio`` of the gravity energy released (or
   ``settle.max_time_s`` passes);
3. wall 2 is deleted and the mantle starts gyrating at the eccentric speed;
4. a ball whose centre drops below the chamber bottom (``geometry.exit_z``)
   leaves and is recorded as product (the one-sided walls, a lid on the bin and
   a housing around the chamber keep balls inside the machine; one that leaves
   the domain all the same stops the run with an error naming it);
5. the run stops when all feed has left, at ``stop.time_s`` after the mantle
   started, or when no ball has left for ``stop.stall_s`` (a choked chamber,
   reported as such).

Outputs (CSV, written atomically): ``product.csv`` (every product ball),
``psd.csv`` (cumulative % passing of product and feed on the sieve series),
``events.csv`` (every breakage: time, parent, size, q, strength, position,
fragments, freeze cycles), ``timeseries.csv`` (mass exited, balls in the chamber,
kinetic energy, the mantle's vertical force at the row's time, and its mean torque
about the pivot and mean power over the interval since the previous row: the
mantle's work and angular impulse are integrated every step, psd.py),
``retained.csv`` (balls still in the machine), ``summary.csv`` (one row: stop
reason, mass balance, P10/P50/P80 and F80 from the exact ball sizes, throughput,
mean mantle power and the energy per tonne of product over the crushing period,
steps, dt, wall time) and ``config_resolved.yaml``; with ``output.snapshot_every_s`` also ParaView
snapshots (``snapshots/``, ``balls.pvd`` and ``walls.pvd``: :mod:`taichi_crusher.snapshot`).
"""
import math

import numpy as np
import pandas as pd

from . import config as cfg
from . import choke, ledger, loop, psd as stats, scene, snapshot
from .progress import counted, run_bar
from .scene import finish, retained_table
from .simulation import SimulationError


def run(conf: cfg.CrusherConfig, out_dir, progress=print, bar=False, resume=False):
    """Run the procedure above; writes the output files and returns the summary row.

    progress: called with a line per output interval; bar: show one progress bar over
    simulated time (progress.RunBar). ``output.snapshot_every_s`` writes ParaView
    snapshots (snapshot.Snapshots); ``output.checkpoint_every_s`` / ``_wall_s``
    checkpoints (checkpoint.py), from which ``resume=True`` continues the run in
    out_dir (CheckpointError if there is none, or it is another run's)."""
    if conf.feed.mode == "choke":
        return choke.run(conf, out_dir, progress=progress, bar=bar, resume=resume)
    return Batch(conf, out_dir, progress, bar, resume).run()


class Batch(scene.Run):
    """One batch run: its scene, what it has recorded, and the phases of loop.run."""

    kind = "crusher"

    def __init__(self, conf, out_dir, progress, bar, resume):
        super().__init__(conf, out_dir, progress, resume)
        self.feed_mass = float(np.sum(self.sim.balls()["mass"]))
        every = conf.output.snapshot_every_s
        self.snaps = snapshot.Snapshots(out_dir, every) if every is not None else None
        self.phase, self.g0, self.settled_at, self.left = "prime", None, None, None
        h = self.restore()
        if h is not None:
            self.phase, self.g0, self.settled_at = h["phase"], h["g0"], h["settled_at"]
            if self.snaps:
                self.snaps.restore(h["snapshots"])
            progress(f"resumed from {self.resumed_from.path} at t = {self.sim.time:.3f} s "
                     f"({self.phase})")
        self.meter = run_bar(bar, conf.settle.max_time_s + conf.stop.time_s)

    def host(self):
        return dict(super().host(), phase=self.phase, g0=self.g0, settled_at=self.settled_at,
                    snapshots=self.snaps.state() if self.snaps else None)

    # ---------------------------------------------------------------- operations

    def record(self):
        """Collect the exits and append a time-series row."""
        sim, out, rows = self.sim, self.out, self.rows
        b = out.collect(sim)
        act = b["active"] == 1
        e = sim.energy()
        force, _, _ = sim.wall_load("mantle")
        work, impulse = sim.wall_work("mantle")
        last = rows[-1] if rows else None
        span = sim.time - last["time_s"] if last else 0.0
        rows.append(dict(time_s=sim.time, steps=sim.steps,
                         mass_exited_kg=out.mass,
                         balls_exited=len(out.rows), balls_in_chamber=int(np.sum(act)),
                         kinetic_j=e["kinetic"] + e["rotational"],
                         mantle_force_z_n=force[2],
                         mantle_torque_z_nm=(impulse[2] - last["mantle_impulse_z_nms"]) / span
                         if span > 0 else np.nan,
                         mantle_power_w=(work - last["mantle_work_j"]) / span
                         if span > 0 else np.nan,
                         mantle_work_j=work, mantle_impulse_z_nms=impulse[2]))
        self.left = int(np.sum(act))

    def snapshot(self):
        if self.snaps:
            self.snaps.take(self.sim)

    # ---------------------------------------------------------------- phases

    def settling(self):
        """Settle on wall 2 in chunks of 0.02 s until the feed is at rest (its kinetic
        energy below settle.kinetic_ratio of the gravity energy released) or
        settle.max_time_s has passed."""
        sim, c = self.sim, self.conf.settle

        def chunk():
            return min(0.02, c.max_time_s - sim.time) if sim.time < c.max_time_s else None

        def meter():
            self.meter.update(sim.time, "settling on wall 2, "
                              + counted(self.events(), "breakage event"))

        def at_rest():
            e = sim.energy()
            released = self.g0 - e["gravity"]
            moving = e["kinetic"] + e["rotational"]
            return "at rest" if released > 0 and moving < c.kinetic_ratio * released else None

        return loop.Phase(chunk, (self.snapshot, meter), at_rest)

    def crushing(self):
        """The mantle gyrates; a row every output.every_s until all feed has exited, no
        ball has left for stop.stall_s, or stop.time_s has passed."""
        sim, out, conf = self.sim, self.out, self.conf
        t_end = self.settled_at + conf.stop.time_s
        self.meter.set_total(t_end)

        def meter():
            self.meter.update(sim.time, f"crushing, {counted(self.events(), 'breakage event')}, "
                                        f"{counted(len(out.rows), 'ball')} exited, {self.left} "
                                        "in the chamber")

        def line():
            self.progress(f"t = {sim.time:.3f} s  exited {len(out.rows)} balls  in chamber "
                          f"{self.left}  breakage events {self.events()}")

        def stop():
            if self.left == 0:
                return "all feed exited"
            if sim.time - out.last_exit >= conf.stop.stall_s:
                return "choked chamber"
            if sim.time >= t_end - 1e-12:
                return "time limit"
            return None

        return loop.Phase(lambda: min(conf.output.every_s, t_end - sim.time),
                          (self.record, self.snapshot, meter, line), stop)

    def run(self):
        sim = self.sim
        failure, stop = None, "time limit"
        try:
            if self.phase == "prime":
                sim.prime()    # a fixed dt above the limit of the feed's contacts stops here
                self.snapshot()
                self.g0 = sim.energy()["gravity"]
                self.phase = "settling"
            if self.phase == "settling":
                loop.run(sim, self.settling(), self.saver, self.host, self.breaker)
                self.settled_at = self.out.last_exit = sim.time
                self.progress(f"settled on wall 2 at t = {self.settled_at:.3f} s; deleting "
                              f"wall 2, starting the mantle")
                sim.delete_wall("wall2")
                sim.start_gyration("mantle", t_start=self.settled_at)
                self.record()
                self.phase = "crushing"
            stop = loop.run(sim, self.crushing(), self.saver, self.host, self.breaker)
        except (SimulationError, ValueError) as exc:
            # keep what the run produced up to the failure (the tables say so), then raise;
            # ValueError: Simulation refuses a fixed numerics.dt above the stability limit
            # of the fragments a breakage made
            failure = exc
            stop = f"error: {exc}"
            self.out.collect(sim)
            if self.settled_at is None:          # failed while settling on wall 2
                self.settled_at = sim.time
            if not self.rows:                    # one row at the failure: the table has its columns
                self.record()
        if self.snaps:
            self.snaps.take(sim, force=True)     # the final state
        self.meter.close(stop)
        summary = finish(self.conf, self.out_dir, *self.tables(stop), self.breaker, failure)
        self.saver.remove()            # finished: a failed run keeps its checkpoints to look into
        return summary

    def tables(self, stop):
        """(tables, summary row) of the run so far."""
        sim, conf, d, breaker, geo = self.sim, self.conf, self.d, self.breaker, self.geo
        settled_at = self.settled_at
        retained = retained_table(sim)
        prod = self.out.table()
        psd, sizes = stats.product_statistics(
            prod["diameter_mm"].to_numpy(), prod["mass_kg"].to_numpy(), d * 1e3,
            conf.material.density * math.pi / 6 * d ** 3, conf.output.sieves_mm)
        feed_mass = self.feed_mass
        product_mass = float(prod["mass_kg"].sum())
        retained_mass = float(retained["mass_kg"].sum())
        running = max(sim.time - settled_at, 1e-300)
        ts = pd.DataFrame(self.rows)
        work = float(ts["mantle_work_j"].iloc[-1] - ts["mantle_work_j"].iloc[0]) if len(ts) > 1 \
            else 0.0
        wall = self.clock.wall()
        summary = dict(
            stop_reason=stop, feed_mass_kg=feed_mass, product_mass_kg=product_mass,
            retained_mass_kg=retained_mass,
            mass_balance_error=(feed_mass - product_mass - retained_mass) / feed_mass,
            feed_balls=conf.feed.n, product_balls=len(prod), retained_balls=len(retained),
            **sizes, throughput_kg_s=product_mass / running,
            throughput_t_h=product_mass / running * 3.6,
            mantle_work_j=work, mantle_power_w=work / running if len(ts) > 1 else np.nan,
            specific_energy_kwh_t=work / product_mass / 3600.0 if product_mass > 0 else np.nan,
            settled_at_s=settled_at, simulated_time_s=sim.time, mantle_time_s=running,
            breakage_events=self.events(),
            ejected_fines=len(sim.ejected), ejected_fines_kg=sum(e["mass_kg"] for e in sim.ejected),
            freezes=breaker.freezes if breaker else 0,
            freeze_cycles=breaker.freeze_cycles if breaker else 0,
            freezes_unrelaxed=breaker.freezes_unrelaxed if breaker else 0,
            freeze_wall_share=breaker.freeze_wall_s / max(wall, 1e-300) if breaker else 0.0,
            final_balls=len(retained),
            steps=sim.steps, dt_s=sim.dt, wall_time_s=wall, cpu_time_s=self.clock.cpu(),
            css_measured_mm=geo.css_measured * 1e3, oss_measured_mm=geo.oss_measured * 1e3,
            **ledger.columns(sim))
        return dict(product=prod, psd=psd, timeseries=ts, retained=retained), summary
