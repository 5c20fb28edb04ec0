"""Cone-crusher geometry from Table 1 of the paper: wall profiles, mantle motion, CSS/OSS.

Pure numpy (no Taichi). Everything inside is SI (m, rad, s); the only mm/degree
entry point is :meth:`CrusherParams.from_mm_deg`, and :func:`table2` reports mm.
Sources: the paper (``shared/reference/cone_crusher_dem_paper.md``, Tables 1-2,
Eq. 1) and ``shared/design/physics.md`` section 5. ``docs/geometry.md`` shows
the construction with a printed Table 2.

Frames
------
World: z is the crusher axis (vertical, up); z = 0 is the height of the mantle's
bottom centre, which stays in that plane while it circles the axis.
Mantle frame: origin at the mantle bottom centre, third axis = mantle axis a.
Every wall is a surface of revolution: a profile ``[(rho, zeta), ...]`` (m)
swept about an axis through an origin, as :class:`taichi_crusher.walls.Revolution`
takes it.

Mantle motion (physics.md section 5)
------------------------------------
The mantle axis passes through a fixed pivot P = (0, 0, h cos(gamma)) on the
crusher axis, is inclined by the eccentric angle gamma and precesses about the
vertical::

    phi(t) = w_ecc t + phase
    a(t)   = (sin g cos phi, sin g sin phi, cos g)
    C(t)   = P - h a(t)                  (mantle bottom centre, z = 0)
    h      = e / sin(gamma)              (pivot to bottom centre along the axis, m)

so the bottom centre is offset *exactly* e horizontally (h sin g = e). We take
sin, not physics.md's h = s / tan(gamma): the two differ by 1 - cos(gamma)
(0.06 % at 2 deg), and with sin the eccentric offset is exactly e. The closed
side (smallest gap) is the azimuth of the offset, phi + pi.

Eccentric offset e (the "throw" reading): ``eccentric_offset="s"`` (default,
Table 2's O_bot_m and R_bot_c and Eq. 1 all use e = s) or ``"s/2"`` (the text:
"the eccentric distance the cone moves during a half rotation" is 2 e = s).
eccentric_angle = 0 means no gyration: the mantle stays centred and vertical
(e = 0, h = 0, the throw is unused) and OSS = CSS.

A material point with body coordinates b (mantle frame at t = 0) is at::

    x(t) = P + Q(t) (b - h e_z),   Q(t) = Rz(phi(t)) Ry(gamma) Rz(w_spin t)

whose angular velocity is Omega = w_ecc z + w_spin a(t), so
v = Omega x (x - P) (:func:`mantle_point_velocity`). ``w_spin`` is the spin
relative to the gyrating frame (the frame turning with the eccentric at
w_ecc); :func:`spin_rate` gives Eq. 1's value and the alternatives.

Walls
-----
* Mantle (moving; mantle frame): the polyline ``mantle_profile``
  ``[(0, 0), (R_bot_m, 0), (R_top_m, H_m), (0, H_apex)]``: a bottom disc
  (closes the hollow mantle from below; drop it with ``close_bottom=False``),
  the frustum from the bottom rim up its generator at the cone angle alpha
  over the side length l_m = (F - CSS) / sin(beta) (physics.md / Table 2),
  H_m = l_m sin(alpha), R_top_m = R_bot_m - l_m cos(alpha), and the conical cap
  (the paper's wall 3) from the frustum top to the axis at ``cap_angle`` to the
  horizontal, H_apex = H_m + R_top_m tan(cap_angle). Default cap_angle = alpha:
  the cap continues the generator to the apex, so the chamber wall the feed
  meets up to the feed opening is one straight cone and does not depend on
  where the frustum ends (see "Readings" on l_m). All its corners are then
  convex or flat as seen from the balls, so it is ONE wall. A steeper cap makes
  the frustum/cap corner concave as seen from the balls: :func:`revolution_walls`
  then splits it into two walls (``mantle_frustum`` + ``mantle_cap``).
* Concave (fixed; world frame, vertical axis): ``concave_lower``
  B -> M and ``concave_upper`` M -> T, built in the closed-side meridional
  half-plane at the closed instant::

      rim_c = (e + R_bot_m cos g, R_bot_m sin g)           closed-side mantle rim
      n_c   = (sin(alpha - g), cos(alpha - g))            outward normal to its generator
      t_c   = (-cos(alpha - g), sin(alpha - g))           up the generator
      B = rim_c + CSS n_c + (delta, 0)                    concave bottom
      M = B + dl t_c                                      top of the parallel zone
      T = M + l_up (-cos(alpha - g + beta), sin(alpha - g + beta)),
      l_up = (F - CSS) / sin(beta)                        gap F at T (normal to the mantle)

  The radial offset ``delta`` is then solved (1-D root find) so that the
  *measured* minimum normal gap over a revolution (:func:`measure_gap`) equals
  CSS; for this construction it comes out at round-off (the 3-D minimum sits
  in the closed-side plane by symmetry), which the solve confirms rather than
  assumes. The corner M is convex seen from the balls, so ``concave_profile``
  (B, M, T) can be one wall.
* Feed bin (wall 1): cylinder of radius R_top_c from the concave top up by
  ``bin_height`` (default :func:`feed_bin_height`: 200 balls, d uniform in
  14-28 mm, at a loose packing fraction 0.25).
* Wall 2: a flat annulus at the concave top height from ``wall2_inner_radius``
  (0 when the mantle apex is below that plane, otherwise the mantle's largest
  radius there over a revolution plus ``disc_clearance``) to the bin radius.
* Exit: ``exit_z`` = the lowest point of the chamber walls over a revolution
  (min of the mantle's lowest point and the concave bottom); a ball whose
  centre is below it leaves. ``box_lo``/``box_hi``: a domain box holding all
  walls with ``box_margin``.

CSS and OSS (:func:`measure_gap`)
---------------------------------
The gap at a concave point X is its exact 3-D distance to the mantle surface:
X is expressed in the mantle frame as (rho, zeta) and the distance to the
mantle profile polyline taken in that meridional plane (exact for a surface of
revolution, including edge distances at the rim and the frustum top). For a
fixed concave meridional plane and the mantle at phase phi, g(phi) is the
minimum of that distance over the plane's concave profile (lower + upper
parts: the chamber). CSS = min over a revolution of g, OSS = g when the open
side faces the plane (phi such that the plane is at azimuth phi + pi from the
closed side; it is also the maximum of g over the revolution). The concave is
a surface of revolution, so the minimum over a revolution in one plane is the
3-D minimum distance between the surfaces at one instant.
Accuracy: distances are exact to round-off; the minimisation samples each
concave segment (120 points) and the revolution (n_angles phases) and refines
the best sample by golden-section search in both, to ~1e-9 mm.

Expected OSS - CSS (:func:`expected_oss_minus_css`)
--------------------------------------------------
In a fixed meridional half-plane (rho, z) containing the mantle axis, the
mantle section at the closed instant is the untilted generator L0 (direction
(-cos a, sin a), outward normal n0 = (sin a, cos a)) rotated about P by +g,
and half a revolution later (open side) L0 rotated by -g. The signed normal
distance from X to the line L0 rotated by psi is (X - P).n(psi) - p0 with p0
fixed, so the change of the gap at X from closed to open is exactly::

    dG(X) = (X - P).(n(-g) - n(+g)) = 2 sin g [X_rho cos a - (X_z - z_P) sin a].

On the open side the gap along the lower concave X = B + sigma t_c changes at
d/dsigma = -sin(2g) (it narrows upward) and along the upper concave at
+sin(beta - 2g), so for beta > 2g the open-side minimum is at M and::

    OSS - CSS = dG(M) = 2 e sin(a + g) + 2 R_bot_m sin g cos(a + g)
                        - 2 CSS sin^2 g - dl sin(2 g)

(using e = h sin g, z_P = h cos g, delta = 0; no small-angle step). Default
case (e = s = 4.5 mm, CSS 15, gamma 2 deg, alpha 45 deg, dl 50 mm): 10.198 mm,
OSS = 25.198 mm; with e = s/2: 6.907 mm. The naive "2 e sin(alpha)" (6.36 mm
for e = s) is only the translation part: tilting about a pivot ~129 mm above
the bottom also swings the lower chamber by 2 sin(g) x (its distance from P
along the generator), which here adds ~3.7 mm.

Readings of Table 2 (details and numbers in docs/geometry.md)
-------------------------------------------------------------
Table 2 places the closed-side mantle rim at height 0; :func:`table2` reports
heights in that frame (world z - R_bot_m sin g), radii and x (towards the
closed side) in the world.

* h: Table 2 writes h = 180 s / (2 pi gamma) = s / (2 gamma_rad) = 64.46 mm,
  half of s / tan(gamma) = 128.86 mm, the value its own O_bot_m = (s cos g, ...)
  needs. It equals e / sin(g) only for e = s/2. We take h = e / sin(g) (128.94
  mm for e = s, 64.47 mm for e = s/2).
* R_bot_c = cos g (s + R_bot_m) + CSS sin(alpha - g): we take the exact rim
  e + R_bot_m cos g (differs by s (1 - cos g) = 0.003 mm).
* R_top_c: missing; completed as R_mid_c - l_up cos(alpha - g + beta).
* O_top_c: written as a height only; we read (0, that height).
* R_top_m: Table 2's formula (with our R_top_c) is the mantle radius at the
  feed opening by similar triangles (36.40 mm; exact: ``R_feed_m`` = 36.93 mm)
  and contradicts l_m = (F - CSS)/sin(beta), which ends the frustum at 67.3 mm.
  We keep physics.md's l_m and continue the generator with the cap at alpha,
  which makes the two readings the same chamber surface.
* O_bot_m = (s cos g, -s sin g): the rim-relative height of the bottom centre
  is -R_bot_m sin g (5.23 mm below the closed rim), not -s sin g; x = e exactly.
* O_top_m: missing; ours is C + l_m sin(alpha) a at the closed instant.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Optional, Tuple

import numpy as np

MM = 1e-3                    # m per mm
DEG = math.pi / 180.0        # rad per degree

ECCENTRIC_OFFSETS = ("s", "s/2")
SPIN_MODES = ("paper", "none", "given", "rolling")

#: Feed of the paper's procedure (section "Simulation procedure"): 200 spheres, d in [14, 28] mm.
FEED_BALLS = 200
FEED_D_MIN = 14 * MM
FEED_D_MAX = 28 * MM
#: Loose packing fraction the feed bin is sized for (random non-overlapping generation).
FEED_PACKING = 0.25

_SAMPLES_PER_SEGMENT = 120   # concave profile samples per segment before refinement
_S_TOL = 1e-11               # golden-section bracket along the concave profile (m)
_PHI_TOL = 1e-9              # golden-section bracket in phase (rad); the gap is quadratic there


# --------------------------------------------------------------------------- parameters

def _number(name, value):
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise ValueError(f"{name} must be a number, got {value!r}")
    value = float(value)
    if not math.isfinite(value):
        raise ValueError(f"{name} must be finite, got {value!r}")
    return value


@dataclass(frozen=True)
class CrusherParams:
    """The eight Table 1 parameters (SI: m and rad) plus the eccentric-offset reading.

    F: feed opening (m); css: closed side setting (m), 0 < css < F; throw: s (m),
    >= 0; bite_angle beta (rad) in (0, 90 deg); cone_angle alpha (rad) in
    (0, 90 deg); eccentric_angle gamma (rad) in [0, 90 deg), 0 = no gyration;
    parallel_length dl (m) > 0; mantle_bottom_diameter Dc (m) > 0;
    eccentric_offset: "s" (e = s, Table 2 / Eq. 1, default) or "s/2" (the text).
    Table 1: F 55 mm, CSS 12-18 mm, s 4.5 mm, beta 18-22 deg, alpha 45 deg,
    gamma 2 deg, dl 50 mm, Dc 300 mm. Build with :meth:`from_mm_deg`.
    A bad value raises ValueError naming the parameter and its range (in mm/deg).
    """
    F: float
    css: float
    throw: float
    bite_angle: float
    cone_angle: float
    eccentric_angle: float
    parallel_length: float
    mantle_bottom_diameter: float
    eccentric_offset: str = "s"

    @classmethod
    def from_mm_deg(cls, F=55.0, css=15.0, throw=4.5, bite_angle=20.0, cone_angle=45.0,
                    eccentric_angle=2.0, parallel_length=50.0, mantle_bottom_diameter=300.0,
                    eccentric_offset="s"):
        """Lengths in mm and angles in degrees (Table 1 defaults, CSS 15, beta 20)."""
        vals = {}
        for name, v in (("F", F), ("css", css), ("throw", throw), ("bite_angle", bite_angle),
                        ("cone_angle", cone_angle), ("eccentric_angle", eccentric_angle),
                        ("parallel_length", parallel_length),
                        ("mantle_bottom_diameter", mantle_bottom_diameter)):
            vals[name] = _number(name, v)
        return cls(F=vals["F"] * MM, css=vals["css"] * MM, throw=vals["throw"] * MM,
                   bite_angle=vals["bite_angle"] * DEG, cone_angle=vals["cone_angle"] * DEG,
                   eccentric_angle=vals["eccentric_angle"] * DEG,
                   parallel_length=vals["parallel_length"] * MM,
                   mantle_bottom_diameter=vals["mantle_bottom_diameter"] * MM,
                   eccentric_offset=eccentric_offset)

    def __post_init__(self):
        for name in ("F", "css", "throw", "bite_angle", "cone_angle", "eccentric_angle",
                     "parallel_length", "mantle_bottom_diameter"):
            object.__setattr__(self, name, _number(name, getattr(self, name)))
        mm = lambda v: f"{v / MM:g} mm"
        deg = lambda v: f"{v / DEG:g} deg"
        if not self.F > 0:
            raise ValueError(f"F (feed opening) must be > 0 mm, got {mm(self.F)}")
        if not 0 < self.css < self.F:
            raise ValueError(f"css must be in (0, F) = (0, {mm(self.F)}), got {mm(self.css)}")
        if not self.throw >= 0:
            raise ValueError(f"throw must be >= 0 mm, got {mm(self.throw)}")
        for name in ("bite_angle", "cone_angle"):
            v = getattr(self, name)
            if not 0 < v < 90 * DEG:
                raise ValueError(f"{name} must be in (0, 90) deg, got {deg(v)}")
        if not 0 <= self.eccentric_angle < 90 * DEG:
            raise ValueError(f"eccentric_angle must be in [0, 90) deg, got {deg(self.eccentric_angle)}")
        for name in ("parallel_length", "mantle_bottom_diameter"):
            v = getattr(self, name)
            if not v > 0:
                raise ValueError(f"{name} must be > 0 mm, got {mm(v)}")
        if self.eccentric_offset not in ECCENTRIC_OFFSETS:
            raise ValueError(f"eccentric_offset must be one of {ECCENTRIC_OFFSETS}, "
                             f"got {self.eccentric_offset!r}")

    # Derived quantities (m). -------------------------------------------------
    @property
    def R_bot_m(self):
        """Mantle bottom radius Dc / 2 (m), Table 2."""
        return 0.5 * self.mantle_bottom_diameter

    @property
    def e(self):
        """Eccentric offset of the mantle bottom centre (m): s or s/2; 0 when gamma = 0."""
        if self.eccentric_angle == 0.0:
            return 0.0
        return self.throw if self.eccentric_offset == "s" else 0.5 * self.throw

    @property
    def h(self):
        """Pivot to mantle bottom centre along the mantle axis, h = e / sin(gamma) (m); 0 if gamma = 0."""
        if self.eccentric_angle == 0.0:
            return 0.0
        return self.e / math.sin(self.eccentric_angle)

    @property
    def l_m(self):
        """Mantle frustum side length (F - CSS) / sin(beta) (m), Table 2 / physics.md."""
        return (self.F - self.css) / math.sin(self.bite_angle)

    @property
    def l_upper_c(self):
        """Upper concave length (F - CSS) / sin(beta) (m), Table 2: the gap grows CSS -> F."""
        return (self.F - self.css) / math.sin(self.bite_angle)


# --------------------------------------------------------------------------- kinematics

def _rz(angle):
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def _ry(angle):
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


def _frames(gamma, phis):
    """Rz(phi) Ry(gamma) for an array of phases: (n, 3, 3), columns (e1, e2, a)."""
    phis = np.asarray(phis, float)
    c, s = np.cos(phis), np.sin(phis)
    cg, sg = math.cos(gamma), math.sin(gamma)
    Q = np.zeros(phis.shape + (3, 3))
    Q[..., 0, 0], Q[..., 1, 0], Q[..., 2, 0] = c * cg, s * cg, -sg
    Q[..., 0, 1], Q[..., 1, 1] = -s, c
    Q[..., 0, 2], Q[..., 1, 2], Q[..., 2, 2] = c * sg, s * sg, cg
    return Q


def spin_rate(mode, params, w_ecc, given=None):
    """Mantle spin w_spin (rad/s) about its own axis, relative to the gyrating frame.

    mode 'paper': Eq. 1, |w_spin| = (R_bot_m + s) / R_bot_m * w_ecc, with the sign
        of physics.md section 5: opposite to the precession, w_spin =
        -(R_bot_m + s)/R_bot_m w_ecc, the spin of a head rolling without slip at
        offset s (hypocycloid); its net rotation about the vertical is then about
        w_ecc + w_spin = -w_ecc s / R_bot_m (slowly backwards).
    mode 'none': 0, the head turns with the eccentric (fixed in the gyrating frame).
    mode 'given': ``given`` (rad/s).
    mode 'rolling': -(R_bot_m + e)/R_bot_m w_ecc, the rolling head for the
        eccentric_offset reading in use (equals 'paper' for e = s).
    """
    w_ecc = _number("w_ecc", w_ecc)
    if mode == "paper":
        return -(params.R_bot_m + params.throw) / params.R_bot_m * w_ecc
    if mode == "none":
        return 0.0
    if mode == "given":
        if given is None:
            raise ValueError("spin mode 'given' needs given=<w_spin in rad/s>")
        return _number("given", given)
    if mode == "rolling":
        return -(params.R_bot_m + params.e) / params.R_bot_m * w_ecc
    raise ValueError(f"mode must be one of {SPIN_MODES}, got {mode!r}")


# --------------------------------------------------------------------------- geometry

@dataclass(frozen=True)
class WallProfile:
    """One surface-of-revolution wall: profile [(rho, zeta)] (m) about ``axis`` through ``origin``.

    ``moving``: the gyrating mantle (origin/axis given at t = 0; later poses from
    :meth:`CrusherGeometry.mantle_pose`). ``deletable``: wall 2, removed once the
    feed has settled. ``side``: where the chamber lies seen along the profile
    (+1 left, -1 right, 0 both; ``walls.Revolution.side``): the mantle's profile
    runs bottom to apex with the chamber on its right, the concave's runs
    bottom to top with the chamber on its left. ``revolution_kwargs()`` feeds
    ``walls.Revolution(**kw)``.
    """
    name: str
    profile: Tuple[Tuple[float, float], ...]
    origin: Tuple[float, float, float]
    axis: Tuple[float, float, float]
    moving: bool = False
    deletable: bool = False
    side: int = 0

    def revolution_kwargs(self):
        return dict(name=self.name, profile=[tuple(p) for p in self.profile],
                    origin=tuple(self.origin), axis=tuple(self.axis), side=self.side)


@dataclass(frozen=True, eq=False)
class CrusherGeometry:
    """Cone crusher walls and mantle kinematics (all m, rad). Build with :func:`build_geometry`.

    Mantle (mantle frame): ``mantle_profile`` (one polyline: optional bottom disc,
    frustum, cap), and its pieces ``mantle_bottom``, ``mantle_frustum``,
    ``mantle_cap``. Concave (world (rho, z), vertical axis through the origin):
    ``concave_lower`` (B, M), ``concave_upper`` (M, T), ``concave_profile`` (B, M, T).
    Feed bin: ``bin_profile`` about (0, 0, z_top); wall 2: ``wall2_profile`` about
    (0, 0, z_top). ``pivot`` P, ``h``, ``gamma``, ``e``: mantle motion. ``exit_z``,
    ``box_lo``, ``box_hi``: exit plane and domain box. ``css_measured``,
    ``oss_measured``, ``feed_gap_measured``: from :func:`measure_gap` at build.
    """
    params: CrusherParams
    e: float
    h: float
    gamma: float
    pivot: np.ndarray
    cap_angle: float
    mantle_profile: np.ndarray
    mantle_bottom: Optional[np.ndarray]
    mantle_frustum: np.ndarray
    mantle_cap: np.ndarray
    concave_lower: np.ndarray
    concave_upper: np.ndarray
    concave_profile: np.ndarray
    concave_offset: float
    z_top: float
    bin_radius: float
    bin_height: float
    bin_profile: np.ndarray
    wall2_inner_radius: float
    wall2_profile: np.ndarray
    exit_z: float
    box_lo: np.ndarray
    box_hi: np.ndarray
    css_measured: float
    oss_measured: float
    feed_gap_measured: float

    # -- mantle motion -------------------------------------------------------
    def mantle_pose(self, t, w_ecc, phase=0.0):
        """(origin, axis) of the mantle at time t (s): C = P - h a, a = (sg cos phi, sg sin phi, cg).

        phi = w_ecc t + phase (rad). The closed side is at azimuth phi + pi.
        Returns two 3-vectors (m, unit).
        """
        phi = w_ecc * t + phase
        sg, cg = math.sin(self.gamma), math.cos(self.gamma)
        a = np.array([sg * math.cos(phi), sg * math.sin(phi), cg])
        return self.pivot - self.h * a, a

    def mantle_frame(self, t, w_ecc, w_spin=0.0, phase=0.0):
        """Rotation Q(t) = Rz(w_ecc t + phase) Ry(gamma) Rz(w_spin t); its columns map mantle to world axes."""
        return _rz(w_ecc * t + phase) @ _ry(self.gamma) @ _rz(w_spin * t)

    def angular_velocity(self, t, w_ecc, w_spin, phase=0.0):
        """Omega = w_ecc z + w_spin a(t) (rad/s)."""
        _, a = self.mantle_pose(t, w_ecc, phase)
        return np.array([0.0, 0.0, w_ecc]) + w_spin * a

    def mantle_material_point(self, body_coords, t, w_ecc, w_spin, phase=0.0):
        """World position (m) at t of the mantle point with body coordinates b (mantle frame at t=0).

        x(t) = P + Q(t) (b - h e_z); at t = 0, x = C(0) + Q(0) b. b: (3,) or (n, 3).
        """
        b = np.asarray(body_coords, float)
        rel = b - np.array([0.0, 0.0, self.h])
        return self.pivot + rel @ self.mantle_frame(t, w_ecc, w_spin, phase).T

    def mantle_point_velocity(self, point, t, w_ecc, w_spin, phase=0.0):
        """Velocity (m/s) of the mantle material point at world ``point``: Omega x (point - P)."""
        p = np.asarray(point, float)
        return np.cross(self.angular_velocity(t, w_ecc, w_spin, phase), p - self.pivot)

    def mantle_motion(self, w_ecc, w_spin, phase=0.0):
        """Scalars the engine needs to move the mantle in-kernel (SI).

        origin(t) = pivot - h a(t), a(t) = (sin g cos phi, sin g sin phi, cos g),
        phi = w_ecc t + phase; frame(t) = Rz(phi) Ry(g) Rz(w_spin t) (any frame
        with third column a(t) gives the same contacts); wall velocity at a
        contact point x: (w_ecc z + w_spin a(t)) x (x - pivot).
        """
        return dict(pivot=tuple(float(v) for v in self.pivot), h=float(self.h),
                    gamma=float(self.gamma), w_ecc=float(w_ecc), w_spin=float(w_spin),
                    phase=float(phase))


def mantle_pose(geometry, t, w_ecc, phase=0.0):
    """Module-level :meth:`CrusherGeometry.mantle_pose`."""
    return geometry.mantle_pose(t, w_ecc, phase)


def mantle_material_point(geometry, body_coords, t, w_ecc, w_spin, phase=0.0):
    """Module-level :meth:`CrusherGeometry.mantle_material_point`."""
    return geometry.mantle_material_point(body_coords, t, w_ecc, w_spin, phase)


def mantle_point_velocity(geometry, point, t, w_ecc, w_spin, phase=0.0):
    """Module-level :meth:`CrusherGeometry.mantle_point_velocity`."""
    return geometry.mantle_point_velocity(point, t, w_ecc, w_spin, phase)


# --------------------------------------------------------------------------- gap measurement

def _polyline_distance(rho, zeta, poly):
    """Distance (m) from points (rho, zeta) to a 2-D polyline (closest point incl. ends)."""
    p = np.stack([rho, zeta], axis=-1)[..., None, :]
    a, b = poly[:-1], poly[1:]
    ab = b - a
    u = np.clip(((p - a) * ab).sum(-1) / (ab * ab).sum(-1), 0.0, 1.0)
    cp = a + u[..., None] * ab
    return np.sqrt(((p - cp) ** 2).sum(-1)).min(-1)


class _GapModel:
    """Mantle (profile, pivot, h, gamma) against a concave polyline in the plane y = 0, x > 0."""

    def __init__(self, mantle_profile, gamma, h, pivot, concave):
        self.mantle = np.asarray(mantle_profile, float)
        self.gamma, self.h, self.pivot = gamma, h, np.asarray(pivot, float)
        self.concave = np.asarray(concave, float)
        seg = np.diff(self.concave, axis=0)
        self.cum = np.concatenate([[0.0], np.cumsum(np.hypot(seg[:, 0], seg[:, 1]))])
        n = _SAMPLES_PER_SEGMENT
        self.s_samples = np.unique(np.concatenate(
            [np.linspace(self.cum[k], self.cum[k + 1], n + 1) for k in range(len(seg))]))
        self.x_samples = self.points(self.s_samples)

    def points(self, s):
        s = np.atleast_1d(np.asarray(s, float))
        rho = np.interp(s, self.cum, self.concave[:, 0])
        z = np.interp(s, self.cum, self.concave[:, 1])
        return np.stack([rho, np.zeros_like(rho), z], axis=-1)

    def distance(self, X, phis):
        """(n_phi, n_points) exact distances from world points X to the mantle at phases phis."""
        phis = np.atleast_1d(np.asarray(phis, float))
        Q = _frames(self.gamma, phis)
        sg, cg = math.sin(self.gamma), math.cos(self.gamma)
        a = np.stack([sg * np.cos(phis), sg * np.sin(phis), np.full_like(phis, cg)], -1)
        C = self.pivot - self.h * a
        q = np.einsum("nmj,nji->nmi", X[None, :, :] - C[:, None, :], Q)
        return _polyline_distance(np.hypot(q[..., 0], q[..., 1]), q[..., 2], self.mantle)

    def sampled_gaps(self, phis, chunk=256):
        out = []
        phis = np.asarray(phis, float)
        for k in range(0, len(phis), chunk):
            out.append(self.distance(self.x_samples, phis[k:k + chunk]).min(axis=1))
        return np.concatenate(out)

    def plane_gap(self, phi):
        """Minimum over the concave profile of the distance to the mantle at phase phi (refined)."""
        d = self.distance(self.x_samples, [phi])[0]
        k = int(np.argmin(d))
        lo = self.s_samples[max(k - 1, 0)]
        hi = self.s_samples[min(k + 1, len(self.s_samples) - 1)]
        f = lambda s: float(self.distance(self.points(s), [phi])[0, 0])
        _, best = _golden(f, lo, hi, _S_TOL)
        return min(best, float(d[k]))


def _golden(f, lo, hi, tol, max_iter=200):
    """Golden-section minimum of a unimodal f on [lo, hi]: (x, f(x))."""
    g = (math.sqrt(5.0) - 1.0) / 2.0
    a, b = lo, hi
    c, d = b - g * (b - a), a + g * (b - a)
    fc, fd = f(c), f(d)
    for _ in range(max_iter):
        if b - a <= tol:
            break
        if fc < fd:
            b, d, fd = d, c, fc
            c = b - g * (b - a)
            fc = f(c)
        else:
            a, c, fc = c, d, fd
            d = a + g * (b - a)
            fd = f(d)
    return (c, fc) if fc < fd else (d, fd)


def _measure(model, n_angles):
    """(css, oss, phis, coarse gaps): CSS = min over a revolution, OSS = gap with the open side in the plane."""
    if int(n_angles) < 8:
        raise ValueError(f"n_angles must be >= 8, got {n_angles}")
    phis = 2.0 * math.pi * np.arange(int(n_angles)) / int(n_angles)
    g = model.sampled_gaps(phis)
    j = int(np.argmin(g))
    step = 2.0 * math.pi / int(n_angles)
    _, css = _golden(model.plane_gap, phis[j] - step, phis[j] + step, _PHI_TOL)
    css = min(css, model.plane_gap(phis[j]))
    # The plane y = 0, x > 0 is at azimuth 0; the closed side is at phi + pi, so at
    # phi = 0 the plane is opposite the closed side: the open side.
    oss = model.plane_gap(0.0)
    return css, oss, phis, g


def measure_gap(geometry, n_angles=720):
    """(CSS, OSS) measured (m): minimum normal gap over a revolution and the open-side gap.

    The gap at a concave point is its exact 3-D distance to the mantle surface
    (frustum, cap and bottom rim edge included). In a fixed meridional plane of
    the concave, g(phi) = min of that distance over the chamber profile (lower
    parallel zone + upper zone) with the mantle at phase phi; n_angles phases
    over one revolution, the best refined by golden section. CSS = min g;
    OSS = g in the meridional plane opposite the closed side (azimuth phi + pi
    is closed, so the open side is at phi), which is also max g. Accuracy ~1e-9 mm
    (see the module docstring).
    """
    model = _GapModel(geometry.mantle_profile, geometry.gamma, geometry.h, geometry.pivot,
                      geometry.concave_profile)
    css, oss, _, _ = _measure(model, n_angles)
    return css, oss


def concave_crosses_mantle(geometry, n_angles=360):
    """True when a concave point lies inside the mantle solid at some phase of a revolution.

    The gap measurement takes unsigned distances, so it cannot tell a concave that
    passes through the mantle from one at the same distance outside it; this checks
    the side: each sampled concave point, in the mantle frame (rho, zeta) at n_angles
    phases, against the solid 0 < zeta < profile height at rho (bottom disc to apex).
    """
    model = _GapModel(geometry.mantle_profile, geometry.gamma, geometry.h, geometry.pivot,
                      geometry.concave_profile)
    upper = np.array([[geometry.params.R_bot_m, 0.0], *geometry.mantle_frustum[1:],
                      *geometry.mantle_cap[1:]])[::-1]            # rho increasing
    phis = 2.0 * math.pi * np.arange(int(n_angles)) / int(n_angles)
    Q = _frames(geometry.gamma, phis)
    sg, cg = math.sin(geometry.gamma), math.cos(geometry.gamma)
    a = np.stack([sg * np.cos(phis), sg * np.sin(phis), np.full_like(phis, cg)], -1)
    C = geometry.pivot - geometry.h * a
    q = np.einsum("nmj,nji->nmi", model.x_samples[None, :, :] - C[:, None, :], Q)
    rho, zeta = np.hypot(q[..., 0], q[..., 1]), q[..., 2]
    top = np.interp(rho, upper[:, 0], upper[:, 1], right=-np.inf)
    return bool(np.any((zeta > 0) & (zeta < top)))


def gap_profile(geometry, n_angles=360):
    """(psi, g) arrays: the plane-minimum gap g (m) versus the angle psi (rad) from the closed side."""
    model = _GapModel(geometry.mantle_profile, geometry.gamma, geometry.h, geometry.pivot,
                      geometry.concave_profile)
    phis = 2.0 * math.pi * np.arange(int(n_angles)) / int(n_angles)
    g = model.sampled_gaps(phis)
    psi = np.mod(-(phis + math.pi) + math.pi, 2.0 * math.pi) - math.pi   # plane azimuth 0 minus closed azimuth
    order = np.argsort(psi)
    return psi[order], g[order]


def expected_oss_minus_css(params):
    """Closed-form OSS - CSS (m) for this construction (derivation: module docstring).

    OSS - CSS = 2 e sin(a + g) + 2 R_bot_m sin g cos(a + g) - 2 CSS sin^2 g - dl sin(2 g),
    exact for beta > 2 gamma (open-side minimum at the top of the parallel zone).
    """
    a, g = params.cone_angle, params.eccentric_angle
    e, R, css, dl = params.e, params.R_bot_m, params.css, params.parallel_length
    return (2 * e * math.sin(a + g) + 2 * R * math.sin(g) * math.cos(a + g)
            - 2 * css * math.sin(g) ** 2 - dl * math.sin(2 * g))


# --------------------------------------------------------------------------- construction

def feed_bin_height(radius, n_balls=FEED_BALLS, d_min=FEED_D_MIN, d_max=FEED_D_MAX,
                    packing_fraction=FEED_PACKING):
    """Bin height (m) holding n_balls of d ~ U[d_min, d_max] at a loose packing fraction.

    H = n pi/6 E[d^3] / (packing pi radius^2) + d_max, E[d^3] = (d_max^4 - d_min^4) / (4 (d_max - d_min)),
    rounded up to whole mm, at least 2 d_max. Default: 200 balls, 14-28 mm, 0.25.
    """
    if not radius > 0:
        raise ValueError(f"radius must be > 0 m, got {radius}")
    if not 0 < d_min <= d_max:
        raise ValueError(f"need 0 < d_min <= d_max, got {d_min}, {d_max}")
    if not 0 < packing_fraction < 0.74:
        raise ValueError(f"packing_fraction must be in (0, 0.74), got {packing_fraction}")
    if d_max > d_min:
        ed3 = (d_max ** 4 - d_min ** 4) / (4.0 * (d_max - d_min))
    else:
        ed3 = d_min ** 3
    volume = n_balls * math.pi / 6.0 * ed3
    height = volume / (packing_fraction * math.pi * radius ** 2) + d_max
    return max(math.ceil(height / MM) * MM, 2.0 * d_max)


def _closed_side_concave(p, delta):
    """B, M, T of the concave in the closed-side half-plane (rho, z), radial offset delta (m)."""
    a, g, b = p.cone_angle, p.eccentric_angle, p.bite_angle
    R = p.R_bot_m
    rim = np.array([p.e + R * math.cos(g), R * math.sin(g)])
    n_c = np.array([math.sin(a - g), math.cos(a - g)])
    t_c = np.array([-math.cos(a - g), math.sin(a - g)])
    t_u = np.array([-math.cos(a - g + b), math.sin(a - g + b)])
    B = rim + p.css * n_c + np.array([delta, 0.0])
    M = B + p.parallel_length * t_c
    T = M + p.l_upper_c * t_u
    return np.array([B, M, T])


def build_geometry(params, *, cap_angle=None, close_bottom=True, bin_height=None, bin_feed=None,
                   disc_clearance=2 * MM, box_margin=20 * MM, n_angles=720):
    """Build the crusher walls from :class:`CrusherParams` (construction: module docstring).

    cap_angle: slope of the mantle cap to the horizontal (rad, in (0, 90 deg));
    None = the cone angle (the cap continues the generator to the apex).
    close_bottom: start the mantle profile with its bottom disc (0,0)-(R_bot_m,0).
    bin_height: feed bin height (m); None = :func:`feed_bin_height` of the bin radius for
    ``bin_feed`` = (number of balls, d_min, d_max in m), or for the paper's feed (200
    balls of 14-28 mm) when that is None too.
    disc_clearance: radial clearance (m) of wall 2's hole around the mantle apex.
    box_margin: margin (m) of the domain box around all walls.
    n_angles: phases per revolution for the CSS solve and the final measurement.
    Raises ValueError when the parameters give no valid chamber (the message names them).
    """
    if not isinstance(params, CrusherParams):
        raise TypeError(f"params must be CrusherParams, got {type(params).__name__}")
    p = params
    alpha, gamma, beta = p.cone_angle, p.eccentric_angle, p.bite_angle
    cap = alpha if cap_angle is None else _number("cap_angle", cap_angle)
    if not 0 < cap < 90 * DEG:
        raise ValueError(f"cap_angle must be in (0, 90) deg, got {cap / DEG:g} deg")
    if not alpha - gamma > 0:
        raise ValueError(f"eccentric_angle ({gamma / DEG:g} deg) must be < cone_angle "
                         f"({alpha / DEG:g} deg): the closed-side generator must rise inwards")
    R = p.R_bot_m
    R_top_m = R - p.l_m * math.cos(alpha)
    if not R_top_m > 0:
        raise ValueError(f"the mantle frustum l_m = (F - css)/sin(bite_angle) = {p.l_m / MM:.1f} mm "
                         f"passes the cone apex (R_top_m = {R_top_m / MM:.1f} mm <= 0): increase "
                         f"bite_angle, css or mantle_bottom_diameter, or decrease F")
    H_m = p.l_m * math.sin(alpha)
    H_apex = H_m + R_top_m * math.tan(cap)
    frustum = np.array([[R, 0.0], [R_top_m, H_m]])
    cap_prof = np.array([[R_top_m, H_m], [0.0, H_apex]])
    bottom = np.array([[0.0, 0.0], [R, 0.0]]) if close_bottom else None
    pts = ([[0.0, 0.0]] if close_bottom else []) + [[R, 0.0], [R_top_m, H_m], [0.0, H_apex]]
    mantle = np.array(pts)

    e, h = p.e, p.h
    pivot = np.array([0.0, 0.0, h * math.cos(gamma)])

    concave0 = _closed_side_concave(p, 0.0)
    if not concave0[2, 0] > 0:
        raise ValueError(f"the upper concave reaches the axis (R_top_c = {concave0[2, 0] / MM:.1f} mm): "
                         f"F, css, bite_angle, cone_angle, parallel_length do not fit "
                         f"mantle_bottom_diameter")

    # Radial offset delta so that the measured minimum gap equals CSS: secant
    # iteration started from the parallel-zone slope d(gap)/d(delta) = sin(alpha - gamma).
    n_solve = max(8, min(int(n_angles), 90))

    def residual(delta):
        model = _GapModel(mantle, gamma, h, pivot, _closed_side_concave(p, delta))
        return _measure(model, n_solve)[0] - p.css

    d0, f0 = 0.0, residual(0.0)
    delta, fd = d0, f0
    if abs(f0) > 1e-12:
        d1 = -f0 / math.sin(alpha - gamma)
        f1 = residual(d1)
        for _ in range(50):
            if abs(f1) <= 1e-12 or f1 == f0:
                break
            d0, f0, d1 = d1, f1, d1 - f1 * (d1 - d0) / (f1 - f0)
            f1 = residual(d1)
        delta, fd = d1, f1
    if abs(fd) > 1e-9:
        raise RuntimeError(f"concave offset solve did not converge: residual {fd:.3e} m")
    concave = _closed_side_concave(p, delta)
    B, M, T = concave

    model = _GapModel(mantle, gamma, h, pivot, concave)
    css_m, oss_m, _, _ = _measure(model, n_angles)
    # Feed gap: concave top edge T to the mantle at the closed instant (plane at phi + pi = 0).
    feed_gap = float(model.distance(model.points([model.cum[-1]]), [math.pi])[0, 0])

    z_top = float(T[1])
    bin_radius = float(T[0])
    if bin_height is None:
        bin_height = feed_bin_height(bin_radius, *(bin_feed or ()))
    bin_height = _number("bin_height", bin_height)
    if not bin_height > 0:
        raise ValueError(f"bin_height must be > 0 m, got {bin_height}")
    bin_prof = np.array([[bin_radius, 0.0], [bin_radius, bin_height]])

    # Wall 2's hole: largest horizontal radius of the mantle's section by the plane
    # z = z_top (the cone narrows upwards, so nothing above is wider; the pose at
    # any phase is a rotation about z, so phase 0 serves). Along each mantle
    # meridian psi, world z is piecewise linear and increasing in zeta, so the
    # crossing is exact by interpolation between the profile vertices.
    side = np.array([[R, 0.0], [R_top_m, H_m], [0.0, H_apex]])
    Q = _frames(gamma, [0.0])[0]
    C0 = pivot - h * Q[:, 2]
    r_in = 0.0
    for psi in np.linspace(0.0, 2.0 * math.pi, 721):
        local = np.column_stack([side[:, 0] * math.cos(psi), side[:, 0] * math.sin(psi), side[:, 1]])
        world = C0 + local @ Q.T
        if world[-1, 2] <= z_top:
            continue
        z_mer = world[:, 2]
        x = np.array([np.interp(z_top, z_mer, world[:, k]) for k in range(2)])
        r_in = max(r_in, float(np.hypot(*x)))
    if r_in > 0.0:
        r_in += disc_clearance
    if r_in >= bin_radius:
        raise ValueError(f"the mantle cap fills the feed opening at the concave top "
                         f"(inner radius {r_in / MM:.1f} mm >= bin radius {bin_radius / MM:.1f} mm)")
    wall2 = np.array([[r_in, 0.0], [bin_radius, 0.0]])

    # Exit plane: lowest chamber wall point over a revolution. A mantle profile point
    # (rho, zeta) reaches world z = zeta cos g - rho sin g at its lowest azimuth.
    z_mantle_low = float(np.min(mantle[:, 1] * math.cos(gamma) - mantle[:, 0] * math.sin(gamma)))
    exit_z = min(z_mantle_low, float(B[1]))

    r_max = max(float(B[0]), bin_radius, e + R)
    z_mantle_high = float(np.max(mantle[:, 1] * math.cos(gamma) + mantle[:, 0] * math.sin(gamma)))
    z_hi = max(z_top + bin_height, z_mantle_high)
    box_lo = np.array([-r_max - box_margin, -r_max - box_margin, exit_z - box_margin])
    box_hi = np.array([r_max + box_margin, r_max + box_margin, z_hi + box_margin])

    return CrusherGeometry(
        params=p, e=e, h=h, gamma=gamma, pivot=pivot, cap_angle=cap,
        mantle_profile=mantle, mantle_bottom=bottom, mantle_frustum=frustum, mantle_cap=cap_prof,
        concave_lower=concave[:2].copy(), concave_upper=concave[1:].copy(),
        concave_profile=concave, concave_offset=float(delta),
        z_top=z_top, bin_radius=bin_radius, bin_height=bin_height, bin_profile=bin_prof,
        wall2_inner_radius=r_in, wall2_profile=wall2, exit_z=exit_z,
        box_lo=box_lo, box_hi=box_hi,
        css_measured=float(css_m), oss_measured=float(oss_m), feed_gap_measured=feed_gap)


def revolution_walls(geometry, phase=0.0, merge_bin=True):
    """The crusher's walls as :class:`WallProfile` s (m), mantle at its t = 0 pose for ``phase``.

    * 'mantle' (moving): ``mantle_profile`` about a(0) through C(0). With a cap
      steeper than the cone angle the frustum/cap corner is concave as seen from
      the balls, so it becomes two walls 'mantle' (bottom + frustum) and 'mantle_cap'.
    * 'concave': B, M, T about the vertical axis through the origin (the corner
      M is convex as seen from the balls: one wall). ``merge_bin``: append the
      bin's top point, so the convex concave/bin corner at T gives one contact
      (two walls sharing a convex corner would both push a ball there);
      otherwise a separate 'bin' wall (the paper's wall 1).
    * 'wall2' (deletable): annulus at the concave top.
    """
    g = geometry
    C, a = g.mantle_pose(0.0, 0.0, phase)
    C, a = tuple(float(v) for v in C), tuple(float(v) for v in a)
    tup = lambda arr: tuple((float(r), float(z)) for r, z in arr)
    out = []
    if g.cap_angle > g.params.cone_angle + 1e-12:
        body = g.mantle_frustum if g.mantle_bottom is None else np.vstack([g.mantle_bottom[:1], g.mantle_frustum])
        out.append(WallProfile("mantle", tup(body), C, a, moving=True, side=-1))
        out.append(WallProfile("mantle_cap", tup(g.mantle_cap), C, a, moving=True, side=-1))
    else:
        out.append(WallProfile("mantle", tup(g.mantle_profile), C, a, moving=True, side=-1))
    zaxis = (0.0, 0.0, 1.0)
    top = (0.0, 0.0, float(g.z_top))
    if merge_bin:
        prof = np.vstack([g.concave_profile, [[g.bin_radius, g.z_top + g.bin_height]]])
        out.append(WallProfile("concave", tup(prof), (0.0, 0.0, 0.0), zaxis, side=1))
    else:
        out.append(WallProfile("concave", tup(g.concave_profile), (0.0, 0.0, 0.0), zaxis, side=1))
        out.append(WallProfile("bin", tup(g.bin_profile), top, zaxis, side=1))
    out.append(WallProfile("wall2", tup(g.wall2_profile), top, zaxis, deletable=True))
    return out


# --------------------------------------------------------------------------- Table 2

TABLE2_KEYS = ("h", "l_upper_c", "R_bot_m", "R_bot_c", "R_mid_c", "R_top_c", "R_top_m",
               "R_feed_m", "l_m", "O_bot_c", "O_mid_c", "O_top_c", "O_bot_m", "O_top_m")


def table2_paper(params):
    """Table 2's closed forms (mm; points (x, z) with z from the closed-side rim); None if missing.

    R_top_m needs the missing R_top_c: it is evaluated with our R_top_c.
    """
    p = params
    s, g, a, b = p.throw, p.eccentric_angle, p.cone_angle, p.bite_angle
    R, css, dl, F = p.R_bot_m, p.css, p.parallel_length, p.F
    l = (F - css) / math.sin(b)
    R_bot_c = math.cos(g) * (s + R) + css * math.sin(a - g)
    R_mid_c = R_bot_c - dl * math.cos(a - g)
    R_top_c_ours = _closed_side_concave(p, 0.0)[2, 0]
    z_bot = css * math.cos(a - g)
    z_mid = z_bot + dl * math.sin(a - g)
    z_top = z_mid + math.sin(a + b - g) * l
    h = 180.0 * s / (2.0 * math.pi * (g / DEG)) if g > 0 else None
    R_top_m = (R_top_c_ours - math.sin(a - g) * F) / (math.cos(g) * (s + R)) * R
    v = dict(h=h, l_upper_c=l, R_bot_m=R, R_bot_c=R_bot_c, R_mid_c=R_mid_c, R_top_c=None,
             R_top_m=R_top_m, R_feed_m=None, l_m=l, O_bot_c=(0.0, z_bot), O_mid_c=(0.0, z_mid),
             O_top_c=(0.0, z_top), O_bot_m=(s * math.cos(g), -s * math.sin(g)), O_top_m=None)
    return {k: (None if x is None else (tuple(c / MM for c in x) if isinstance(x, tuple) else x / MM))
            for k, x in v.items()}


_NOTES = {
    "h": "paper 180s/(2 pi gamma) = s/(2 gamma): half of s/tan(gamma); ours e/sin(gamma)",
    "l_upper_c": "same formula; gap F at the concave top",
    "R_bot_c": "paper cos(g)(s+R); ours exact rim e + R cos(g)",
    "R_top_c": "missing in Table 2; ours R_mid_c - l cos(a-g+b)",
    "R_top_m": "paper = radius at feed opening (with our R_top_c); ours frustum top at l_m",
    "R_feed_m": "ours: mantle radius at the foot of the feed-opening gap",
    "l_m": "physics.md; frustum, cap continues at cap_angle",
    "O_top_c": "paper gives the height only",
    "O_bot_m": "paper z = -s sin(g); exact -R sin(g)",
    "O_top_m": "missing in Table 2; ours C + l_m sin(a) a",
}


def table2(geometry):
    """Table 2's derived quantities (mm) for this geometry, with the paper's values and notes.

    Frame of Table 2: x radial towards the closed side at the closed instant,
    z measured from the closed-side mantle rim (world z - R_bot_m sin(gamma)).
    Keys: TABLE2_KEYS (floats, or (x, z) tuples for the centres O_*), plus
    e, z_rim, CSS_measured, OSS_measured, OSS_expected, feed_gap_measured,
    concave_offset, exit_z (world), z_top (world); 'paper' -> table2_paper(),
    'notes' -> short note per key.
    """
    g = geometry
    p = g.params
    gam, a = g.gamma, p.cone_angle
    z_rim = p.R_bot_m * math.sin(gam)
    B, M, T = g.concave_profile
    l_m = p.l_m
    top_m = np.array([p.e - l_m * math.sin(a) * math.sin(gam), l_m * math.sin(a) * math.cos(gam)])
    rim = np.array([p.e + p.R_bot_m * math.cos(gam), z_rim])
    t_c = np.array([-math.cos(a - gam), math.sin(a - gam)])
    s_foot = float((T - rim) @ t_c)                 # foot of the feed gap along the closed generator
    v = dict(
        h=g.h, l_upper_c=float(np.hypot(*(T - M))), R_bot_m=p.R_bot_m,
        R_bot_c=float(B[0]), R_mid_c=float(M[0]), R_top_c=float(T[0]),
        R_top_m=float(g.mantle_frustum[1, 0]), R_feed_m=p.R_bot_m - s_foot * math.cos(a),
        l_m=l_m,
        O_bot_c=(0.0, float(B[1]) - z_rim), O_mid_c=(0.0, float(M[1]) - z_rim),
        O_top_c=(0.0, float(T[1]) - z_rim), O_bot_m=(p.e, -z_rim),
        O_top_m=(float(top_m[0]), float(top_m[1]) - z_rim),
    )
    d = {k: (tuple(c / MM for c in x) if isinstance(x, tuple) else x / MM) for k, x in v.items()}
    d.update(e=g.e / MM, z_rim=z_rim / MM, CSS_measured=g.css_measured / MM,
             OSS_measured=g.oss_measured / MM,
             OSS_expected=(p.css + expected_oss_minus_css(p)) / MM,
             feed_gap_measured=g.feed_gap_measured / MM, concave_offset=g.concave_offset / MM,
             exit_z=g.exit_z / MM, z_top=g.z_top / MM)
    d["paper"] = table2_paper(p)
    d["notes"] = dict(_NOTES)
    return d


def format_table2(d):
    """Text table of :func:`table2` output: ours, Table 2's closed form, difference (mm), note."""
    def fmt(x):
        if x is None:
            return "-"
        if isinstance(x, tuple):
            return "(" + ", ".join(f"{c:.3f}" for c in x) + ")"
        return f"{x:.3f}"

    def diff(x, y):
        if x is None or y is None:
            return "-"
        if isinstance(x, tuple):
            return "(" + ", ".join(f"{a - b:+.3f}" for a, b in zip(x, y)) + ")"
        return f"{x - y:+.3f}"

    paper, notes = d.get("paper", {}), d.get("notes", {})
    rows = [("quantity", "ours (mm)", "Table 2 (mm)", "ours - T2", "note")]
    for k in TABLE2_KEYS:
        if k in d:
            rows.append((k, fmt(d[k]), fmt(paper.get(k)), diff(d[k], paper.get(k)), notes.get(k, "")))
    for k, label in (("CSS_measured", "CSS measured"), ("OSS_measured", "OSS measured"),
                     ("OSS_expected", "OSS closed form"), ("feed_gap_measured", "feed gap measured"),
                     ("e", "eccentric offset e"), ("concave_offset", "concave offset delta"),
                     ("exit_z", "exit plane z (world)"), ("z_top", "concave top z (world)")):
        if k in d:
            rows.append((label, fmt(d[k]), "", "", ""))
    widths = [max(len(r[c]) for r in rows) for c in range(4)]
    lines = []
    for i, r in enumerate(rows):
        lines.append("  ".join(r[c].ljust(widths[c]) for c in range(4)) + "  " + r[4])
        if i == 0:
            lines.append("  ".join("-" * w for w in widths) + "  " + "-" * 4)
    return "\n".join(lines)


__all__ = [
    "CrusherParams", "CrusherGeometry", "WallProfile", "build_geometry", "measure_gap",
    "gap_profile", "concave_crosses_mantle", "expected_oss_minus_css", "mantle_pose", "mantle_material_point",
    "mantle_point_velocity", "spin_rate", "feed_bin_height", "revolution_walls", "table2",
    "table2_paper", "format_table2", "MM", "DEG", "SPIN_MODES", "ECCENTRIC_OFFSETS",
]
