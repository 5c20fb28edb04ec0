"""The energy ledger of a scene whose engine is built with ``ledger`` (Simulation(ledger=
True), ``output.energy_ledger``; Simulation.ledger()): where the walls' work goes.

    brought_in + wall_work = mechanical + lost_dashpot + lost_friction + lost_local
                             + lost_breakage + carried_out + residual

brought_in: the kinetic and gravity energy of the balls the host added (the feed; not
fragments); wall_work: every wall's work on the balls; mechanical: what the balls hold
now (kinetic, rotational, gravity and strain energy, Simulation.energy()'s total); the
losses the kernels integrate over each step (fields.LEDGER: the dashpots' cn vn^2 +
cs |vt|^2, sliding friction's cap x slip, local damping's alpha |F . v|); lost_breakage:
the kinetic and strain energy a breakage pass took away (the ledger's residual after
the pass less before it, so the steps of a freeze inside the pass count once);
carried_out: the kinetic and gravity energy of the balls that left through the exit or
were ejected. The residual is what the integration's error (rectangle rules over the
step) and host edits the ledger does not see (Simulation.set_balls) leave.
"""
import numpy as np

from .engine.fields import LEDGER


def energy_of(balls, gravity):
    """Kinetic, rotational and gravity energy (J) of ball columns (state.ball_columns)."""
    m = balls["mass"]
    return float(np.sum(0.5 * m * np.sum(balls["v"] ** 2, axis=1)
                        + 0.5 * balls["inertia"] * np.sum(balls["w"] ** 2, axis=1)
                        - m * (balls["x"] @ np.asarray(gravity, float))))


class Ledger:
    """Simulation's energy ledger (a mixin: Simulation(ledger=True) compiles it in)."""

    def ledger(self):
        """{term: J} of the ledger above now; None unless the engine has one."""
        e = self.engine
        if not e.shape.ledger:
            return None
        out = {name: float(getattr(e.state, name)[None]) for name in LEDGER}
        out["wall_work"] = float(np.sum(e.walls.work.to_numpy()))
        out["mechanical"] = self.energy()["total"]
        out["residual"] = (out["brought_in"] + out["wall_work"] - out["mechanical"]
                           - out["carried_out"]
                           - sum(out[n] for n in LEDGER if n.startswith("lost_")))
        return out

    def _bring_in(self, balls):
        """Count the energy of new balls the host adds (not fragments: breakage counts
        those)."""
        if self.engine.shape.ledger:
            self.engine.state.brought_in[None] += energy_of(balls, self.engine.model.gravity[None])

    def _replace(self, on_breakage, slots):
        """Run a breakage pass (``on_breakage(self, slots)``, then a prime if it left the
        forces stale), counting what it took from the balls as lost_breakage."""
        before = self.ledger()
        on_breakage(self, slots)
        if not self._primed:
            self.prime()
        if before is not None:
            self.engine.state.lost_breakage[None] += self.ledger()["residual"] - before["residual"]


def columns(sim):
    """The summary.csv columns of the ledger (energy_<term>_j; none without one)."""
    terms = sim.ledger()
    return {} if terms is None else {f"energy_{k}_j": v for k, v in terms.items()}
