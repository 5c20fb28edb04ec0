"""Construction: the concave and mantle profiles from the parameters (the concave
moved until the measured CSS is the set one), the feed bin, and the walls."""
from __future__ import annotations

import math

import numpy as np

from ..units import DEG, MM
from .chamber import CrusherGeometry, WallProfile
from .gap import _GapModel, _measure
from .kinematics import _frames
from .params import FEED_BALLS, FEED_D_MAX, FEED_D_MIN, FEED_PACKING, CrusherParams, _number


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


def parallel_length_limit(p):
    """The longest parallel zone (m) whose concave top stays off the crusher axis at the
    construction's zero offset (build_geometry refuses R_top_c <= 0): the top's radius
    falls by cos(alpha - gamma) per metre of parallel zone."""
    top = _closed_side_concave(p, 0.0)[2, 0]
    return p.parallel_length + top / math.cos(p.cone_angle - p.eccentric_angle)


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
