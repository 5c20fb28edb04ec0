"""The package's shape (docs/engine.md, "Layout"): the engine is a package of
small components, the step is written once, and scenes reach the engine only
through Simulation."""
import pathlib
import re

PKG = pathlib.Path(__file__).resolve().parent.parent / "taichi_crusher"


def test_engine_components_are_small():
    sizes = {p.name: len(p.read_text().splitlines()) for p in (PKG / "engine").glob("*.py")}
    assert {"core.py", "grid.py", "forces.py", "step.py", "drivers.py"} <= set(sizes)
    assert max(sizes.values()) <= 400, sizes


def test_the_step_order_is_written_once():
    """Every driver runs Step.step_phases; no other module composes a step."""
    calls = {p.name: len(re.findall(r"\.step_phases\(", p.read_text()))
             for p in (PKG / "engine").glob("*.py")}
    assert calls.pop("drivers.py") == 3 and not any(calls.values()), calls


def test_scenes_reach_the_engine_only_through_simulation():
    offenders = []
    for path in PKG.glob("*.py"):
        if path.name == "simulation.py":
            continue
        for no, line in enumerate(path.read_text().splitlines(), 1):
            if re.search(r"\bsim\.engine\b|\bsim\._[a-z]", line):
                offenders.append(f"{path.name}:{no}: {line.strip()}")
    assert not offenders, "\n".join(offenders)
