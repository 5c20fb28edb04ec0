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

Modules
-------
params.py (CrusherParams, the Table 1 parameters), kinematics.py (the gyration's
rotations and spin rate), chamber.py (WallProfile, CrusherGeometry and its poses),
gap.py (CSS, OSS and the gap profile measured), construction.py (build_geometry,
the feed bin, revolution_walls), table2.py (Table 2 against ours).
"""
from ..units import DEG, MM
from .chamber import CrusherGeometry, WallProfile
from .construction import build_geometry, feed_bin_height, parallel_length_limit, revolution_walls
from .gap import (_GapModel, _polyline_distance, concave_crosses_mantle,  # noqa: F401 (tests)
                  expected_oss_minus_css, gap_profile, measure_gap)
from .kinematics import spin_rate
from .params import (ECCENTRIC_OFFSETS, FEED_BALLS, FEED_D_MAX, FEED_D_MIN, FEED_PACKING,
                     SPIN_MODES, CrusherParams)
from .table2 import format_table2, table2, table2_paper

__all__ = [
    "CrusherParams", "CrusherGeometry", "WallProfile", "build_geometry", "measure_gap",
    "gap_profile", "concave_crosses_mantle", "expected_oss_minus_css", "spin_rate",
    "feed_bin_height", "parallel_length_limit", "revolution_walls", "table2", "table2_paper",
    "format_table2", "MM", "DEG", "SPIN_MODES", "ECCENTRIC_OFFSETS", "FEED_BALLS", "FEED_D_MIN", "FEED_D_MAX",
    "FEED_PACKING",
]
