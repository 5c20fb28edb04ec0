"""The choke-fed crusher: the chamber kept full from a feed bin held at a level.

Procedure (``feed.mode: choke``; docs/choke.md):

1. The feed bin is sized for the choke level: ``feed.choke_level_mm`` above the
   concave top plus ``feed.TOP_UP_SLAB_BALLS`` largest balls of room to drop new
   feed in and one more below the lid. Wall 2 is removed and the mantle gyrates
   from t = 0; the scene starts empty.
2. Every ``feed.top_up_every_s`` (rounded to a whole fraction of a gyration) the
   feed level is measured, the volume of the balls above the concave top inside
   the bin radius over ``LEVEL_PACKING`` x the bin's area, and when it is below
   the choke level new balls are drawn (uniform in [d_min, d_max], or from the
   feed PSD table; seeded) to make up the difference and placed at random,
   clear of every ball, in the slab from the level (or 1 mm above the
   mantle's cap, where that rises above the concave top) to the slab's top.
   Those without room wait for the next top-up. Fed mass and count are tracked.
3. Balls below the exit plane are product (as in batch mode). Every gyration
   ends a batch; once the exit mass flow and the hold-up (mass in the chamber,
   between the exit plane and the concave top) are steady (steady.detect), the
   run measures over ``steady.window_gyrations`` whole gyrations and stops:
   capacity with its confidence interval, mean mantle power, specific energy,
   hold-up, the PSD of what exited in the window and the breakage there.
4. A run that is not steady by ``stop.time_s``, or that stops exiting for
   ``stop.stall_s``, says so in its stop reason.

Mass balance: fed = product + in the machine (chamber, bin, discharge), to
round-off (every split conserves mass).
"""
import dataclasses
import math

import numpy as np
import pandas as pd

from . import config as cfg
from . import checkpoint, feed, ledger, loop, psd as stats, scene, steady
from .progress import counted, run_bar
from .simulation import SimulationError

#: the random close packing of the level measurement (polydisperse spheres settle near it)
LEVEL_PACKING = 0.6
#: exited slots are compacted away once they outnumber the active balls and this many
COMPACT_AFTER = 2000


class Feeder:
    """Keeps the bin filled to the choke level (step 2 of the procedure)."""

    def __init__(self, conf, geo, breaker):
        f = conf.feed
        self.conf, self.geo, self.breaker = conf, geo, breaker
        self.rng = np.random.default_rng(f.seed)
        self.area = math.pi * geo.bin_radius ** 2
        self.level_set = f.choke_level
        self.slab_top = self.level_set + feed.TOP_UP_SLAB_BALLS * f.d_max
        self.fed_mass = 0.0
        self.fed_balls = 0
        self.fed_d, self.fed_m = [], []             # mm, kg of every ball fed
        d = self.draw(4000)
        self.mean_volume = float(np.mean(math.pi / 6 * d ** 3))
        # the mantle's cap may rise above the concave top: new feed starts above it
        mp = np.asarray(geo.mantle_profile, float)
        body = np.column_stack([mp[:, 0], np.zeros(len(mp)), mp[:, 1]])
        w = conf.motion.w_ecc
        self.floor = max(geo.z_top, max(float(geo.mantle_material_point(body, t, w, 0.0)[:, 2]
                                              .max()) for t in np.linspace(0, 2 * math.pi / w, 9)))
        self.floor += 0.001

    def draw(self, n):
        f = self.conf.feed
        if f.psd_sizes_mm is not None:
            return feed.psd_diameters(n, f.psd_sizes_mm, f.psd_passing_pct, self.rng)
        return feed.uniform_diameters(n, f.d_min, f.d_max, self.rng)

    def level(self, b):
        """Feed level (m above the concave top) of the active balls b."""
        rho = np.hypot(b["x"][:, 0], b["x"][:, 1])
        inside = (b["x"][:, 2] > self.geo.z_top) & (rho < self.geo.bin_radius)
        volume = float(np.sum(4.0 / 3.0 * math.pi * b["radius"][inside] ** 3))
        return volume / (LEVEL_PACKING * self.area)

    def top_up(self, sim):
        """Add balls when the level is below the set level; returns (level before, added)."""
        b = sim.balls()
        level = self.level(b)
        if level >= self.level_set:
            return level, 0
        deficit = (self.level_set - level) * LEVEL_PACKING * self.area
        n = int(math.ceil(deficit / self.mean_volume))
        d = self.draw(n)
        z0 = max(self.geo.z_top + level, self.floor)
        z1 = self.geo.z_top + self.slab_top
        near = b["x"][:, 2] + b["radius"] > z0
        x, placed = feed.top_up(d, (0.0, 0.0), self.geo.bin_radius, z0, z1,
                                (b["x"][near], b["radius"][near]), self.rng,
                                gap=0.05 * self.conf.feed.d_min)
        d, x = d[placed], x[placed]
        if len(d):
            strength = self.breaker.strengths(d) if self.breaker else None
            slots = sim.add_balls(x, d / 2, strength=strength)
            mass = sim.all_balls()["mass"][slots]
            self.fed_mass += float(np.sum(mass))
            self.fed_balls += len(d)
            self.fed_d.extend(1e3 * d)
            self.fed_m.extend(mass)
        return level, len(d)

    def state(self):
        return dict(rng=checkpoint.rng_state(self.rng), fed_mass=self.fed_mass,
                    fed_balls=self.fed_balls, fed_d=self.fed_d, fed_m=self.fed_m)

    def restore(self, state):
        checkpoint.set_rng_state(self.rng, state["rng"])
        self.fed_mass, self.fed_balls = state["fed_mass"], state["fed_balls"]
        self.fed_d, self.fed_m = list(state["fed_d"]), list(state["fed_m"])


def run(conf: cfg.CrusherConfig, out_dir, progress=print, bar=False, resume=False):
    """Run the choke-fed procedure above; writes the output files (as batch mode, plus
    batches.csv and window_product.csv) and returns the summary row; checkpoints and
    resume as crusher.run."""
    return Choke(conf, out_dir, progress, bar, resume).run()


class Choke(scene.Run):
    """One choke-fed run: its scene and feeder, what it has recorded, its loop.Phase."""

    kind = "choke"

    def __init__(self, conf, out_dir, progress, bar, resume):
        super().__init__(conf, out_dir, progress, resume)
        self.feeder = Feeder(conf, self.geo, self.breaker)
        period = 2.0 * math.pi / conf.motion.w_ecc
        per_gyration = max(1, int(round(period / conf.feed.top_up_every_s)))
        self.interval = period / per_gyration
        self.batch_len = conf.steady.batch_gyrations * per_gyration      # intervals per batch
        self.window_len = conf.steady.window_gyrations * per_gyration
        self.state = None                             # steady.SteadyState of the last batch
        self.window = None                            # (first row, last row) of the window
        h = self.restore()
        self.resumed = h is not None
        if h is not None:
            self.feeder.restore(h["feeder"])
            self.window = tuple(h["window"]) if h["window"] is not None else None
            self.state = steady.SteadyState(**h["state"]) if h["state"] is not None else None
            progress(f"resumed from {self.resumed_from.path} at t = {self.sim.time:.3f} s")
        self.meter = run_bar(bar, conf.stop.time_s)

    def host(self):
        return dict(super().host(), window=self.window,
                    state=dataclasses.asdict(self.state) if self.state is not None else None,
                    feeder=self.feeder.state())

    # ---------------------------------------------------------------- operations

    def record(self, level, added):
        """Collect the exits and append a time-series row."""
        sim, geo, feeder = self.sim, self.geo, self.feeder
        self.out.collect(sim)
        b = sim.balls()
        z = b["x"][:, 2]
        in_chamber = (z > geo.exit_z) & (z <= geo.z_top)
        work, _ = sim.wall_work("mantle")
        self.rows.append(dict(time_s=sim.time, steps=sim.steps, fed_mass_kg=feeder.fed_mass,
                              fed_balls=feeder.fed_balls, balls_added=added,
                              mass_exited_kg=self.out.mass, balls_exited=len(self.out.rows),
                              holdup_kg=float(np.sum(b["mass"][in_chamber])),
                              machine_kg=float(np.sum(b["mass"])), balls_in_machine=len(z),
                              feed_level_mm=1e3 * level, mantle_work_j=work,
                              events=self.events()))

    def feed_and_record(self):
        self.record(*self.feeder.top_up(self.sim))

    def compact(self):
        active = self.rows[-1]["balls_in_machine"]
        if self.sim.n - active > max(COMPACT_AFTER, active):
            self.sim.compact()                    # record() has collected the exited balls

    def show(self):
        row = self.rows[-1]
        self.meter.update(self.sim.time, f"choke fed, {counted(row['balls_in_machine'], 'ball')}"
                                         f", {counted(row['events'], 'event')}")

    def detect(self):
        """At the end of each batch before the window: is the flow steady yet?"""
        k = len(self.rows) - 1                        # intervals done
        if self.window is None and k % self.batch_len == 0:
            flow, hold = batches(self.rows, self.batch_len)
            self.state = steady.detect(flow, hold, self.conf.steady.min_batches)
            if self.state.steady:
                self.window = (k, k + self.window_len)
                self.progress(f"t = {self.sim.time:.3f} s: {self.state.reason}; measuring "
                              f"{self.conf.steady.window_gyrations} gyrations")

    def stop(self):
        sim, conf = self.sim, self.conf
        if self.window is not None and len(self.rows) - 1 >= self.window[1]:
            return "steady state measured"
        if sim.time - self.out.last_exit >= conf.stop.stall_s and self.feeder.fed_balls:
            return "choked chamber"
        if sim.time >= conf.stop.time_s - 1e-12:
            if self.window is not None:
                return "time limit inside the measuring window"
            return "time limit: " + (self.state.reason if self.state else "no batch yet")
        return None

    def run(self):
        sim, failure, stop = self.sim, None, "time limit"
        try:
            if not self.resumed:
                sim.delete_wall("wall2")
                sim.start_gyration("mantle", t_start=0.0)
                self.feed_and_record()
            phase = loop.Phase(lambda: self.interval,
                               (self.feed_and_record, self.compact, self.show, self.detect),
                               self.stop)
            stop = loop.run(sim, phase, self.saver, self.host, self.breaker)
        except (SimulationError, ValueError) as exc:
            failure = exc
            stop = f"error: {exc}"
            self.out.collect(sim)
            if not self.rows:
                self.record(0.0, 0)
        self.meter.close(stop)
        summary = self.write(stop, failure)
        self.saver.remove()       # finished: a failed run keeps its checkpoints to look into
        return summary

    def write(self, stop, failure):
        """The run's tables and summary (scene.finish) from what it recorded: batches, the
        measuring window's capacity, power and kWh/t with their confidence intervals."""
        conf, sim, geo, breaker, feeder = self.conf, self.sim, self.geo, self.breaker, self.feeder
        rows, window, batch_len, state = self.rows, self.window, self.batch_len, self.state
        ts = pd.DataFrame(rows)
        prod = self.out.table()
        retained = scene.retained_table(sim)
        flow, hold = batches(rows, batch_len)
        t = ts["time_s"].to_numpy()
        edges = t[::batch_len]
        steady_from = state.start if state is not None and state.steady else len(flow)
        bt = pd.DataFrame(dict(start_s=edges[:-1], end_s=edges[1:], exit_flow_kg_s=flow,
                               holdup_kg=hold, steady=np.arange(len(flow)) >= steady_from))
        fed, out_mass = feeder.fed_mass, float(prod["mass_kg"].sum())
        inside = float(retained["mass_kg"].sum())
        summary = dict(stop_reason=stop, feed_mode="choke", fed_mass_kg=fed,
                       fed_balls=feeder.fed_balls, product_mass_kg=out_mass,
                       retained_mass_kg=inside,
                       mass_balance_error=(fed - out_mass - inside) / fed if fed > 0 else 0.0,
                       steady_from_s=float(edges[steady_from]) if steady_from < len(edges) - 1
                       else np.nan)
        win = pd.DataFrame(columns=prod.columns)
        if window is not None and window[1] < len(ts):
            a, z = ts.iloc[window[0]], ts.iloc[window[1]]
            span = z["time_s"] - a["time_s"]
            win = prod[(prod["exit_time_s"] > a["time_s"]) & (prod["exit_time_s"] <= z["time_s"])]
            w_edges = t[window[0]:window[1] + 1:batch_len]
            cap = steady.mean_ci(steady.batch_rates(t, ts["mass_exited_kg"].to_numpy(), w_edges))
            hci = steady.mean_ci(steady.batch_averages(t, ts["holdup_kg"].to_numpy(), w_edges))
            work = float(z["mantle_work_j"] - a["mantle_work_j"])
            mass = float(win["mass_kg"].sum())
            events = int(z["events"] - a["events"])
            _, sizes = stats.product_statistics(win["diameter_mm"].to_numpy(),
                                                win["mass_kg"].to_numpy(), feeder.fed_d,
                                                feeder.fed_m, conf.output.sieves_mm)
            summary.update(
                window_start_s=float(a["time_s"]), window_end_s=float(z["time_s"]),
                capacity_t_h=3.6 * cap.mean, capacity_ci_t_h=3.6 * cap.half_width,
                capacity_batches=cap.batches, window_product_kg=mass,
                window_capacity_t_h=3.6 * mass / span,
                mantle_power_kw=work / span / 1e3,
                specific_energy_kwh_t=work / mass / 3600.0 if mass > 0 else np.nan,
                holdup_kg=hci.mean, holdup_ci_kg=hci.half_width,
                window_events=events, events_per_t=events / (mass / 1e3) if mass > 0 else np.nan,
                **sizes)
        wall = self.clock.wall()
        summary.update(simulated_time_s=sim.time, breakage_events=self.events(),
                       ejected_fines=len(sim.ejected),
                       ejected_fines_kg=sum(e["mass_kg"] for e in sim.ejected),
                       final_balls=len(retained), steps=sim.steps, dt_s=sim.dt,
                       wall_time_s=wall, cpu_time_s=self.clock.cpu(),
                       particle_steps_per_s=float(np.sum(np.diff(ts["steps"]) *
                                                         ts["balls_in_machine"].to_numpy()[1:]))
                       / max(wall, 1e-300),
                       css_measured_mm=geo.css_measured * 1e3,
                       oss_measured_mm=geo.oss_measured * 1e3, **ledger.columns(sim))
        psd, _ = stats.product_statistics(win["diameter_mm"].to_numpy(), win["mass_kg"].to_numpy(),
                                          feeder.fed_d, feeder.fed_m, conf.output.sieves_mm)
        return scene.finish(conf, self.out_dir, dict(product=prod, window_product=win, psd=psd,
                                                     timeseries=ts, batches=bt,
                                                     retained=retained),
                            summary, breaker, failure)


def batches(rows, batch_len):
    """Exit mass flow (kg/s) and mean hold-up (kg) per batch of whole gyrations."""
    ts = pd.DataFrame(rows)
    t = ts["time_s"].to_numpy()
    edges = t[::batch_len]
    if len(edges) < 2:
        return np.zeros(0), np.zeros(0)
    return (steady.batch_rates(t, ts["mass_exited_kg"].to_numpy(), edges),
            steady.batch_averages(t, ts["holdup_kg"].to_numpy(), edges))
