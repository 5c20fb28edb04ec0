"""Breakage by particle replacement (physics.md §2-3): strengths, criterion, splits.

Ball stress (compression positive; Christoffersen et al. 1981, PFC's measure):
    sigma_ij = -(1/V) sum_c (x_c - x_p)_i F^c_j,   V = 4/3 pi R^3, symmetrised,
accumulated in the force kernels. Octahedral shear stress
    q = 1/3 sqrt((s1-s2)^2 + (s1-s3)^2 + (s2-s3)^2) = sqrt(dev(sigma):dev(sigma) / 3),
so the kernels test q without an eigen-solve; principal axes are computed here,
on the host, for the few balls that break. A sphere squeezed between platens
by F has q = (2 sqrt 2 / pi) F / d^2 = 0.9003 F / d^2 (the paper's q = 0.9 sigma).

Strengths: Weibull survival P_s = exp(-(sigma / sigma0(d))^m) with the size
effect sigma0(d) = sigma0_ref (d / d0)^b (Table 4: 18.2 MPa, 28 mm, -1.1, 2.65),
sampled as sigma_s = sigma0(d) (-ln U)^(1/m). Criterion 'q': break when
q >= 0.9 sigma_s. Criterion 'contact_force' (de Bono & McDowell, Geotechnique
2016): break when the largest contact force >= sigma_s d^2 (the force a platen
test at that strength would reach). Balls below d_min never break.

Splits keep the mass exactly (fragment masses are fractions of the parent's,
the last one the remainder) and place every fragment inside the parent on
the minor principal axis n3 (the least compressive direction).
"""
import math

import numpy as np

from .engine.status import FORCE_CRITERION, NO_BREAKAGE, Q_CRITERION, SimulationError

RELAXATIONS = ("expand", "inscribed", "grow", "freeze", "memory", "none")
SPLITS = ("triple", "equal")
DEFAULT_SEED = 7    # of strengths and split axes (BreakageConfig.seed)
GROW_START = 0.25   # contact radius / radius at birth: siblings disjoint needs <= 0.29 (triple)
TRIPLE_FRACTIONS = (0.6, 0.3, 0.1)
EQUAL_FRACTIONS = (0.5, 0.5)
#: relaxations whose fragments have a contact radius other than their radius
#: (the engine compiles scaled contact radii in for them: Simulation(grow=True))
SCALED_CONTACTS = ("expand", "inscribed", "grow")
PLATEN_Q_FACTOR = 2.0 * math.sqrt(2.0) / math.pi      # q = 0.9003 F / d^2
CRITERIA = {"q": Q_CRITERION, "contact_force": FORCE_CRITERION}


def engine_switches(relaxation="memory", criterion="q", enabled=True):
    """Simulation keyword arguments that compile in what a breakage model needs:
    its criterion, local damping (the freeze), scaled contact radii (expand,
    inscribed, grow) and contacts that remember their birth overlap (memory)."""
    if not enabled:
        return dict(breakage=NO_BREAKAGE, local_damping=False, grow=False, memory=False)
    return dict(breakage=CRITERIA[criterion], local_damping=relaxation == "freeze",
                grow=relaxation in SCALED_CONTACTS, memory=relaxation == "memory")


def size_scaled_sigma0(d, sigma0_ref, d0, b):
    """sigma0(d) = sigma0_ref (d / d0)^b (units of sigma0_ref)."""
    return sigma0_ref * (np.asarray(d, float) / d0) ** b


def weibull_strengths(d, sigma0_ref, d0, b, m, d_min, rng):
    """One strength per diameter: sigma0(d) (-ln U)^(1/m); 0 (unbreakable) below d_min."""
    d = np.asarray(d, float)
    u = rng.uniform(0.0, 1.0, size=d.shape)
    u = np.where(u <= 0.0, np.finfo(float).tiny, u)
    s = size_scaled_sigma0(d, sigma0_ref, d0, b) * (-np.log(u)) ** (1.0 / m)
    return np.where(d < d_min, 0.0, s)


def octahedral_shear(sigma):
    """q of stress tensor(s) (..., 3, 3): sqrt(dev:dev / 3)."""
    sigma = np.asarray(sigma, float)
    p = np.trace(sigma, axis1=-2, axis2=-1) / 3.0
    dev = sigma - p[..., None, None] * np.eye(3)
    return np.sqrt(np.sum(dev * dev, axis=(-2, -1)) / 3.0)


def principal(sigma, rng, rel_tol=1e-9, major=False):
    """(s1, s2, s3, n3): principal stresses s1 >= s2 >= s3 and the minor axis n3
    (with ``major``, also the major axis n1, perpendicular to n3, as a fifth item).

    When s2 == s3 (to rel_tol of the largest magnitude, e.g. platen loading) the
    minor axis is drawn uniformly in that plane from ``rng``.
    """
    sym = 0.5 * (np.asarray(sigma, float) + np.asarray(sigma, float).T)
    vals, vecs = np.linalg.eigh(sym)                    # ascending
    s3, s2, s1 = vals
    n3 = vecs[:, 0]
    scale = max(np.max(np.abs(vals)), np.finfo(float).tiny)
    if abs(s2 - s3) <= rel_tol * scale:
        phi = rng.uniform(0.0, 2.0 * math.pi)
        n3 = math.cos(phi) * vecs[:, 0] + math.sin(phi) * vecs[:, 1]
    if major:
        return s1, s2, s3, n3 / np.linalg.norm(n3), vecs[:, 2]
    return s1, s2, s3, n3 / np.linalg.norm(n3)


def split(kind, centre, radius, mass, axis):
    """Fragments of one parent: (centres (k, 3), radii (k,), masses (k,)).

    triple: 60 / 30 / 10 % by mass, radii 0.8434 R, 0.6694 R, 0.4642 R; the 60 %
    piece touches the parent surface on +n3, the 30 % on -n3, the 10 % sits at
    the +n3 end (physics.md §3). equal: two halves, radius 2^(-1/3) R = 0.7937 R,
    at +-(R - r) n3. Each fragment lies inside the parent: |c_i - c| + r_i <= R.
    """
    fractions = {"triple": TRIPLE_FRACTIONS, "equal": EQUAL_FRACTIONS}[kind]
    masses = np.array([f * mass for f in fractions[:-1]])
    masses = np.append(masses, mass - masses.sum())
    radii = radius * np.cbrt(masses / mass)
    signs = np.array([1.0, -1.0, 1.0]) if kind == "triple" else np.array([1.0, -1.0])
    axis = np.asarray(axis, float) / np.linalg.norm(axis)
    offsets = signs[:, None] * (radius - radii)[:, None] * axis[None, :]
    return np.asarray(centre, float) + offsets, radii, masses


def inscribed_layout(kind):
    """(factor s, axial offsets, radial offsets) of the split's spheres scaled by one
    common factor s until they fit inside the parent without touching each other,
    for a parent of radius 1 (relaxation 'inscribed', physics.md §4).

    The two largest pieces lie on the split axis n3 against the parent's surface on
    either side and touch each other, which is the largest common factor two
    spheres of radii s a1, s a2 inside a unit sphere allow: s = 1 / (a1 + a2)
    (a_i = cube root of the mass fraction; triple 0.6610, equal 0.6300). The
    triple split's 10 % piece sits against the surface in the plane where the two
    touch, on an axis perpendicular to n3 (the major principal axis), where it
    clears both (checked below).
    """
    fractions = {"triple": TRIPLE_FRACTIONS, "equal": EQUAL_FRACTIONS}[kind]
    a = np.cbrt(np.asarray(fractions))
    s = 1.0 / (a[0] + a[1])
    axial = np.array([1.0 - s * a[0], -(1.0 - s * a[1])])
    radial = np.zeros(2)
    if kind == "triple":
        z3 = 1.0 - 2.0 * s * a[0]                  # the plane where 1 and 2 touch
        axial = np.append(axial, z3)
        radial = np.append(radial, math.sqrt((1.0 - s * a[2]) ** 2 - z3 ** 2))
    return s, axial, radial


def _check_layouts():
    for kind in ("triple", "equal"):
        s, ax, rad = inscribed_layout(kind)
        fr = {"triple": TRIPLE_FRACTIONS, "equal": EQUAL_FRACTIONS}[kind]
        r = s * np.cbrt(np.asarray(fr))
        c = np.column_stack([rad, np.zeros_like(ax), ax])
        assert np.all(np.linalg.norm(c, axis=1) + r <= 1.0 + 1e-12), kind
        for i in range(len(r)):
            for j in range(i + 1, len(r)):
                assert np.linalg.norm(c[i] - c[j]) >= r[i] + r[j] - 1e-12, (kind, i, j)


_check_layouts()


class Breaker:
    """Replaces balls that reached their strength by fragments; logs every event.

    kind: 'triple' or 'equal'; strengths: sigma0_ref (Pa), d0 (m), b, m, d_min (m);
    relaxation: 'inscribed' (no knob: the split's spheres scaled down by one common
    factor until they fit inside the parent without touching, inscribed_layout;
    each keeps its exact mass share, so its radius, the one sizes, strengths and
    stresses are reported for, is the mass-equivalent one and its contact sphere
    (1 - shrink) x that, for good), 'expand' (no knob either: placed as
    'inscribed', then each step every such fragment regrows into half the
    smallest gap around it, Engine.finish_ball, so it regains its size as fast as
    the bed makes room and never overlaps by growing), 'freeze' (the paper's freeze state,
    relax.freeze), 'grow' (fragments grow into place: each starts with a contact
    radius of GROW_START x its radius, small enough that siblings do not touch,
    and grows at ``grow_speed`` m/s to its radius; its mass is its full share
    from birth), 'memory' (no knob: the split's fragments at their full size where it
    puts them, inside the parent along the minor principal axis, and every contact
    they are born with, siblings, neighbours and walls, remembers its birth overlap
    and pushes only beyond it: no energy injected, Forces.remembered) or 'none'.
    Expand, inscribed and grow need a Simulation built with grow=True (scaled contact
    radii, SCALED_CONTACTS), memory one built with memory=True (engine_switches gives
    both; a handler on a Simulation built for another relaxation raises). A fragment's own fragments are placed and
    sized inside its current contact sphere, so a split never creates an overlap
    its parent did not have. Growing pushes neighbours at up to grow_speed: keep
    it below the flow's own speeds.
    rng: numpy Generator (strengths, axes).
    """

    def __init__(self, kind="triple", sigma0_ref=18.2e6, d0=0.028, b=-1.1, m=2.65, d_min=0.004,
                 relaxation="memory", rng=None, freeze_max_cycles=5000,
                 grow_speed=0.5, freeze_energy_tolerance=1.0, max_events=None):
        if kind not in SPLITS:
            raise ValueError(f"breakage.split must be triple or equal, got {kind!r}")
        if relaxation not in RELAXATIONS:
            raise ValueError(f"breakage.relaxation must be one of {RELAXATIONS}, "
                             f"got {relaxation!r}")
        self.kind = kind
        self.params = dict(sigma0_ref=sigma0_ref, d0=d0, b=b, m=m, d_min=d_min)
        self.relaxation = relaxation
        self.rng = rng if rng is not None else np.random.default_rng(DEFAULT_SEED)
        self.freeze_max_cycles = freeze_max_cycles
        self.grow_speed = float(grow_speed)
        self.freeze_energy_tolerance = float(freeze_energy_tolerance)
        self.max_events = max_events
        self.events = []
        self.freeze_cycles = 0
        self.freezes = 0
        self.freezes_unrelaxed = 0   # freezes that ended jammed or at the cycle cap
        self.freeze_wall_s = 0.0
        self.last_freeze = None      # relax.FreezeLog of the latest freeze
        self.next_ident = None

    def strengths(self, diameters):
        return weibull_strengths(diameters, rng=self.rng, **self.params)

    def __call__(self, sim, slots):
        """on_breakage handler for Simulation.run."""
        if (sim.scaled_contacts != (self.relaxation in SCALED_CONTACTS)
                or sim.remembers_overlap != (self.relaxation == "memory")):
            raise ValueError(
                f"breakage.relaxation {self.relaxation!r} needs Simulation(grow="
                f"{self.relaxation in SCALED_CONTACTS}, memory={self.relaxation == 'memory'}) "
                f"(engine_switches gives them); this one was built with grow="
                f"{sim.scaled_contacts}, memory={sim.remembers_overlap}")
        if self.relaxation == "expand":
            sim.set_regrow(True)
        data = sim.all_balls()
        new = {k: [] for k in ("x", "radius", "mass", "v", "w", "generation", "grow0", "shrink")}
        t = sim.time
        parents = []
        for slot in slots:
            r = float(data["radius"][slot])
            sigma = sim.ball_stress(slot)
            strain = sim.strain_energy(slot)
            s1, s2, s3, n3, n1 = principal(sigma, self.rng, major=True)
            centres, radii, masses = split(self.kind, data["x"][slot], r, data["mass"][slot], n3)
            k = len(radii)
            # the parent's contact sphere now, relative to its radius (1 but for
            # growing or inscribed fragments): the fragments go inside it
            g = sim.contact_radius(slot) / r if sim.scaled_contacts else 1.0
            if self.relaxation in ("inscribed", "expand"):
                # and clear of the neighbours and walls it pressed on when it failed:
                # a fragment placed against the parent's surface would inherit that
                # contact's overlap, and the 10 % piece (on the major axis, where the
                # load came from) be shot out with the parent's strain energy
                g = min(g, sim.free_radius(slot) / r)
                s, axial, radial = inscribed_layout(self.kind)
                centres = data["x"][slot] + g * r * (axial[:, None] * n3[None, :]
                                                     + radial[:, None] * n1[None, :])
                new["shrink"].append(np.full(k, 1.0 - s * g))
                new["grow0"].append(np.ones(k))
            elif self.relaxation == "grow":
                centres = data["x"][slot] + g * (centres - data["x"][slot])
                new["grow0"].append(np.full(k, GROW_START * g))
                new["shrink"].append(np.zeros(k))
            else:
                new["grow0"].append(np.ones(k))
                new["shrink"].append(np.zeros(k))
            new["x"].append(centres)
            new["radius"].append(radii)
            new["mass"].append(masses)
            new["v"].append(np.repeat(data["v"][slot][None], k, 0))
            new["w"].append(np.repeat(data["w"][slot][None], k, 0))
            new["generation"].append(np.full(k, data["generation"][slot] + 1))
            parents.append(dict(time_s=sim.time, parent_id=int(data["ident"][slot]),
                                diameter_mm=2e3 * r, q_pa=float(octahedral_shear(sigma)),
                                strength_pa=float(data["strength"][slot]),
                                x_m=float(data["x"][slot][0]), y_m=float(data["x"][slot][1]),
                                z_m=float(data["x"][slot][2]), n_fragments=k,
                                generation=int(data["generation"][slot]), parent_strain_j=strain))
        arrays = {k: np.concatenate(v) for k, v in new.items()}
        n_new = len(arrays["mass"])
        extra = dict(grow0=arrays["grow0"], shrink=arrays["shrink"], birth_time=np.full(n_new, t),
                     relax_until=np.full(n_new, t))
        if self.relaxation == "grow":
            extra["relax_until"] += (1.0 - arrays["grow0"]) * arrays["radius"] / self.grow_speed
        if self.relaxation == "memory":
            extra["born"] = np.ones(n_new, np.int32)
        fresh = sim.add_balls(arrays["x"], arrays["radius"], v=arrays["v"], w=arrays["w"],
                              mass=arrays["mass"], generation=arrays["generation"],
                              strength=self.strengths(2 * arrays["radius"]), extra=extra,
                              replace=slots)
        idents = sim.all_balls()["ident"][fresh]
        start = 0
        for ev in parents:
            k = ev["n_fragments"]
            ev["fragment_ids"] = " ".join(map(str, idents[start:start + k]))
            ev["fragment_diameters_mm"] = " ".join(f"{2e3 * v:.4f}"
                                                   for v in arrays["radius"][start:start + k])
            start += k
        if self.relaxation == "freeze":
            from .relax import freeze
            log = freeze(sim, fresh, sum(ev["parent_strain_j"] for ev in parents),
                         energy_tolerance=self.freeze_energy_tolerance,
                         max_cycles=self.freeze_max_cycles)
            self.freeze_cycles += log.cycles
            self.freezes += 1
            self.freezes_unrelaxed += log.end != "relaxed"
            self.freeze_wall_s += log.wall_s
            self.last_freeze = log
            for ev in parents:    # one freeze per event: its log on each of its parents
                ev.update(freeze_cycles=log.cycles, freeze_end=log.end,
                          freeze_residual=log.overlap_end,
                          freeze_energy_start_j=log.energy_start_j,
                          freeze_energy_end_j=log.energy_end_j, freeze_wall_s=log.wall_s)
        self.events.extend(parents)
        if self.max_events is not None and len(self.events) > self.max_events:
            raise SimulationError(f"t = {t:.6g} s: breakage cascade: {len(self.events)} breakage "
                                  f"events, more than breakage.max_events = {self.max_events}")
