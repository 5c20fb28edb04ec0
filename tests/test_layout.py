"""The package's shape (docs/engine.md, "Layout"): the engine is a package of
small components, the step is written once, scenes reach the engine only
through Simulation, no module imports one that imports it back, and modules
stay short."""
import ast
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


def import_graph():
    """module -> the package modules it imports, at any level of the file (function-level
    imports included). Importing a.b.c runs a/__init__ and a/b/__init__ too, so it counts
    as importing those packages, except the ones the importer itself lies in (Python has
    them half-initialised already)."""
    modules = {}
    for path in PKG.rglob("*.py"):
        parts = path.with_suffix("").relative_to(PKG.parent).parts
        modules[".".join(parts[:-1] if parts[-1] == "__init__" else parts)] = path
    graph = {}
    for name, path in modules.items():
        package = name if path.name == "__init__.py" else name.rpartition(".")[0]
        targets = set()
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.Import):
                targets.update(a.name for a in node.names)
            elif isinstance(node, ast.ImportFrom):
                base = node.module or ""
                if node.level:
                    up = package.split(".")[:len(package.split(".")) - node.level + 1]
                    base = ".".join(up + ([node.module] if node.module else []))
                targets.add(base)
                targets.update(f"{base}.{a.name}" for a in node.names)
        own = {".".join(name.split(".")[:k]) for k in range(1, name.count(".") + 1)}
        edges = set()
        for t in targets:
            parts = t.split(".")
            for k in range(1, len(parts) + 1):
                m = ".".join(parts[:k])
                if m in modules and m not in own and m != name:
                    edges.add(m)
        graph[name] = edges
    return graph


def cycles(graph):
    """The strongly connected components of more than one module (Tarjan)."""
    index, low, stack, found = {}, {}, [], []

    def visit(v):
        index[v] = low[v] = len(index)
        stack.append(v)
        for w in graph[v]:
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                found.append(sorted(comp))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    return found


def test_the_cycle_finder_finds_a_cycle():
    assert cycles({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}) == [["a", "b", "c"]]
    assert cycles({"a": {"b"}, "b": set()}) == []


def test_no_module_imports_one_that_imports_it_back():
    graph = import_graph()
    assert "taichi_crusher.engine" in graph["taichi_crusher.breakage"]     # a.b.c runs a.b
    assert cycles(graph) == []


#: modules allowed past the limit (none today: simulation.py came under it when the
#: engine's fields became Model / State / Scratch, issue 31 item 5)
OVER_THE_LIMIT = {}


def test_modules_stay_under_500_lines():
    long = {}
    for path in PKG.rglob("*.py"):
        name = str(path.relative_to(PKG))
        size = len(path.read_text().splitlines())
        if size > OVER_THE_LIMIT.get(name, 500):
            long[name] = size
    assert not long, f"modules over the limit (lines): {long}"
