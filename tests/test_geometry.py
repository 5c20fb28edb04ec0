"""Cone-crusher geometry: measured CSS/OSS, closed-form throw, mantle kinematics, validation."""
import math

import numpy as np
import pytest

from taichi_crusher.geometry import (
    DEG, MM, CrusherParams, build_geometry, expected_oss_minus_css, format_table2, gap_profile,
    measure_gap,
    revolution_walls, spin_rate, table2,
)

W_ECC = 300.0 * 2.0 * math.pi / 60.0      # 300 rpm, the paper's base eccentric speed (rad/s)


@pytest.fixture(scope="module")
def default_geometry():
    return build_geometry(CrusherParams.from_mm_deg())


def _brute_force_min_gap(g, half_width=3 * DEG, n_az=121, n_zeta=1201):
    """Independent check: mantle surface points near the closed side -> distance to the concave.

    Samples the mantle (frustum + cap) at the closed instant on a grid of its own
    (zeta, azimuth) coordinates and takes each point's exact distance to the
    concave surface of revolution (world (rho, z) against the concave polyline):
    the other surface and the other direction from measure_gap.
    """
    phase = 0.0                                   # closed side at azimuth pi
    C, a = g.mantle_pose(0.0, 0.0, phase)
    Q = g.mantle_frame(0.0, 0.0, 0.0, phase)
    prof = g.mantle_profile[1:] if g.mantle_bottom is not None else g.mantle_profile
    seg = np.diff(prof, axis=0)
    cum = np.concatenate([[0.0], np.cumsum(np.hypot(seg[:, 0], seg[:, 1]))])
    s = np.linspace(0.0, cum[-1], n_zeta)
    rho = np.interp(s, cum, prof[:, 0])
    zeta = np.interp(s, cum, prof[:, 1])
    # closed side at world azimuth pi; in the mantle frame e1 = Rz(0) (cos g, 0, -sin g) -> azimuth pi too
    az = math.pi + np.linspace(-half_width, half_width, n_az)
    local = np.stack([rho[:, None] * np.cos(az), rho[:, None] * np.sin(az),
                      np.broadcast_to(zeta[:, None], (n_zeta, n_az))], -1)
    world = C + local @ Q.T
    wr = np.hypot(world[..., 0], world[..., 1]).ravel()
    wz = world[..., 2].ravel()
    cc = g.concave_profile
    best = np.inf
    for k in range(len(cc) - 1):
        A, B = cc[k], cc[k + 1]
        ab = B - A
        u = np.clip(((wr - A[0]) * ab[0] + (wz - A[1]) * ab[1]) / (ab @ ab), 0.0, 1.0)
        d = np.hypot(wr - (A[0] + u * ab[0]), wz - (A[1] + u * ab[1]))
        best = min(best, float(d.min()))
    return best


@pytest.mark.parametrize("css", [12.0, 15.0, 18.0])
@pytest.mark.parametrize("bite", [18.0, 20.0, 22.0])
def test_measured_css_equals_setting(css, bite):
    g = build_geometry(CrusherParams.from_mm_deg(css=css, bite_angle=bite), n_angles=360)
    measured, oss = measure_gap(g, n_angles=720)
    assert abs(measured - css * MM) < 0.05 * MM
    assert abs(g.css_measured - css * MM) < 0.05 * MM
    # the independent brute-force distance from the mantle side agrees
    assert abs(_brute_force_min_gap(g) - css * MM) < 0.05 * MM
    # gap F at the feed opening, closed side
    assert abs(g.feed_gap_measured - 55 * MM) < 0.05 * MM
    assert oss > measured


@pytest.mark.parametrize("offset", ["s", "s/2"])
@pytest.mark.parametrize("css", [12.0, 18.0])
def test_oss_minus_css_matches_throw_geometry(offset, css):
    """OSS - CSS = 2 e sin(a+g) + 2 R sin g cos(a+g) - 2 CSS sin^2 g - dl sin 2g.

    The closed form is exact for this construction (derivation: geometry module
    docstring), so the only differences are the numerical minimisation (~1e-9 mm)
    and the concave-offset solve (residual < 1e-9 m): 1e-3 mm is a generous bound
    that still resolves every term (the smallest, 2 CSS sin^2 g, is 0.03 mm; the
    tilt term 2 R sin g cos(a+g) that the naive 2 e sin(a) misses is 7 mm).
    """
    p = CrusherParams.from_mm_deg(css=css, eccentric_offset=offset)
    g = build_geometry(p, n_angles=360)
    css_m, oss_m = measure_gap(g, n_angles=360)
    expected = expected_oss_minus_css(p)
    assert abs((oss_m - css_m) - expected) < 1e-3 * MM
    e = 4.5 * MM if offset == "s" else 2.25 * MM
    assert g.e == pytest.approx(e)
    # OSS (open side in the plane) is also the largest plane gap over the revolution
    psi, gaps = gap_profile(g, n_angles=72)
    assert gaps.max() <= oss_m + 1e-12 and gaps.max() == pytest.approx(oss_m, abs=1e-9)
    assert gaps[np.argmin(np.abs(psi))] == pytest.approx(css_m, abs=1e-9)


def test_default_numbers(default_geometry):
    g = default_geometry
    d = table2(g)
    assert d["CSS_measured"] == pytest.approx(15.0, abs=1e-6)
    assert d["OSS_measured"] == pytest.approx(25.198, abs=1e-3)
    assert d["h"] == pytest.approx(4.5 / math.sin(2 * DEG), rel=1e-12)
    # Table 2 entries that are complete and consistent with this construction
    paper = d["paper"]
    for key in ("l_upper_c", "R_bot_m", "l_m"):
        assert d[key] == pytest.approx(paper[key], abs=1e-9)
    for key in ("R_bot_c", "R_mid_c"):          # paper cos(g)(s + R) vs exact e + R cos(g)
        assert d[key] - paper[key] == pytest.approx(4.5 * (1 - math.cos(2 * DEG)), abs=1e-6)
    for key in ("O_bot_c", "O_mid_c", "O_top_c"):
        assert d[key] == pytest.approx(paper[key], abs=1e-6)
    assert "R_top_c" in format_table2(d)


def test_no_gyration_gives_uniform_gap():
    g = build_geometry(CrusherParams.from_mm_deg(eccentric_angle=0.0), n_angles=72)
    css_m, oss_m = measure_gap(g, n_angles=72)
    assert css_m == pytest.approx(15 * MM, abs=1e-9)
    assert oss_m == pytest.approx(15 * MM, abs=1e-9)
    assert g.e == 0.0 and g.h == 0.0


def test_pose_offsets_bottom_centre_by_e(default_geometry):
    g = default_geometry
    for t in np.linspace(0.0, 0.2, 7):
        C, a = g.mantle_pose(t, W_ECC, phase=0.3)
        assert np.linalg.norm(a) == pytest.approx(1.0)
        assert math.hypot(C[0], C[1]) == pytest.approx(4.5 * MM, rel=1e-12)
        assert C[2] == pytest.approx(0.0, abs=1e-15)
        assert math.acos(a[2]) == pytest.approx(2 * DEG, rel=1e-12)
        # the axis passes through the fixed pivot
        assert np.allclose(C + g.h * a, g.pivot, atol=1e-15)


@pytest.mark.parametrize("mode", ["paper", "none", "given"])
def test_material_point_velocity_is_omega_cross_r(default_geometry, mode):
    g = default_geometry
    p = g.params
    w_spin = spin_rate(mode, p, W_ECC, given=7.5)
    expected_spin = {"paper": -(150 + 4.5) / 150 * W_ECC, "none": 0.0, "given": 7.5}[mode]
    assert w_spin == pytest.approx(expected_spin)
    rng = np.random.default_rng(3)
    # points on the mantle surface and off it (body coordinates, m)
    body = np.column_stack([rng.uniform(-0.15, 0.15, 20), rng.uniform(-0.15, 0.15, 20),
                            rng.uniform(0.0, 0.15, 20)])
    dt = 1e-6
    for t in (0.0, 0.0137, 0.21):
        x = g.mantle_material_point(body, t, W_ECC, w_spin, phase=0.4)
        fd = (g.mantle_material_point(body, t + dt, W_ECC, w_spin, phase=0.4)
              - g.mantle_material_point(body, t - dt, W_ECC, w_spin, phase=0.4)) / (2 * dt)
        v = g.mantle_point_velocity(x, t, W_ECC, w_spin, phase=0.4)
        assert np.all(np.linalg.norm(fd - v, axis=1) <= 1e-6 * np.linalg.norm(v, axis=1))
        # the material point keeps its mantle-frame coordinates: rigid motion with the pose
        C, a = g.mantle_pose(t, W_ECC, phase=0.4)
        assert np.allclose((x - C) @ a, body[:, 2], atol=1e-12)
        assert np.allclose(np.linalg.norm(x - C, axis=1), np.linalg.norm(body, axis=1), atol=1e-12)
    # at t = 0 the body coordinates are the mantle frame of the initial pose
    C0, _ = g.mantle_pose(0.0, W_ECC, phase=0.4)
    Q0 = g.mantle_frame(0.0, W_ECC, w_spin, phase=0.4)
    assert np.allclose(g.mantle_material_point(body, 0.0, W_ECC, w_spin, 0.4), C0 + body @ Q0.T)


def test_spin_modes_reject_bad_input(default_geometry):
    p = default_geometry.params
    with pytest.raises(ValueError, match="mode"):
        spin_rate("backwards", p, W_ECC)
    with pytest.raises(ValueError, match="given"):
        spin_rate("given", p, W_ECC)
    assert spin_rate("rolling", p, W_ECC) == pytest.approx(spin_rate("paper", p, W_ECC))


def test_walls_are_plain_profiles(default_geometry):
    g = default_geometry
    walls = revolution_walls(g)
    names = [w.name for w in walls]
    assert names == ["mantle", "concave", "wall2"]
    for w in walls:
        prof = np.asarray(w.profile)
        assert prof.shape[1] == 2 and np.all(prof[:, 0] >= 0)
        kw = w.revolution_kwargs()
        assert set(kw) == {"name", "profile", "origin", "axis", "side"}
    assert [w.name for w in revolution_walls(g, merge_bin=False)] == ["mantle", "concave", "bin", "wall2"]
    steep = build_geometry(g.params, cap_angle=60 * DEG, n_angles=72)
    assert [w.name for w in revolution_walls(steep)][:2] == ["mantle", "mantle_cap"]
    # everything inside the domain box, the exit plane below the chamber
    assert g.box_lo[2] < g.exit_z < g.concave_profile[0, 1] < g.z_top < g.box_hi[2]
    assert g.box_hi[0] > g.concave_profile[0, 0]
    # wall 2 clears the mantle when the apex rises above the concave top (CSS 18, beta 22)
    g18 = build_geometry(CrusherParams.from_mm_deg(css=18, bite_angle=22), n_angles=72)
    apex_z = g18.mantle_profile[-1, 1] * math.cos(g18.gamma)
    assert apex_z > g18.z_top and 0 < g18.wall2_inner_radius < g18.bin_radius


@pytest.mark.parametrize("key, value", [
    ("F", 0.0), ("css", 0.0), ("css", 55.0), ("css", -1.0), ("throw", -0.1),
    ("bite_angle", 0.0), ("bite_angle", 90.0), ("cone_angle", 0.0), ("cone_angle", 90.0),
    ("eccentric_angle", -1.0), ("eccentric_angle", 90.0), ("parallel_length", 0.0),
    ("mantle_bottom_diameter", -300.0), ("css", float("nan")), ("throw", "4.5"),
    ("eccentric_offset", "2s"),
])
def test_bad_parameters_name_the_key(key, value):
    with pytest.raises(ValueError, match=key):
        CrusherParams.from_mm_deg(**{key: value})


def test_unbuildable_geometry_is_rejected():
    with pytest.raises(ValueError, match="bite_angle"):
        build_geometry(CrusherParams.from_mm_deg(css=2.0, bite_angle=8.0))
    with pytest.raises(ValueError, match="eccentric_angle"):
        build_geometry(CrusherParams.from_mm_deg(cone_angle=10.0, eccentric_angle=12.0))
    with pytest.raises(ValueError, match="cap_angle"):
        build_geometry(CrusherParams.from_mm_deg(), cap_angle=95 * DEG)


@pytest.mark.parametrize("css", [12.0, 18.0])
def test_chamber_cross_section_shows_the_measured_gaps(css, tmp_path, capsys):
    """The figure's section (the plane through the axis and the closed side, at the
    closed instant) holds the measured gaps: concave bottom to the mantle = CSS,
    top of the parallel zone on the open side = OSS, concave top = feed opening.
    `taichi-crusher geometry --plot` writes it; a bad file name or geometry writes nothing."""
    from taichi_crusher import cli, plot
    g = build_geometry(CrusherParams.from_mm_deg(css=css), n_angles=360)
    sec = plot.chamber_sections(g)
    B, M, T = g.concave_profile * 1e3

    def gap(point, mantle):
        return float(np.linalg.norm(plot._closest_on_polyline(point, mantle) - point))

    assert gap(B, sec["closed_mantle"]) == pytest.approx(g.css_measured * 1e3, abs=1e-9)
    assert gap(np.array([-M[0], M[1]]), sec["open_mantle"]) == pytest.approx(
        g.oss_measured * 1e3, abs=1e-6)
    assert gap(T, sec["closed_mantle"]) == pytest.approx(g.feed_gap_measured * 1e3, abs=1e-9)
    path = tmp_path / "chamber.png"
    assert cli.main(["geometry", "--css", str(css), "--plot", str(path)]) == 0
    assert path.stat().st_size > 10_000 and f"wrote {path}" in capsys.readouterr().out
    bad = tmp_path / "bad.png"
    assert cli.main(["geometry", "--eccentric-angle", "0", "--plot", str(bad)]) == 2
    assert cli.main(["geometry", "--plot", str(tmp_path / "chamber.txt")]) == 2
    assert "error: geometry.eccentric_angle_deg" in capsys.readouterr().err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["chamber.png"]


def test_concave_crossing_the_mantle_is_detected():
    """The built chamber keeps the concave outside the mantle over a revolution; the
    same concave moved inwards by CSS + 5 mm passes through the mantle's frustum."""
    import dataclasses
    from taichi_crusher.geometry import concave_crosses_mantle
    g = build_geometry(CrusherParams.from_mm_deg(), n_angles=72)
    assert not concave_crosses_mantle(g)
    inward = g.concave_profile - np.array([g.css_measured / math.sin(math.radians(43)) + 0.005,
                                           0.0])
    assert concave_crosses_mantle(dataclasses.replace(g, concave_profile=inward))
