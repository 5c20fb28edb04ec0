"""The analysis scripts on synthetic inputs: results/compare.py's verdicts and the
paper's ranking; bench/mechanism.py's nip classification and compression."""
import importlib.util
import os
import sys

import numpy as np
import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def script(name, path):
    spec = importlib.util.spec_from_file_location(name, os.path.join(ROOT, *path))
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


compare = script("compare", ("results", "compare.py"))
mechanism = script("mechanism", ("bench", "mechanism.py"))
sys.path.insert(0, os.path.join(ROOT, "bench"))     # fidelity.py imports its neighbours
fidelity = script("fidelity", ("bench", "fidelity.py"))


def effects(b, sigma0, m, scatter=0.1):
    return {name: {"P50_mm": (size, scatter)} for name, size in
            (("b", b), ("sigma0", sigma0), ("m", m))}


@pytest.mark.parametrize("sizes, found, verdict", [
    ((3.0, 2.0, 0.5), "b > sigma0 > m", "reproduced"),
    ((2.1, 2.0, 0.5), "b > sigma0 > m", "same order, within the seed scatter"),
    ((1.0, 2.0, 0.5), "sigma0 > b > m", "not reproduced"),
    ((0.02, 2.66, 0.09), "sigma0 > m > b", "not reproduced"),
])
def test_the_ranking_needs_each_step_beyond_both_scatters(sizes, found, verdict):
    assert compare.rank_verdict(effects(*sizes), "P50_mm") == (found, verdict)


def test_a_single_seed_leaves_the_ranking_unjudged():
    e = effects(3.0, 2.0, 0.5)
    e["sigma0"]["P50_mm"] = (2.0, np.nan)
    assert compare.rank_verdict(e, "P50_mm")[1].startswith("not judged")


def test_a_missing_sweep_gives_no_ranking():
    e = effects(3.0, 2.0, 0.5)
    del e["m"]
    assert compare.rank_verdict(e, "P50_mm") == ("", "no data")


@pytest.mark.parametrize("diff, noise, sign, text", [
    (-1.0, 0.5, -1, "reproduced"),
    (-0.4, 0.5, -1, "same direction, within the seed scatter"),
    (+1.0, 0.5, -1, "not reproduced"),
    (0.2, 0.5, 0, "reproduced: no effect larger than the seed scatter"),
    (0.8, 0.5, 0, "not reproduced: an effect larger than the seed scatter"),
    (np.nan, np.nan, 1, "no data: every run of one of the two settings failed"),
    (-1.0, np.nan, -1, "not judged: one setting has a single seed (its scatter is unknown)"),
])
def test_a_finding_counts_only_beyond_the_seed_scatter(diff, noise, sign, text):
    assert compare.verdict(diff, noise, sign) == text


def effect_row(**stats):
    """An effects.csv row: {statistic: (effect, scatter)}."""
    import pandas as pd
    return pd.Series({k: v for c, (e, n) in stats.items()
                      for k, v in ((c, e), (c + "_scatter", n))})


def test_the_plain_summary_says_reproduced_partly_or_not():
    checks = [("P50_mm", +1), ("events", -1)]
    assert compare.plain_verdict(effect_row(P50_mm=(1.0, 0.5), events=(-50, 20)),
                                 checks)[0] == "reproduced"
    assert compare.plain_verdict(effect_row(P50_mm=(0.3, 0.5), events=(-50, 20)),
                                 checks)[0] == \
        "partly: as the paper on events; not on P50_mm"
    assert compare.plain_verdict(effect_row(P50_mm=(-1.0, 0.5), events=(10, 20)),
                                 checks)[0] == "not reproduced"
    # a finding the paper calls weak: reproduced only when nothing moves beyond the scatter
    none = [("P50_mm", 0), ("events", 0)]
    assert compare.plain_verdict(effect_row(P50_mm=(0.1, 0.5), events=(5, 20)),
                                 none)[0] == "reproduced"
    assert compare.plain_verdict(effect_row(P50_mm=(0.1, 0.5), events=(50, 20)),
                                 none)[0] == "partly: as the paper on P50_mm; not on events"
    assert compare.plain_verdict(effect_row(P50_mm=(np.nan, np.nan), events=(5, 20)),
                                 checks)[0] == "not run at both settings yet"


def test_a_ball_gripped_at_the_closed_side_reads_as_nipped():
    """A ball whose centre is as far from the mantle as from the concave, at the
    closed side, with that distance as radius, touches both walls; half as large,
    neither. Its compression to strength counts both of its contacts: strength d / E
    under the linear law (each closes F / (4 R E), F = strength d^2), and twice
    (3 F / (4 E* sqrt(R)))^(2/3) under Hertz."""
    import pandas as pd
    from taichi_crusher import config as cfg, geometry

    conf = cfg.load_run_config(os.path.join(ROOT, "configs", "paper.yaml"))
    geo = geometry.build_geometry(conf.geometry.params())
    model = geometry._GapModel(geo.mantle_profile, geo.gamma, geo.h, geo.pivot,
                               geo.concave_profile)
    z = geo.exit_z + 0.03                       # in the parallel zone
    rho_c = float(np.interp(z, geo.concave_profile[:, 1], geo.concave_profile[:, 0]))

    def imbalance(rho):                          # at azimuth pi: the closed side at phi = 0
        x = np.array([[-rho, 0.0, z]])
        return (float(model.distance(x, [0.0])[0, 0]) -
                float(geometry._polyline_distance(np.array([rho]), np.array([z]),
                                                  geo.concave_profile)[0]))
    lo, hi = rho_c - 0.03, rho_c                 # mantle side, concave side
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if imbalance(mid) < 0 else (lo, mid)
    rho = 0.5 * (lo + hi)
    r = float(model.distance(np.array([[-rho, 0.0, z]]), [0.0])[0, 0])
    assert 0.5 * conf.geometry.css_mm * 1e-3 < r < 0.5 * (conf.geometry.css_mm + 10) * 1e-3
    ev = pd.DataFrame(dict(time_s=[1.0, 1.0], x_m=[-rho] * 2, y_m=[0.0] * 2, z_m=[z] * 2,
                           diameter_mm=[2e3 * r, 1e3 * r], q_pa=[0.9e7, 0.9e7],
                           strength_pa=[1e7, 1e7], generation=[0, 0]))
    f = mechanism.event_features(ev, conf, settled_at=1.0)
    assert list(f["where"]) == ["nip", "bed"]
    assert np.allclose(np.abs(f["azimuth_from_closed_deg"]), 0.0, atol=1e-9)
    assert np.allclose(f["q_over_threshold"], 1.0)
    E = conf.material.youngs_modulus_gpa * 1e9
    assert np.isclose(f["compression_needed_um"].iloc[0], 1e6 * 1e7 * 2 * r / E)
    import dataclasses
    hertz = dataclasses.replace(conf, contact=dataclasses.replace(conf.contact,
                                                                  model="hertz_mindlin"))
    fh = mechanism.event_features(ev, hertz, settled_at=1.0)
    estar = E / (1 - conf.material.poisson_ratio ** 2)
    force = 1e7 * (2 * r) ** 2
    assert np.isclose(fh["compression_needed_um"].iloc[0],
                      1e6 * 2 * (3 * force / (4 * estar * np.sqrt(r))) ** (2 / 3))
    # over a gyration the mantle's surface near a fixed point X swings by at most the
    # chord 2 sin(gamma) |X - pivot| of its tilt, and by more than half of OSS - CSS
    chord = 2 * np.sin(geo.gamma) * np.linalg.norm(np.array([-rho, 0.0, z]) - geo.pivot)
    assert 0.5e3 * (geo.oss_measured - geo.css_measured) < f["local_stroke_mm"].iloc[0] \
        <= 1e3 * chord * (1 + 1e-9)


choke_report = script("choke_report", ("results", "choke_report.py"))


def choke_summary(capacity, p80, seeds=(1, 2, 3), spread=0.2):
    """A sweep's summary.csv: per speed, seeds scattered by +-spread around the means."""
    import pandas as pd
    rows = []
    for speed, cap, p in zip((150, 250, 350, 450), capacity, p80):
        for k, seed in enumerate(seeds):
            jitter = spread * (k - 1)
            rows.append({"motion.speed_rpm": speed, "seed": seed,
                         "stop_reason": "steady state measured",
                         **{stat: 1.0 for stat in choke_report.STATS},
                         "capacity_t_h": cap + jitter, "P80_mm": p + jitter})
    return choke_report.by_setting(pd.DataFrame(rows), "motion.speed_rpm")


def test_choke_report_finds_a_capacity_maximum_only_beyond_the_scatter():
    t = choke_summary([10.0, 14.0, 12.0, 9.0], [20.0, 19.0, 18.0, 17.0])
    assert t["steady_seeds"].tolist() == [3, 3, 3, 3]
    assert t["capacity_t_h_max"][1] - t["capacity_t_h_min"][1] == pytest.approx(0.4)
    text = choke_report.capacity_shape(t, "motion.speed_rpm")
    assert "peaks at 250" in text and "interior maximum beyond" in text
    assert "falls by 3 from 150 to 450" in choke_report.trend(t, "P80_mm", "motion.speed_rpm",
                                                             "P80")
    # a statistic of order 0.01 (kWh/t) keeps its digits: three significant figures
    small = t.assign(**{c: t[c] * 1e-3 for c in ("P80_mm", "P80_mm_min", "P80_mm_max")})
    assert "falls by 0.003 from" in choke_report.trend(small, "P80_mm", "motion.speed_rpm",
                                                       "P80")
    flat = choke_summary([10.0, 10.3, 10.1, 10.0], [20.0, 20.1, 20.0, 19.9])
    assert "not a resolved maximum" in choke_report.capacity_shape(flat, "motion.speed_rpm")
    assert "within the seed scatter" in choke_report.trend(flat, "P80_mm", "motion.speed_rpm",
                                                           "P80")
    rising = choke_summary([8.0, 9.0, 10.0, 11.0], [20.0, 19.0, 18.0, 17.0])
    text = choke_report.capacity_shape(rising, "motion.speed_rpm")
    assert "largest at the highest" in text
    assert "it rises by 3 t/h from 150 to 450 (beyond the seed scatter)" in text


def test_choke_report_names_each_sweeps_law_and_warns_when_they_differ(tmp_path):
    import yaml
    for name, model, e, relax in (("speed", "linear", 5.0, "expand"),
                                  ("css", "hertz_mindlin", 70.0, "memory")):
        case = tmp_path / name / "cases" / "case_000"
        case.mkdir(parents=True)
        contact = {"model": model} if model != "linear" else {}   # an older package's
        (case / "config_resolved.yaml").write_text(yaml.safe_dump(
            {"contact": contact, "material": {"youngs_modulus_gpa": e},
             "breakage": {"relaxation": relax}}))
    laws = {n: choke_report.law_of(str(tmp_path / n)) for n in ("speed", "css", "linear")}
    assert laws["speed"] == "linear contacts at E = 5 GPa, relaxation expand"
    assert laws["css"] == "hertz_mindlin contacts at E = 70 GPa, relaxation memory"
    assert laws["linear"] == ""
    text = "\n".join(choke_report.mixed_banner({k: laws[k] for k in ("speed", "css")}))
    assert "different configurations" in text and "speed: linear" in text
    assert choke_report.mixed_banner({"speed": laws["css"], "css": laws["css"]}) == []
    # Bond's law (Wi 15 kWh/t) from F80 25.6 mm to P80 14.4 mm: 150 (1/120 - 1/160) = 0.3125
    assert choke_report.bond_kwh_t(25.6, 14.4) == pytest.approx(0.3125)


def test_the_paper_reference_case_runs_once_for_every_finding_that_has_it():
    """split triple and m 2.65 are configs/paper.yaml's own values: one case set (the
    first finding's) serves both; other settings keep their own; paper_freeze, which
    runs no split, keeps m's."""
    assert fidelity.is_reference("split", "lo") and fidelity.is_reference("m", "lo")
    assert not any(fidelity.is_reference(f, w) for f in ("css", "speed", "sigma0", "b")
                   for w in ("lo", "hi"))
    assert fidelity.canonical("paper", "m", "lo") == ("split", "lo")
    assert fidelity.canonical("E10_dt05", "m", "lo") == ("split", "lo")
    assert fidelity.canonical("paper", "split", "lo") == ("split", "lo")
    assert fidelity.canonical("paper", "m", "hi") == ("m", "hi")
    assert fidelity.canonical("paper_freeze", "m", "lo") == ("m", "lo")
    assert fidelity.case_folder("out", "paper", "m", "lo") == os.path.join("out", "paper_split_lo")


def synthetic_fidelity_table(flip=None, fines_drop=0.0, e10_flip=None, hertz=None,
                             finest=None):
    """Cases of 'paper' (CPU 100 s), 'E10_dt05' (the paper's values, CPU 10 s) and
    'fast' (CPU 5 s; the P50 effect of finding ``flip`` reversed, ``fines_drop`` points
    fewer passing 8 mm), 3 seeds per setting, small seed scatter; with ``hertz`` (flip,
    fines_drop) also 'hertz_dt05' (CPU 4 s), the same changes applied to it; ``e10_flip``
    reverses a finding of 'E10_dt05'. ``finest``: {preset: (finding, change)} adds change
    to % passing the finest sieve at that finding's second setting (no effect elsewhere:
    its seed scatter is 0.004)."""
    import pandas as pd
    rows = []
    presets = [("paper", 100.0), ("E10_dt05", 10.0), ("fast", 5.0)]
    if hertz is not None:
        presets.append(("hertz_dt05", 4.0))
    for preset, cpu in presets:
        p_flip, p_drop = {"fast": (flip, fines_drop), "E10_dt05": (e10_flip, 0.0),
                          "hertz_dt05": hertz}.get(preset) or (None, 0.0)
        for k, (finding, (_, lo, hi, _)) in enumerate(fidelity.FINDINGS.items()):
            for setting in (lo, hi):
                step = 1.0 if setting == hi else 0.0
                sign = -1.0 if finding == p_flip else 1.0
                f_finding, f_change = (finest or {}).get(preset, (None, 0.0))
                fine = f_change * step if finding == f_finding else 0.0
                for seed in (1, 2, 3):
                    jitter = 0.01 * seed
                    rows.append(dict(
                        preset=preset, finding=finding, setting=setting, seed=seed,
                        finished=True, P50_mm=14.0 + sign * (k + 1) * step + jitter,
                        P80_mm=18.0 + (k + 1) * step + jitter,
                        passing_8mm=3.0 - 0.5 * step + jitter - p_drop,
                        passing_finest=0.1 + 0.001 * seed + fine,
                        events=300.0 - 50 * step + seed,
                        cpu_s=cpu, wall_s=cpu))
    return pd.DataFrame(rows)


@pytest.mark.parametrize("flip, fines_drop, chosen", [
    (None, 0.0, "fast"),        # both keep everything: the faster
    ("css", 0.0, "E10_dt05"),   # the faster loses a trend: a preset 2x slower that keeps it
    (None, 0.5, "E10_dt05"),    # the faster makes too few fines
])
def test_the_preset_is_the_fastest_that_keeps_every_finding_and_the_fines(flip, fines_drop,
                                                                           chosen):
    table = synthetic_fidelity_table(flip, fines_drop)
    eff = fidelity.effects(table)
    choice, name = fidelity.preset_choice(table, fidelity.verdicts(eff), fidelity.levels(table))
    assert name == chosen
    c = choice.set_index("preset")
    assert c.loc["E10_dt05", "speedup_cpu"] == pytest.approx(10.0)
    assert c.loc["fast", "speedup_cpu"] == pytest.approx(20.0)
    assert c.loc["E10_dt05", "findings_kept"] == len(fidelity.FINDINGS)
    if flip:
        assert "css: P50_mm" in c.loc["fast", "not_kept"]
    if fines_drop:
        assert c.loc["fast", "fines_within"] == 0


@pytest.mark.parametrize("fast, hertz, chosen", [
    ((None, 0.0), (None, 0.5), "hertz_dt05"),    # other fines, every finding kept, faster
    ((None, 0.0), ("css", 0.0), "fast"),         # Hertz loses a finding the linear keeps
    (("css", 0.0), (None, 0.5), "hertz_dt05"),   # fast loses css: against E10_dt05, faster
    ((None, 0.5), ("b", 0.0), "E10_dt05"),       # Hertz loses b, which E10_dt05 keeps
    (("css", 0.0, "css"), (None, 0.5), "hertz_dt05"),  # no linear keeps css: Hertz keeps more
    (("css", 0.0, "css"), ("b", 0.0), None),     # nor does Hertz keep what they keep (b)
])
def test_another_contact_law_replaces_the_linear_preset_when_it_keeps_what_that_keeps(
        fast, hertz, chosen):
    """Issue 29 item 7: Hertz-Mindlin (hertz_dt05) is chosen over the linear preset the
    rule picks when it keeps every finding that one keeps and costs less; its fines may
    differ (another law), the linear candidates' may not."""
    table = synthetic_fidelity_table(*fast, hertz=hertz)
    eff = fidelity.effects(table)
    choice, name = fidelity.preset_choice(table, fidelity.verdicts(eff), fidelity.levels(table))
    assert name == chosen
    c = choice.set_index("preset")
    assert c.loc["hertz_dt05", "law"] == "changed" and c.loc["fast", "law"] == "linear"
    assert c.loc["hertz_dt05", "speedup_cpu"] == pytest.approx(25.0)
    if hertz[1]:
        assert c.loc["hertz_dt05", "fines_within"] == 0
    text = fidelity.choice_text(choice, name)
    assert text.startswith(f"Chosen: **{name}**" if name else "No linear candidate")
    assert name is None or ("another contact law" in text) == (name == "hertz_dt05")


@pytest.mark.parametrize("hertz_finest, chosen", [
    (None, "hertz_dt05"),           # no fines effect at the finest sieve: no contradiction
    (("css", 0.02), "E10_dt05"),    # the opposite sign beyond both scatters: not kept
])
def test_another_law_s_fines_effects_are_read_by_sign_alone(hertz_finest, chosen):
    """The paper's fidelity passes more at the finest sieve at CSS 12 mm than at 18 mm (an
    effect beyond its scatter), E10_dt05 too, fast and Hertz not at all. fast loses css
    (strictly read, a linear candidate); Hertz, another law, keeps it unless its own effect
    is beyond its scatter with the other sign (keeps_law), and only so replaces E10_dt05;
    read strictly it would not (kept_strictly)."""
    finest = {"paper": ("css", -0.02), "E10_dt05": ("css", -0.02)}
    if hertz_finest:
        finest["hertz_dt05"] = hertz_finest
    table = synthetic_fidelity_table(hertz=(None, 0.0), finest=finest)
    eff = fidelity.effects(table)
    ver = fidelity.verdicts(eff).set_index(["preset", "finding"])
    assert not ver.loc[("fast", "css"), "keeps_all"]
    assert not ver.loc[("hertz_dt05", "css"), "keeps_all"]
    assert ver.loc[("hertz_dt05", "css"), "keeps_law"] == (hertz_finest is None)
    choice, name = fidelity.preset_choice(table, fidelity.verdicts(eff), fidelity.levels(table))
    assert name == chosen
    c = choice.set_index("preset")
    assert "css" not in c.loc["hertz_dt05", "kept_strictly"]
    assert ("css" in c.loc["hertz_dt05", "kept"]) == (hertz_finest is None)
    assert "css: passing_finest" in c.loc["fast", "not_kept"]
    assert "css" not in c.loc["fast", "kept"]          # a linear candidate: read strictly


def test_a_fidelity_run_leaves_the_tables_of_the_folder_as_they_were(tmp_path, monkeypatch,
                                                                      capsys):
    """A run of one preset's case sets must not replace the tables (and the README naming
    the package commit that results/reuse_cases.py reads) made over every preset by
    --compare-only: without --tables a run writes none."""
    ran = []
    monkeypatch.setattr(fidelity, "run_case_set", lambda *a: ran.append(a[:3]))
    (tmp_path / "README.md").write_text("The cases ran with the package at commit abc1234; ")
    monkeypatch.setattr(sys, "argv", ["fidelity.py", "--out", str(tmp_path), "--presets",
                                      "hertz_dt05", "--findings", "css"])
    fidelity.main()
    assert ran == [("hertz_dt05", "css", "lo"), ("hertz_dt05", "css", "hi")]
    assert (tmp_path / "README.md").read_text().startswith("The cases ran with the package")
    assert sorted(os.listdir(tmp_path)) == ["README.md"]
    assert "--compare-only" in capsys.readouterr().out


def test_no_preset_is_chosen_before_the_paper_fidelity_has_every_finding():
    table = synthetic_fidelity_table()
    table = table[~((table["preset"] == "paper") & (table["finding"] == "m"))]
    eff = fidelity.effects(table)
    choice, name = fidelity.preset_choice(table, fidelity.verdicts(eff), fidelity.levels(table))
    assert name is None
    assert set(choice["findings_judged"]) == {len(fidelity.FINDINGS) - 1}


def test_the_stiffness_paragraph_splits_events_into_nip_and_one_wall(tmp_path):
    import pandas as pd
    m = pd.DataFrame([
        dict(folder="fidelity/paper_sigma0_lo", setting=10, events=350.0, nip_pct=70.0,
             one_wall_pct=30.0),
        dict(folder="fidelity/fast_sigma0_lo", setting=10, events=250.0, nip_pct=96.0,
             one_wall_pct=4.0),
        dict(folder="fidelity/fast_css_lo", setting=12, events=400.0, nip_pct=99.0,
             one_wall_pct=1.0)])          # no paper run at this setting: not compared
    events = pd.DataFrame(dict(settling=[False] * 4 + [True], where=["nip", "nip", "one_wall",
                                                                      "one_wall", "one_wall"],
                               diameter_mm=[20.0, 22.0, 8.0, 12.0, 5.0],
                               generation=[0, 0, 2, 1, 0]))
    events.to_csv(tmp_path / "events.csv", index=False)
    text = "\n".join(compare.stiffness_lines(m, str(tmp_path / "events.csv")))
    assert "| sigma0_lo (10) | fast | 250 | 240 | 10 |" in text
    assert "css_lo" not in text
    # nip 245 -> 240 (-2 %), one wall 105 -> 10 (-90 %)
    assert "nip breakages differ by -2 to -2 %" in text
    assert "by -90 to -90 %" in text
    assert "median diameter of 21.0 mm (smallest 20.0)" in text
    assert "one wall 10.0 mm (mean generation 1.5)" in text
    assert "100 % of the breakages of balls under 10 mm happen outside the nip" in text


def test_a_candidate_that_ran_one_setting_is_not_judged_on_that_finding():
    table = synthetic_fidelity_table()
    hi = fidelity.FINDINGS["css"][2]
    table = table[~((table["preset"] == "fast") & (table["finding"] == "css")
                    & (table["setting"] == hi))]
    ver = fidelity.verdicts(fidelity.effects(table))
    assert not ((ver["preset"] == "fast") & (ver["finding"] == "css")).any()
    choice, name = fidelity.preset_choice(table, ver, fidelity.levels(table))
    assert choice.set_index("preset").loc["fast", "findings_judged"] == len(fidelity.FINDINGS) - 1
    assert name == "E10_dt05"


def test_a_finding_whose_reference_has_one_seed_of_a_setting_waits():
    """One seed at a setting gives no scatter: the finding is not judged for any
    candidate (it would otherwise read as not kept) until a second seed has run."""
    table = synthetic_fidelity_table()
    lo = fidelity.FINDINGS["split"][1]
    table = table[~((table["preset"] == "paper") & (table["finding"] == "split")
                    & (table["setting"] == lo) & (table["seed"] > 1))]
    ver = fidelity.verdicts(fidelity.effects(table))
    assert not (ver["finding"] == "split").any()
    assert (ver["finding"] == "css").any()
    choice, name = fidelity.preset_choice(table, ver, fidelity.levels(table))
    assert name is None


reuse_cases = script("reuse_cases", ("results", "reuse_cases.py"))


def test_a_sweep_reuses_only_the_same_case_run_serial_by_this_package(tmp_path):
    """results/reuse_cases.py copies a finished case whose configuration is the sweep
    case's but for kernel scheduling; a case with another seed, a failed one, and any
    case of a source whose README names a package that differs, are not copied."""
    import subprocess
    import pandas as pd
    import yaml
    from taichi_crusher import config as cfg, sweep
    base = tmp_path / "base.yaml"
    base.write_text(yaml.safe_dump({"scene": "crusher", "feed": {"n": 5}}))
    spec = tmp_path / "sw.yaml"
    spec.write_text(yaml.safe_dump({"base": "base.yaml", "axes": {"geometry.css_mm": [12, 18]},
                                    "seeds": [1, 2]}))
    cases = sweep.Sweep(str(spec)).cases
    src = tmp_path / "fidelity"

    def finished(folder, case, seed=None, stop="all feed exited", mode="serial", d=None):
        d = d or src / folder / "cases" / "case_000"
        d.mkdir(parents=True)
        data = cfg.to_dict(cfg.build(cfg.CrusherConfig, case["data"]))
        data["numerics"].update(kernel_mode=mode, threads=None)
        if seed is not None:
            data["feed"]["seed"] = seed
        (d / "config_resolved.yaml").write_text(yaml.safe_dump(data))
        pd.DataFrame([{"stop_reason": stop}]).to_csv(d / "summary.csv", index=False)

    finished("a", cases[0])                       # css 12, seed 1: the same case
    finished("b", cases[1], seed=7)               # another feed seed
    finished("c", cases[2], stop="error: breakage cascade")
    finished("d", cases[3], mode="parallel")      # threaded kernels: other arithmetic
    head = subprocess.run(["git", "rev-parse", "HEAD"], cwd=ROOT, capture_output=True,
                          text=True).stdout.strip()
    (src / "README.md").write_text(f"The cases ran with the package at commit {head[:7]}; ")
    out = tmp_path / "out"
    rows = reuse_cases.reuse(str(spec), str(src), jobs=os.cpu_count(), out=str(out))
    assert [r["case"] for r in rows] == [cases[0]["case"]]
    assert (out / "cases" / cases[0]["case"] / "summary.csv").exists()
    assert pd.read_csv(out / "reused.csv")["source"].str.endswith("a/cases/case_000").all()
    # with one job per process on more than one core, auto runs threaded: nothing matches
    if (os.cpu_count() or 1) > 1:
        assert reuse_cases.reuse(str(spec), str(src), jobs=1, out=str(tmp_path / "o1")) == []
    (src / "README.md").write_text("The cases ran with the package at commit 0000000; ")
    assert reuse_cases.reuse(str(spec), str(src), jobs=os.cpu_count(),
                             out=str(tmp_path / "o2")) == []
    # a folder of single cases (<source>/cases/<case>, no README): each case's run.md
    # names its package; a case of another package is not copied
    queue = tmp_path / "queue"
    for case, commit in ((cases[1], head[:7]), (cases[2], "0000000")):
        finished(None, case, d=queue / "cases" / case["case"])
        (queue / "cases" / case["case"] / "run.md").write_text(
            f"Checkout commit x (package identical to {commit} — checked)")
    rows = reuse_cases.reuse(str(spec), str(queue), jobs=os.cpu_count(), out=str(tmp_path / "o3"))
    assert [(r["case"], r["package_commit"]) for r in rows] == [(cases[1]["case"], head[:7])]


def test_a_sweep_folder_whose_base_config_changed_reads_as_made_otherwise(tmp_path):
    """results/run_all.sh resumes a sweep folder only when its cases are the cases the
    sweep file resolves to now: sweep_resolved.yaml names the base config's file, so a
    changed base (another contact law in configs/fast.yaml) leaves it as it was; the
    cases' own config_resolved.yaml tell (reuse_cases.made_otherwise), kernel scheduling
    aside."""
    import yaml
    from taichi_crusher import config as cfg, sweep
    base = tmp_path / "base.yaml"
    base.write_text(yaml.safe_dump({"scene": "crusher", "feed": {"n": 5}}))
    spec = tmp_path / "sw.yaml"
    spec.write_text(yaml.safe_dump({"base": "base.yaml", "axes": {"geometry.css_mm": [12, 18]},
                                    "seeds": [1]}))
    out = tmp_path / "out"
    for c in sweep.Sweep(str(spec)).cases:
        d = out / "cases" / c["case"]
        d.mkdir(parents=True)
        data = cfg.to_dict(cfg.build(cfg.CrusherConfig, c["data"]))
        data["numerics"].update(kernel_mode="serial", threads=1)
        (d / "config_resolved.yaml").write_text(yaml.safe_dump(data))
    assert reuse_cases.made_otherwise(str(spec), str(out)) == []
    base.write_text(yaml.safe_dump({"scene": "crusher", "feed": {"n": 5},
                                    "contact": {"model": "hertz_mindlin"}}))
    assert reuse_cases.made_otherwise(str(spec), str(out)) == ["case_000", "case_001"]
    spec.write_text(yaml.safe_dump({"base": "base.yaml", "axes": {"geometry.css_mm": [12]},
                                    "seeds": [1], "set": {"contact.model": "linear"}}))
    assert reuse_cases.made_otherwise(str(spec), str(out)) == ["case_001"]   # not in the sweep


def test_the_stale_check_exits_3_only_for_a_folder_made_otherwise(tmp_path):
    """run_all.sh removes a sweep folder on --check's exit status 3 alone (a traceback
    exits 1 and must not remove a folder of finished cases)."""
    import yaml
    from taichi_crusher import config as cfg, sweep
    case = sweep.Sweep(os.path.join(ROOT, "configs", "sweeps", "css.yaml")).cases[0]
    d = tmp_path / "cases" / case["case"]
    d.mkdir(parents=True)
    data = cfg.to_dict(cfg.build(cfg.CrusherConfig, case["data"]))
    (d / "config_resolved.yaml").write_text(yaml.safe_dump(data))
    for expected in (0, reuse_cases.STALE):
        with pytest.raises(SystemExit) as done:
            reuse_cases.main(["css", "--check", "--out", str(tmp_path)])
        assert done.value.code == expected
        data["contact"]["model"] = "linear" if data["contact"]["model"] != "linear" else \
            "hertz_mindlin"
        (d / "config_resolved.yaml").write_text(yaml.safe_dump(data))
    assert reuse_cases.STALE not in (0, 1)


def test_the_sweep_base_is_the_preset_results_fidelity_chose():
    """configs/fast.yaml (the base of every batch sweep) is configs/paper.yaml with the
    settings of the preset that results/fidelity_memory/preset_choice.csv chose on the findings:
    the shipped config and the shipped evidence for it agree."""
    import pandas as pd
    accuracy = script("accuracy", ("bench", "accuracy.py"))
    choice = pd.read_csv(os.path.join(ROOT, "results", "fidelity_memory", "preset_choice.csv"))
    chosen = choice.loc[choice["chosen"].astype(bool), "preset"].tolist()
    assert len(chosen) == 1, "results/fidelity_memory chose no preset"
    assert accuracy.fast_preset_line(chosen[0]).endswith(": the chosen one.")
    assert not accuracy.fast_preset_line(None).startswith("configs/fast.yaml is none")


def test_the_split_curves_above_6_mm_are_judged_against_their_scatter():
    """Fig. 15: the curves above 6 mm nearly overlap. Two seeds per split; a gap at
    13.2 mm beyond the seed ranges is 'not reproduced', one inside them 'reproduced'."""
    import pandas as pd

    def psd(gap):
        rows = []
        for split, shift in (("triple", 0.0), ("equal", gap)):
            for seed, jitter in ((1, 0.0), (2, 1.0)):
                for sieve, base in ((5.6, 0.3), (13.2, 20.0), (16.0, 47.0)):
                    p = 0.0 if split == "equal" and sieve < 6 else base - shift * (sieve == 13.2)
                    rows.append({"case": f"{split}{seed}", "breakage.split": split,
                                 "sieve_mm": sieve, "product_passing_pct": p + jitter})
        return pd.DataFrame(rows)

    far, gap = compare.split_shape_lines(psd(18.0))
    assert "at most 18.00 % passing, at 13.2 mm (scatter 2.00)" in far[0]
    assert "**not reproduced" in far[0]
    assert gap[:3] == pytest.approx((18.0, 13.2, 2.0))
    assert "**reproduced" in compare.split_shape_lines(psd(1.5))[0][0]
    assert "% passing 5.6 mm: triple 0.80, equal 0.50" in far[1]


def test_choke_report_compares_with_the_batch_sweep_at_the_common_speeds():
    import pandas as pd
    choke = choke_summary([10.0, 14.0, 12.0, 9.0], [20.0, 19.0, 18.0, 17.0])
    # batch seeds at 250 and 350 rpm (150 and 450 are choke-only), +-0.5 around 7 and 8 t/h
    batch = pd.DataFrame([{"motion.speed_rpm": v, "throughput_t_h": t + d, "P80_mm": p + d}
                          for v, t, p in ((250, 7.0, 21.0), (350, 8.0, 20.5)) for d in (-0.5, 0.5)])
    first, second = choke_report.batch_comparison(batch, choke)
    # batch: +1 against ranges 1 + 1; choke: 12 - 14 = -2 against 0.4 + 0.4
    assert "From 250 to 350 rpm" in first
    assert "batch throughput moves by +1 (within its seed scatter 2) t/h" in first
    assert "capacity by -2 (beyond its seed scatter 0.8) t/h" in first
    assert "1.50-2.00x the batch throughput" in first      # 14 / 7 and 12 / 8
    assert "batch -0.5 (within its seed scatter 2) mm, choke-fed -1 (beyond" in second
    assert "P80 is -2.50 to -2.00 mm from the batch's" in second
    alone = batch[batch["motion.speed_rpm"] == 250]
    assert "fewer than two speeds" in choke_report.batch_comparison(alone, choke)[0]
    # the CSS sweep is held against results/css the same way, in its own unit
    css = {"motion.speed_rpm": "geometry.css_mm"}
    first, _ = choke_report.batch_comparison(batch.rename(columns=css), choke.rename(columns=css),
                                             *choke_report.BATCH["css"])
    assert "From 250 to 350 mm CSS (the CSS settings both ran)" in first
    assert "capacity by -2 (beyond its seed scatter 0.8) t/h" in first


def test_choke_law_check_flags_a_linear_run_outside_the_preset_scatter():
    """choke_linear.yaml's one linear run per speed against the preset's (Hertz-Mindlin)
    seeds: agreement within the seeds' span widened by its width, the unsteady run left
    out, and the trend's sign from the lowest to the highest speed under both laws."""
    import pandas as pd
    preset = choke_summary([10.0, 14.0, 12.0, 9.0], [20.0, 19.0, 18.0, 17.0])
    runs = pd.DataFrame([
        {"motion.speed_rpm": 150, "seed": 1, "stop_reason": "steady state measured",
         **{stat: 1.0 for stat in choke_report.STATS}, "capacity_t_h": 10.5, "P80_mm": 20.0},
        {"motion.speed_rpm": 450, "seed": 1, "stop_reason": "steady state measured",
         **{stat: 1.0 for stat in choke_report.STATS}, "capacity_t_h": 9.0, "P80_mm": 21.0},
        {"motion.speed_rpm": 250, "seed": 1, "stop_reason": "time limit",
         **{stat: 1.0 for stat in choke_report.STATS}, "capacity_t_h": 99.0, "P80_mm": 99.0}])
    table, lines = choke_report.law_check(runs, preset)
    assert table["motion.speed_rpm"].tolist() == [150, 450]     # the unsteady run is left out
    # 150 rpm: preset seeds 9.8-10.2 t/h, span 0.4 -> agree within [9.4, 10.6]
    assert table["capacity_t_h_agrees"].tolist() == [True, True]
    assert table["capacity_t_h_run"].tolist() == [10.5, 9.0]
    # 450 rpm: preset P80 16.8-17.2 -> 21 lies outside [16.4, 17.6]
    assert table["P80_mm_agrees"].tolist() == [True, False]
    assert lines[0].startswith("- 150: capacity (t/h) 10.5 against 10 [9.8, 10.2]")
    assert "(DIFFERS)" in lines[1] and "(DIFFERS)" not in lines[0]
    # preset ranges 0.4 at both speeds: combined scatter 2 x 0.8 = 1.6 >= |-1.5 - -1|
    assert any(ln.startswith("- capacity (t/h) from 150 to 450: -1.5 under the linear law, "
                             "-1 under Hertz-Mindlin: same sign, sizes within the combined "
                             "scatter 1.6") for ln in lines)
    assert any(ln.startswith("- P80 (mm) from 150 to 450: +1") and "OPPOSITE SIGN" in ln
               and "apart by more than the combined scatter 1.6" in ln for ln in lines)
    one, text = choke_report.law_check(runs.iloc[2:], preset)
    assert one.empty and text == ["(no steady run at a setting the preset's sweep measured)"]


def test_freeze_text_counts_the_cascades_it_reports():
    import pandas as pd
    t = pd.DataFrame([
        dict(set="paper_freeze_m_lo", seed=1, outcome="cascade", mantle_s=0.131, events=6842,
             stop_after_first_unrelaxed_s=0.0),
        dict(set="paper_freeze_m_lo", seed=2, outcome="cascade", mantle_s=0.402, events=5210,
             stop_after_first_unrelaxed_s=0.0012),
        dict(set="paper_freeze_b_hi", seed=1, outcome="finished", mantle_s=1.1, events=300,
             stop_after_first_unrelaxed_s=np.nan)])
    text = fidelity.freeze_text(t)
    assert text.startswith("2 of 3 cases stopped in a breakage cascade, more than "
                           "breakage.max_events = 5000 events (")
    assert "(0 during settling in the feed bin, 2 0.131-0.402 s after the mantle started)" \
        in text and "5210-6842 events" in text
    t.loc[0, "mantle_s"] = 0.0                   # this one never left the feed bin
    t.loc[1, "stop_after_first_unrelaxed_s"] = 0.0
    assert "each in the same instant as its first freeze" in fidelity.freeze_text(t)
    assert "(1 during settling in the feed bin, 1 0.402-0.402 s after" in fidelity.freeze_text(t)
    assert "each within 0.0012 s of simulated time after its first freeze that did not " \
        "relax" in text
    assert text.endswith("; 1 finished (paper_freeze_b_hi).")
    assert fidelity.freeze_text(pd.DataFrame()) == "not run"


def test_freeze_note_says_when_no_freeze_run_made_a_product(tmp_path):
    import pandas as pd
    path = tmp_path / "freeze_cases.csv"
    assert compare.freeze_note(str(path)) is None
    rows = [dict(set="paper_freeze_m_lo", seed=1, outcome="cascade", mantle_s=0.13,
                 median_left_over_parents_jammed=80.0),
            dict(set="paper_freeze_b_hi", seed=1, outcome="cascade", mantle_s=0.41,
                 median_left_over_parents_jammed=4300.0)]
    pd.DataFrame(rows).to_csv(path, index=False)
    text = compare.freeze_note(str(path))
    assert "2 of 2 cases (2 settings) ended in a breakage cascade, 0 while settling in the " \
        "feed bin and the others by 0.41 s after the mantle started" in text
    assert "holding 80-4.3e+03 times the strain energy" in text
    assert "no freeze run made a product" in text
    rows[1]["outcome"] = "finished"
    pd.DataFrame(rows).to_csv(path, index=False)
    assert "no freeze run made a product" not in compare.freeze_note(str(path))


def test_choke_strain_power_share_counts_the_window_events_only(tmp_path):
    import pandas as pd
    pd.DataFrame([dict(window_start_s=1.0, window_end_s=3.0, mantle_power_kw=0.01)]).to_csv(
        tmp_path / "summary.csv", index=False)
    pd.DataFrame(dict(time_s=[0.5, 1.5, 2.5, 3.5], parent_strain_j=[100.0, 4.0, 6.0, 100.0])
                 ).to_csv(tmp_path / "events.csv", index=False)
    # 10 J in the 2 s window = 5 W of the mantle's 10 W
    assert choke_report.strain_power_share(str(tmp_path)) == pytest.approx(0.5)
    pd.DataFrame([dict(window_start_s=np.nan, window_end_s=np.nan, mantle_power_kw=np.nan)]
                 ).to_csv(tmp_path / "summary.csv", index=False)
    assert np.isnan(choke_report.strain_power_share(str(tmp_path)))


def test_a_paper_setting_left_out_for_its_cost_is_reported_from_its_logged_run(tmp_path,
                                                                               monkeypatch):
    """compare.weak_rock_note reads bench/results/weak_rock_case_000.csv (bench/weak_rock.py):
    the last row's CPU, simulated time, balls and events, and the fall of the time step
    from the first row; nothing when the log is absent."""
    import pandas as pd
    monkeypatch.setattr(compare, "HERE", str(tmp_path / "results"))
    summary = pd.DataFrame({"simulated_time_s": [1.4, 1.6]})
    assert compare.weak_rock_note(summary) == ""
    (tmp_path / "bench" / "results").mkdir(parents=True)
    pd.DataFrame([dict(cpu_s=5.0, sim_time_s=0.02, dt_s=6e-7, balls=200, breakage_events=0,
                       phase="settling on wall 2"),
                  dict(cpu_s=1400.0, sim_time_s=0.14, dt_s=3e-8, balls=4066,
                       breakage_events=1933, phase="settling on wall 2")]).to_csv(
        tmp_path / "bench" / "results" / "weak_rock_case_000.csv", index=False)
    text = compare.weak_rock_note(summary)
    assert "after 1400 s of CPU simulated 0.140 s" in text
    assert "the 200 fed balls had become 4066 after 1933 breakage events" in text
    assert "fallen 20x" in text and "simulated 1.40-1.60 s each" in text


def test_the_contact_law_readme_names_each_case_left_out_of_its_statistics():
    """bench/contact_law.py's statistics take the cases whose feed all exited; a case that
    stopped otherwise (a chamber choked on one fragment) is named in the README with what
    it retained, not dropped in silence."""
    import pandas as pd
    contact_law = script("contact_law", ("bench", "contact_law.py"))
    cases = pd.DataFrame([
        dict(case="case_000", model="linear", seed=1, stop_reason="all feed exited",
             retained_mass_kg=0.0, feed_mass_kg=2.86),
        dict(case="case_001", model="hertz_mindlin", seed=3, stop_reason="choked chamber",
             retained_mass_kg=0.0017, feed_mass_kg=2.86)])
    line = contact_law.left_out(cases, "model")
    assert "case_001 (model hertz_mindlin, seed 3): choked chamber, 1.7 g of 2.86 kg" in line
    assert "case_000" not in line
    assert contact_law.left_out(cases.iloc[:1], "model").startswith("Every case ended")


def test_the_relaxation_readme_gives_the_command_that_makes_its_cases(tmp_path):
    """bench/relaxation.py's README names the methods it ran when they are not all of
    them (a rerun of its command must not add the freeze to a Hertz-Mindlin folder)."""
    import argparse
    import pandas as pd
    relaxation = script("relaxation", ("bench", "relaxation.py"))
    empty = pd.DataFrame()
    energy = pd.DataFrame(columns=["method", "injected_j", "parent_strain_at_failure_j",
                                   "ratio"])
    for methods, flag in ((["memory", "expand"], " --methods memory expand"),
                          (list(relaxation.METHODS), "")):
        args = argparse.Namespace(out=str(tmp_path), seeds=[1, 2, 3], jobs=2,
                                  set=["contact.model=hertz_mindlin"], methods=methods, note="")
        relaxation.write_readme(args, {"contact.model": "hertz_mindlin"},
                                pd.DataFrame(columns=["method", "seeds", "failed",
                                                      "cpu_s_per_case"]),
                                empty, energy, empty, 1.0)
        text = (tmp_path / "README.md").read_text()
        assert f"--set contact.model=hertz_mindlin{flag}` at commit" in text


def test_a_folder_stands_through_package_changes_recorded_as_output_identical(tmp_path):
    """results/compare.py's staleness(): a folder made at commit A is stale once
    taichi_crusher/ changes after A, unless every commit that changed it since is in
    results/output_identical.csv with its evidence; one unrecorded change makes it stale."""
    import subprocess

    def git(*args):
        return subprocess.run(["git", "-c", "user.name=t", "-c", "user.email=t@t", *args],
                              cwd=tmp_path, check=True, capture_output=True,
                              text=True).stdout.strip()

    def commit(path, text):
        (tmp_path / path).parent.mkdir(parents=True, exist_ok=True)
        (tmp_path / path).write_text(text)
        git("add", "-A")
        git("commit", "-q", "-m", path)
        return git("rev-parse", "HEAD")

    results = tmp_path / "results"
    git("init", "-q")
    made = commit("taichi_crusher/engine.py", "x = 1\n")
    commit("results/sweep/README.md", f"Made at commit `{made[:7]}`.\n")
    assert compare.staleness("sweep", str(results)) == ""
    commit("results/other.txt", "results only\n")                  # no package change
    assert compare.staleness("sweep", str(results)) == ""
    faster = commit("taichi_crusher/engine.py", "x = 1  # faster\n")
    assert compare.staleness("sweep", str(results)).startswith("**Stale:**")
    commit(f"results/{compare.OUTPUT_IDENTICAL}",
           f"commit,change,evidence\n{faster[:10]},faster,cases rerun byte-identical\n")
    assert compare.output_identical(str(results)) == [faster[:10]]
    assert compare.staleness("sweep", str(results)) == ""
    commit("taichi_crusher/engine.py", "x = 2\n")                   # a change of output
    assert compare.staleness("sweep", str(results)).startswith("**Stale:**")
    (results / compare.OUTPUT_IDENTICAL).write_text(f"commit,change\n{faster},faster\n")
    with pytest.raises(ValueError, match="missing column.*evidence"):
        compare.output_identical(str(results))
    (results / compare.OUTPUT_IDENTICAL).write_text(f"commit,change,evidence\n{faster},x,\n")
    with pytest.raises(ValueError, match="no evidence"):
        compare.output_identical(str(results))
    assert compare.staleness("none", str(results)).startswith("**Stale?**")


step_ab = script("step_ab", ("bench", "step_ab.py"))


def test_step_ab_summary_takes_each_packages_fastest_round_and_compares_states():
    def row(rnd, name, n, ns, digest):
        return dict(round=rnd, package=name, commit="abc", env="", N=n, model="linear",
                    ns_per_ball_step=ns, steps=100, digest=digest)
    rows = [row(1, "main", 2000, 100.0, "d0"), row(1, "fast", 2000, 60.0, "d0"),
            row(2, "main", 2000, 80.0, "d0"), row(2, "fast", 2000, 64.0, "d1"),
            row(1, "main", 20, 10.0, "e0"), row(1, "fast", 20, 20.0, "e0")]
    best = step_ab.summarise(rows, ["main", "fast"])
    assert [(b["N"], b["package"]) for b in best] == [(20, "main"), (20, "fast"),
                                                    (2000, "main"), (2000, "fast")]
    by = {(b["N"], b["package"]): b for b in best}
    assert by[2000, "main"]["best_ns_per_ball_step"] == 80.0      # its fastest round
    assert by[2000, "fast"]["speedup_vs_first"] == round(80.0 / 60.0, 3)
    assert by[2000, "fast"]["same_state_as_first"] is False        # round 2 parted
    assert by[20, "fast"]["speedup_vs_first"] == 0.5
    assert by[20, "fast"]["same_state_as_first"] is True
    assert by[2000, "fast"]["rounds_ns"] == "60.0 64.0"


def test_step_ab_package_spec_names_a_checkout_and_its_switches(tmp_path):
    (tmp_path / "taichi_crusher").mkdir()
    name, path, env = step_ab.package(f"lanes={tmp_path}:TC_LANES=4,X=1")
    assert (name, path, env) == ("lanes", str(tmp_path), {"TC_LANES": "4", "X": "1"})
    with pytest.raises(Exception, match="holds no taichi_crusher"):
        step_ab.package(f"x={tmp_path / 'nowhere'}")
    with pytest.raises(Exception, match="NAME=DIR"):
        step_ab.package("justaname")


def test_made_at_reads_the_commit_a_results_readme_names_even_across_a_line_break(tmp_path):
    def readme(name, text):
        (tmp_path / name).mkdir()
        (tmp_path / name / "README.md").write_text(text)
    readme("one", "Made by `x` with the package at commit `dfdd0ba` on a VM.\n")
    readme("wrapped", "Made by `x` with the package at commit\ndfdd0ba on AMD EPYC.\n")
    readme("colon", "Commit: 03a3dd5a\n")
    readme("none", "A table with no commit named.\n")
    assert compare.made_at("one", str(tmp_path)) == "dfdd0ba"
    assert compare.made_at("wrapped", str(tmp_path)) == "dfdd0ba"
    assert compare.made_at("colon", str(tmp_path)) == "03a3dd5a"
    assert compare.made_at("none", str(tmp_path)) is None
    assert compare.made_at("absent", str(tmp_path)) is None
