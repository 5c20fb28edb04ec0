"""The paper's findings, listed once: what each of its six sweeps varies, the two extreme
settings compared (first -> second), what the paper reports, the sign it gives each
statistic's change, and the statements its 5-seed sweep is checked on; with the rule
that judges an effect against the scatter of replicate seeds. bench/fidelity.py,
results/compare.py and their READMEs read them from here.

An effect is the change of a statistic's mean over seeds from one setting to another;
its scatter is the sum of the two settings' seed ranges (highest - lowest). It counts
only beyond that scatter.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Finding:
    name: str
    title: str           #: the sweep's section heading (figure of the paper)
    key: str             #: the dotted config key the sweep varies
    first: object        #: extreme settings, compared first -> second
    second: object
    paper: str           #: what the paper reports, in a few words
    signs: tuple         #: (statistic, sign of its change first -> second; 0: no effect)
    sweep: str           #: configs/sweeps/<sweep>.yaml, results/<sweep>/
    checks: tuple        #: the sweep's statements: (text, statistic, a, b, sign of a -> b)


FINDINGS = {f.name: f for f in (
    Finding("css", "CSS (Fig. 13): smaller CSS, finer product", "geometry.css_mm", 12, 18,
            "larger CSS, coarser product, fewer events",
            (("P50_mm", +1), ("P80_mm", +1), ("events", -1)), "css",
            (("P50 rises from CSS 12 to 18", "P50_mm", 12, 18, +1),
             ("P80 rises from CSS 12 to 18", "P80_mm", 12, 18, +1),
             ("less breakage at CSS 18", "breakage_events", 12, 18, -1))),
    Finding("speed", "Eccentric speed (Fig. 14): faster, finer product", "motion.speed_rpm",
            200, 350, "faster, finer product",
            (("P50_mm", -1), ("P80_mm", -1), ("events", +1)), "speed",
            (("P50 falls from 200 to 350 rpm", "P50_mm", 200, 350, -1),
             ("P80 falls from 200 to 350 rpm", "P80_mm", 200, 350, -1),
             ("more breakage at 350 rpm", "breakage_events", 200, 350, +1))),
    Finding("split", "Split (Fig. 15): equal split, far fewer fines", "breakage.split",
            "triple", "equal", "equal split, coarser (no fines)",
            (("passing_8mm", -1), ("passing_finest", -1)), "split",
            (("fewer fines (passing 8 mm) with the equal split", "passing_8mm", "triple",
              "equal", -1),)),
    # sigma0's extremes from 10 MPa, not the sweep's 0.8: at the paper's fidelity one seed
    # at 0.8 MPa ran 87 CPU-minutes without finishing (session of 2026-12-15), more than a
    # whole finding costs; 0.8 MPa stays in the 5-seed sweep (configs/sweeps/sigma0.yaml)
    Finding("sigma0", "sigma0 (Fig. 17): 10 and 20 MPa close; 0.8 finer; 80 coarser",
            "breakage.sigma0_ref_mpa", 10, 80, "stronger rock, coarser, fewer events",
            (("P50_mm", +1), ("P80_mm", +1), ("events", -1)), "sigma0",
            (("0.8 MPa finer than 10 MPa", "P50_mm", 10.0, 0.8, -1),
             ("80 MPa coarser than 20 MPa", "P50_mm", 20.0, 80.0, +1),
             ("10 and 20 MPa nearly overlap", "P50_mm", 10.0, 20.0, 0))),
    Finding("b", "Size exponent b (Fig. 19): larger |b|, less breakage",
            "breakage.size_exponent_b", -0.5, -1.7, "larger |b|, less breakage (Fig. 19)",
            (("P50_mm", +1), ("P80_mm", +1), ("events", -1)), "size_exponent",
            (("fewer events at b = -1.7 than at -0.5", "breakage_events", -0.5, -1.7, -1),
             ("coarser product at b = -1.7", "P50_mm", -0.5, -1.7, +1))),
    Finding("m", "Weibull modulus m (Fig. 20): barely matters", "breakage.weibull_modulus",
            2.65, 5.0, "larger m, (weakly) less breakage",
            (("P50_mm", 0), ("P80_mm", 0), ("events", 0)), "weibull_modulus",
            (("m barely matters: P50 from m = 2.65 to 5", "P50_mm", 2.65, 5.0, 0),
             ("m barely matters: P80 from m = 2.65 to 5", "P80_mm", 2.65, 5.0, 0))),
)}

#: the strength parameters in the paper's order of influence ('size effect factor b has
#: the greatest influence to the product size distribution and Weibull modulus m has the
#: least')
RANKING = ("b", "sigma0", "m")
STRENGTH = ("sigma0", "b", "m")


def verdict(diff, noise, sign):
    """An effect diff against its scatter noise: sign +1 / -1 the paper's direction, 0
    the paper finds no (or little) effect."""
    if np.isnan(diff):
        return "no data: every run of one of the two settings failed"
    if np.isnan(noise):
        return "not judged: one setting has a single seed (its scatter is unknown)"
    if sign == 0:
        return ("reproduced: no effect larger than the seed scatter" if abs(diff) <= noise
                else "not reproduced: an effect larger than the seed scatter")
    there = np.sign(diff) == sign
    return ("reproduced" if there and abs(diff) > noise else
            "same direction, within the seed scatter" if there else "not reproduced")


def rank_verdict(effects, stat):
    """Does |effect| fall in the paper's order (RANKING) for one statistic, each step
    beyond the sum of the two scatters? effects: {name: {stat: (|effect|, scatter)}}.
    Returns (order found, verdict)."""
    if any(n not in effects or np.isnan(effects[n][stat][0]) for n in RANKING):
        return "", "no data"
    size = {n: effects[n][stat][0] for n in RANKING}
    found = " > ".join(sorted(RANKING, key=lambda n: -size[n]))
    if any(np.isnan(effects[n][stat][1]) for n in RANKING):
        return found, "not judged: a setting with a single seed (scatter unknown)"
    steps = list(zip(RANKING[:-1], RANKING[1:]))
    right = all(size[hi] > size[lo] for hi, lo in steps)
    clear = all(size[hi] - size[lo] > effects[hi][stat][1] + effects[lo][stat][1]
                for hi, lo in steps)
    if right and clear:
        return found, "reproduced"
    if right:
        return found, "same order, within the seed scatter"
    return found, "not reproduced"


def ranking(effects, stats):
    """The ranking of one effects table (a row per finding: the effect of each statistic
    and its ``<stat>_scatter``) that has all three strength findings: per statistic,
    dict(statistic, sizes {name: (|effect|, scatter)} in RANKING's order, order_found,
    verdict); [] when a strength finding is missing."""
    g = effects.set_index("finding")
    if not set(RANKING) <= set(g.index):
        return []
    rows = []
    for stat in stats:
        sizes = {n: (abs(g.loc[n, stat]), g.loc[n, f"{stat}_scatter"]) for n in RANKING}
        found, text = rank_verdict({n: {stat: v} for n, v in sizes.items()}, stat)
        rows.append(dict(statistic=stat, sizes=sizes, order_found=found, verdict=text))
    return rows


def sized(value):
    """'|effect| (scatter)' of a ranking's sizes entry, as the tables print it."""
    return f"{value[0]:.2f} ({value[1]:.2f})"
