"""Gap measurement: the distance between mantle and concave over the gyration phase
(CSS, OSS, the gap profile), and whether the concave crosses the mantle."""
from __future__ import annotations

import math

import numpy as np

from .kinematics import _frames

_SAMPLES_PER_SEGMENT = 120   # concave profile samples per segment before refinement
_S_TOL = 1e-11               # golden-section bracket along the concave profile (m)
_PHI_TOL = 1e-9              # golden-section bracket in phase (rad); the gap is quadratic there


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
        C = self.pivot - self.h * Q[..., :, 2]           # the axis a(phi) is Q's third column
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
    C = geometry.pivot - geometry.h * Q[..., :, 2]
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
