"""The contact laws as small Taichi functions: PFC's linear law and Hertz-Mindlin.

The engine compiles one of them in (``Shape.law``, config
``contact.model``); both share the shear spring, its Coulomb cap and the dashpots,
and both read the same two per-body moduli, combined like springs in series,
``series(a, b) = a b / (a + b)``:

linear (Itasca PFC3D 4.0, "linear contact model"): the moduli are the ball
    stiffnesses k_n = 4 R E, k_s = ratio x k_n (walls: 1e13 N/m), so
    K_n = k_nA k_nB / (k_nA + k_nB), K_s likewise; F_n = K_n delta.
hertz_mindlin (Hertz 1882, Mindlin 1949, in the form LIGGGHTS and EDEM use): the
    moduli are E / (1 - nu^2) and E / (2 (2 - nu) (1 + nu)), so their series sums
    are E* (1/E* = (1 - nu_A^2)/E_A + (1 - nu_B^2)/E_B) and G* (1/G* =
    2 (2 - nu_A)(1 + nu_A)/E_A + ...); F_n = 4/3 E* sqrt(R*) delta^(3/2) and the
    tangent stiffnesses S_n = dF_n/d delta = 2 E* sqrt(R* delta), k_t = 8 G* sqrt(R* delta),
    R* = R_A R_B / (R_A + R_B) (a wall: R* = R of the ball).

Normal force: spring plus dashpot, no tension in the spring. Shear force
incremental: F_s <- rotate(F_s) + K_s v_t dt (K_s the current k_t under Hertz),
capped |F_s| <= mu F_n (Coulomb; the cap uses the spring force, as PFC does).
Dashpots c = 2 beta sqrt(m_c K) for the linear law and c = 2 sqrt(5/6) beta
sqrt(m_c S) with S the current S_n or k_t for Hertz (LIGGGHTS's gamma_n, gamma_t),
m_c = m_A m_B / (m_A + m_B) (ball-wall: m_c = m); the normal dashpot acts over the
whole contact, tension included (PFC's default dashpot mode: the linear law then
gives e = exp(-pi beta / sqrt(1 - beta^2)) exactly); no shear dashpot while the
contact slides.
"""
from dataclasses import dataclass
import math

import numpy as np
import taichi as ti

LAWS = ("linear", "hertz_mindlin")
LINEAR, HERTZ_MINDLIN = 0, 1
#: (normal, shear) factors from a damping ratio beta to the ratios linear_law takes at
#: Hertz's secant stiffnesses (hertz_secant)
HERTZ_BETA_SCALE = (math.sqrt(5.0 / 4.0), math.sqrt(5.0 / 6.0))


def hertz_moduli(youngs, poisson):
    """The two per-body moduli of Hertz-Mindlin (Pa): (E / (1 - nu^2),
    E / (2 (2 - nu) (1 + nu))), whose series sums are E* and G*."""
    return youngs / (1.0 - poisson ** 2), youngs / (2.0 * (2.0 - poisson) * (1.0 + poisson))


def hertz_overlap(estar, rstar, mc, speed):
    """Largest overlap (m) of an undamped Hertz impact at normal speed ``speed``:
    (15 m_c v^2 / (16 E* sqrt(R*)))^(2/5) (Johnson, Contact Mechanics, 11.2)."""
    return (15.0 * mc * speed ** 2 / (16.0 * estar * rstar ** 0.5)) ** 0.4


def rayleigh_time(radius, material):
    """The Rayleigh time step (s) of a ball of ``radius`` (m) of ``material``: pi R
    sqrt(rho / G) / (0.1631 nu + 0.8766), G = E / (2 (1 + nu)) (Li, Xu & Thornton 2005),
    the rule EDEM and Rocky quote for Hertz."""
    shear = material.youngs_modulus / (2.0 * (1.0 + material.poisson_ratio))
    return (math.pi * radius * math.sqrt(material.density / shear)
            / (0.1631 * material.poisson_ratio + 0.8766))


def hertz_wall_stiffness(normal_modulus, shear_modulus, radius, mass, speed):
    """Tangent stiffnesses (S_n, k_t) (N/m) of a ball (its two Hertz moduli, radius,
    mass; floats or arrays) on a rigid wall (E* = its own modulus, R* = r) at the
    overlap of an impact at ``speed``: the lone-ball bound of the time step
    (Simulation.critical_dt, and config's check of a fixed dt)."""
    a = (radius * hertz_overlap(normal_modulus, radius, mass, speed)) ** 0.5
    return 2.0 * normal_modulus * a, 8.0 * shear_modulus * a


@ti.func
def series(ka, kb):
    """Stiffness of two springs in series, k_a k_b / (k_a + k_b)."""
    return ka * kb / (ka + kb)


@ti.func
def dashpot(beta, mc, k):
    """Viscous coefficient c = 2 beta sqrt(m_c k) (N s/m)."""
    return 2.0 * beta * ti.sqrt(mc * k)


@ti.func
def linear_law(n, delta, vrel, kn, ks, cn, cs, mu, fs_old, dt_inc):
    """Force on body A of a contact with body B.

    n: unit normal from A towards B; delta: overlap (> 0);
    vrel: velocity of B's material point at the contact relative to A's;
    kn, ks: contact stiffnesses; cn, cs: dashpot coefficients;
    fs_old: stored shear spring force on A; dt_inc: time over which vrel acts
    (the step, or 0 for a re-evaluation that must not load the spring).
    Returns (force on A, new stored shear force on A, 1 if sliding else 0).
    """
    vn = vrel.dot(n)
    vt = vrel - vn * n
    fn_spring = kn * delta
    # rotate the stored shear force into the current tangent plane, keeping its size
    fs = fs_old - fs_old.dot(n) * n
    old_size = fs_old.norm()
    new_size = fs.norm()
    if new_size > 0.0:
        fs *= old_size / new_size
    fs += ks * dt_inc * vt
    cap = mu * fn_spring
    size = fs.norm()
    sliding = 0
    shear = fs
    if size > cap:
        sliding = 1
        if size > 0.0:
            fs *= cap / size
        shear = fs
    else:
        shear = fs + cs * vt
    force = -(fn_spring - cn * vn) * n + shear
    return force, fs, sliding


@ti.func
def friction_work(n, vt, ks, cap, fs_old, dt_inc):
    """Work (J) friction does over a step in which linear_law's contact slides: cap x
    the slip (|trial| - cap) / ks, the trial shear force being what the spring would
    hold without the Coulomb cap (fs_old turned into the tangent plane, plus ks dt vt;
    Yade counts its plastic dissipation so). 0 where ks = 0 (Hertz at an overlap that
    rounds to 0: cap = 0 too, no force, no work)."""
    work = 0.0
    if ks > 0.0:
        trial = fs_old - fs_old.dot(n) * n
        size = trial.norm()
        if size > 0.0:
            trial *= fs_old.norm() / size
        trial += ks * dt_inc * vt
        work = cap * (trial.norm() - cap) / ks
    return work


@ti.func
def hertz_stiffness(estar, gstar, rstar, delta):
    """Tangent stiffnesses (S_n, k_t) = (2 E* a, 8 G* a), a = sqrt(R* delta) (N/m)."""
    a = ti.sqrt(rstar * ti.max(delta, 0.0))
    return 2.0 * estar * a, 8.0 * gstar * a


@ti.func
def hertz_secant(estar, gstar, rstar, delta):
    """Hertz-Mindlin as linear_law's (kn, ks) at overlap delta: the secant normal
    stiffness 4/3 E* sqrt(R* delta), so that kn delta = 4/3 E* sqrt(R*) delta^(3/2),
    and the tangent shear stiffness k_t = 8 G* sqrt(R* delta), for the incremental
    shear spring. linear_law's dashpots 2 beta sqrt(m_c K) at these K are Hertz's
    2 sqrt(5/6) beta sqrt(m_c S) once beta is scaled by HERTZ_BETA_SCALE: S_n = 3/2 x
    the secant, so the normal ratio by sqrt(5/6 x 3/2) = sqrt(5/4), the shear one by
    sqrt(5/6) (the engine keeps the scaled ratios: Simulation.set_damping)."""
    a = ti.sqrt(rstar * delta)
    return 4.0 / 3.0 * estar * a, 8.0 * gstar * a


@ti.func
def normal_energy(law: ti.template(), kn, rstar, delta):
    """Strain energy (J) of the normal spring at overlap delta > 0: K_n delta^2 / 2
    (linear; kn the series stiffness) or 8/15 E* sqrt(R*) delta^(5/2) (Hertz; kn = E*)."""
    energy = 0.0
    if ti.static(law == LINEAR):
        energy = 0.5 * kn * delta * delta
    else:
        energy = 8.0 / 15.0 * kn * ti.sqrt(rstar * delta) * delta * delta
    return energy


# The laws' parameters, as Simulation takes them (config/ builds them from the YAML)

@dataclass(frozen=True)
class Material:
    """Ball material: density (kg/m^3), Young's modulus E (Pa), ks/kn ratio (linear
    law), Poisson's ratio nu (Hertz-Mindlin).

    PFC's linear model gives each ball kn = 4 R E (Itasca 2008) and ks = ratio * kn.
    """
    density: float = 2650.0
    youngs_modulus: float = 70e9
    stiffness_ratio: float = 1.0
    poisson_ratio: float = 0.25

    def kn(self, radius):
        return 4.0 * np.asarray(radius) * self.youngs_modulus

    def moduli(self, radius, model="linear"):
        """The balls' (normal, shear) moduli in the engine's law (contact.py), (n,) each:
        (4 R E, ratio x 4 R E) for the linear law, (E / (1 - nu^2),
        E / (2 (2 - nu)(1 + nu))) for Hertz-Mindlin."""
        if model == "linear":
            kn = self.kn(radius)
            return kn, self.stiffness_ratio * kn
        shape = np.shape(radius)
        en, es = hertz_moduli(self.youngs_modulus, self.poisson_ratio)
        return np.full(shape, en), np.full(shape, es)


@dataclass(frozen=True)
class Contact:
    """Contact law (contact.LAWS), damping ratios beta (normal, shear; None: the normal
    one), friction, local damping; for Hertz-Mindlin the impact speed (m/s) whose
    overlap the time step assumes for a contact not yet that deep (critical_dt)."""
    damping_ratio: float = 0.11
    shear_damping_ratio: float = None
    friction: float = 0.37
    local_damping: float = 0.0
    model: str = "linear"
    reference_speed: float = 5.0

    def __post_init__(self):
        if self.model not in LAWS:
            raise ValueError(f"contact model must be one of {', '.join(LAWS)}, got {self.model!r}")
        if not self.reference_speed > 0:
            raise ValueError(f"reference_speed must be > 0 m/s, got {self.reference_speed}")

    @property
    def law(self):
        return LINEAR if self.model == "linear" else HERTZ_MINDLIN
