"""The crusher scene's parts that its two run modes share (crusher.py runs a batch,
choke.py a choke-fed chamber): the scene built from a config, the products collected
at the exit, the breaker's state for a checkpoint, the retained balls and the files a
finished or failed run writes.
"""
import numpy as np
import pandas as pd

from . import config as cfg
from . import checkpoint, geometry, io, machine, runtime
from .loop import Stopwatch
from .simulation import Simulation

EVENT_COLUMNS = ["time_s", "parent_id", "diameter_mm", "q_pa", "strength_pa", "x_m", "y_m", "z_m",
                 "n_fragments", "generation", "fragment_ids", "fragment_diameters_mm",
                 "parent_strain_j", "freeze_cycles", "freeze_end", "freeze_residual",
                 "freeze_energy_start_j", "freeze_energy_end_j", "freeze_wall_s"]
PRODUCT_COLUMNS = ["id", "exit_time_s", "diameter_mm", "contact_diameter_mm", "mass_kg",
                   "generation"]


class Run:
    """How both run modes start: the scene built, nothing recorded yet, a checkpointer, and
    the checkpoint to resume from (None: a fresh start). kind: 'crusher' or 'choke'."""

    kind = None

    def __init__(self, conf, out_dir, progress, resume):
        self.conf, self.out_dir, self.progress = conf, out_dir, progress
        self.resumed_from = checkpoint.resume_point(conf, out_dir, self.kind, resume)
        self.clock = Stopwatch()
        self.sim, self.geo, self.d, self.breaker = build(conf)
        self.saver = checkpoint.checkpointer(conf, out_dir, self.kind)
        self.out, self.rows = Products(), []

    def restore(self):
        """Put back what the checkpoint holds of the simulation, the breaker, the products,
        the time series and the clocks; returns its host record for the rest (None on a
        fresh start)."""
        ck = self.resumed_from
        if ck is None:
            return None
        h = ck.host
        checkpoint.restore(self.sim, ck)
        restore_breaker(self.breaker, h["breaker"])
        self.out, self.rows = Products(**h["products"]), h["rows"]
        self.clock = Stopwatch(h["wall_s"], h["cpu_s"])
        return h

    def host(self):
        """The state a checkpoint keeps beside the simulation's (a mode adds its own)."""
        return dict(products=self.out.state(), rows=self.rows,
                    breaker=breaker_state(self.breaker), wall_s=self.clock.wall(),
                    cpu_s=self.clock.cpu())

    def events(self):
        return len(self.breaker.events) if self.breaker else 0


def build(conf: cfg.CrusherConfig):
    """(Simulation, CrusherGeometry, feed diameters, Breaker or None) for a config; nothing
    runs. Batch mode places the feed.n balls in the bin; choke mode starts empty. The
    bin is sized from the feed (config.crusher_geometry)."""
    n = conf.numerics
    runtime.init(n.arch, n.precision, n.threads)
    params = conf.geometry.params()
    geo = cfg.crusher_geometry(conf)
    place_feed = conf.feed.mode == "batch"
    w_ecc = conf.motion.w_ecc
    w_spin = geometry.spin_rate(conf.motion.spin, params, w_ecc, conf.motion.w_spin_given)
    motion = geo.mantle_motion(w_ecc, w_spin)
    c = conf.contact
    bc = conf.breakage
    d_max = conf.feed.d_max
    if place_feed:
        d, x = cfg.placed_feed(conf)
        d_max = d.max()
    else:
        d, x = np.zeros(0), np.zeros((0, 3))
    lo, hi, exit_radius = machine.domain(geo, d_max)
    wall_list = machine.machine_walls(geo, motion, w_ecc, w_spin, c,
                                      conf.feed.d_max, bottom=lo[2])
    # a batch without breakage holds exactly its feed; fragments multiply the ball count
    # and a choke feed keeps arriving, and growing past the capacity recompiles the
    # kernels (seconds), so those start with room for a few generations
    fixed_count = place_feed and not bc.enabled
    sim = Simulation(
        domain=(lo, hi), walls=wall_list, max_radius=d_max / 2,
        material=conf.material.model(), contact=c.to_contact(), dt=n.dt, dt_safety=n.dt_safety,
        skin_ratio=n.skin_ratio, kernel_mode=n.kernel_mode,
        capacity=conf.feed.n if fixed_count else max(8 * conf.feed.n, 4096),
        ledger=conf.output.energy_ledger, **bc.engine_switches())
    breaker = bc.breaker()
    if place_feed:
        strength = breaker.strengths(d) if breaker else None
        sim.add_balls(x, d / 2, strength=strength)
    sim.set_exit(geo.exit_z, exit_radius)
    sim.set_speed_bound(n.max_speed_m_s)
    sim.set_eject_unbreakable(bc.enabled)
    return sim, geo, d, breaker


def breaker_state(breaker):
    if breaker is None:
        return None
    return dict(rng=checkpoint.rng_state(breaker.rng), events=breaker.events,
                freeze_cycles=breaker.freeze_cycles, freezes=breaker.freezes,
                freezes_unrelaxed=breaker.freezes_unrelaxed, freeze_wall_s=breaker.freeze_wall_s)


def restore_breaker(breaker, state):
    if breaker is None:
        return
    checkpoint.set_rng_state(breaker.rng, state["rng"])
    breaker.events = list(state["events"])
    for name in ("freeze_cycles", "freezes", "freezes_unrelaxed", "freeze_wall_s"):
        setattr(breaker, name, state[name])


class Products:
    """The balls that have left through the exit, collected from the store once each."""

    def __init__(self, rows=(), recorded=(), last_exit=0.0):
        self.rows = list(rows)
        self.recorded = set(recorded)
        self.last_exit = last_exit
        self.mass = 0.0                 # kg exited, summed in the order of exit
        for p in self.rows:
            self.mass += p["mass_kg"]

    def collect(self, sim):
        """Add the balls that left since the last call; returns all_balls()."""
        b = sim.all_balls()
        for i in np.flatnonzero((b["active"] == 0) & (b["exit_time"] > 0)):
            if b["ident"][i] not in self.recorded:
                self.recorded.add(b["ident"][i])
                self.rows.append(dict(id=int(b["ident"][i]), exit_time_s=float(b["exit_time"][i]),
                                      diameter_mm=2e3 * float(b["radius"][i]),
                                      contact_diameter_mm=2e3 * float(b["radius"][i]
                                                                      * (1.0 - b["shrink"][i])),
                                      mass_kg=float(b["mass"][i]),
                                      generation=int(b["generation"][i])))
                self.last_exit = max(self.last_exit, float(b["exit_time"][i]))
                self.mass += float(b["mass"][i])
        return b

    def state(self):
        return dict(rows=self.rows, recorded=sorted(int(i) for i in self.recorded),
                    last_exit=self.last_exit)

    def table(self):
        return pd.DataFrame(self.rows, columns=PRODUCT_COLUMNS).sort_values(["exit_time_s", "id"])


def retained_table(sim):
    """The balls still in the machine: id, diameter, mass, generation, position."""
    b = sim.balls()
    return pd.DataFrame(dict(id=b["ident"], diameter_mm=2e3 * b["radius"], mass_kg=b["mass"],
                             generation=b["generation"], x_m=b["x"][:, 0], y_m=b["x"][:, 1],
                             z_m=b["x"][:, 2]))


def finish(conf, out_dir, tables, summary, breaker, failure):
    """Write a run's tables (name -> DataFrame, each to name.csv), its breakage events,
    its resolved configuration and, last, its summary into out_dir; then re-raise the
    failure that stopped the run, if any (the tables keep what it made up to there).
    summary.csv comes last because it marks the run finished (a resumed sweep keeps a
    case that has one), so a process killed before it leaves an unfinished case."""
    for name, table in tables.items():
        io.write_csv(table, f"{out_dir}/{name}.csv")
    io.write_csv(pd.DataFrame(breaker.events if breaker else [], columns=EVENT_COLUMNS),
                 f"{out_dir}/events.csv")
    io.write_yaml(cfg.to_dict(conf), f"{out_dir}/config_resolved.yaml",
                  header="resolved configuration of this run (rerun with taichi-crusher run)")
    io.write_csv(pd.DataFrame([summary]), f"{out_dir}/summary.csv")
    if failure is not None:
        raise failure
    return summary
