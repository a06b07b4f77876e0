"""The package's module-level imports form no circle (layers import downward only)."""
from __future__ import annotations

import ast
from pathlib import Path

import vibrocontact

PACKAGE = Path(vibrocontact.__file__).resolve().parent


def module_name(path: Path) -> str:
    parts = path.relative_to(PACKAGE.parent).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def top_level_imports(path: Path) -> set[str]:
    """Package modules imported at module level (not inside functions) by ``path``."""
    name = module_name(path)
    package = name if path.name == "__init__.py" else name.rsplit(".", 1)[0]
    found = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")
                base = base[: len(base) - node.level + 1]
                target = ".".join(base + ([node.module] if node.module else []))
            else:
                target = node.module or ""
            if target.split(".")[0] != "vibrocontact":
                continue
            for alias in node.names:  # "from . import x" may name a submodule
                sub = PACKAGE.parent / Path(*f"{target}.{alias.name}".split("."))
                if sub.with_suffix(".py").exists() or (sub / "__init__.py").exists():
                    found.add(f"{target}.{alias.name}")
                else:
                    found.add(target)
        elif isinstance(node, ast.Import):
            found |= {a.name for a in node.names if a.name.split(".")[0] == "vibrocontact"}
    return found - {name}


def import_graph() -> dict[str, set[str]]:
    modules = {module_name(p): p for p in PACKAGE.rglob("*.py")}
    return {m: {t for t in top_level_imports(p) if t in modules} for m, p in modules.items()}


def find_cycle(graph):
    state, stack = {}, []

    def visit(node):
        state[node] = "open"
        stack.append(node)
        for nxt in sorted(graph[node]):
            if state.get(nxt) == "open":
                return stack[stack.index(nxt):] + [nxt]
            if nxt not in state and (cycle := visit(nxt)):
                return cycle
        state[node] = "done"
        stack.pop()
        return None

    for node in sorted(graph):
        if node not in state and (cycle := visit(node)):
            return cycle
    return None


def test_the_module_level_import_graph_has_no_circle():
    graph = import_graph()
    assert len(graph) > 20  # the walk found the package
    assert find_cycle(graph) is None, " -> ".join(find_cycle(graph))


def test_the_cycle_finder_finds_a_planted_circle():
    graph = {"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": set()}
    assert find_cycle(graph) == ["a", "b", "c", "a"]
    assert find_cycle({"a": {"b"}, "b": set()}) is None


def test_the_core_does_not_import_the_layers_above_it():
    graph = import_graph()
    above = ("vibrocontact.studies", "vibrocontact.scenes", "vibrocontact.display",
             "vibrocontact.verdicts", "vibrocontact.work_precision", "vibrocontact.sweep")
    for core in ("vibrocontact.energy", "vibrocontact._kernel", "vibrocontact.contact_lcp",
                 "vibrocontact.model", "vibrocontact.problem", "vibrocontact.integrate"):
        assert not {t for t in graph[core] if t.startswith(above)}, core


def test_scenes_import_no_display_code_and_run_no_progress_bar_of_their_own():
    """The scenes are pure model builders and runs: no display module, no tqdm, and no look at
    the book-build switch (the studies layer decides when a bar shows)."""
    for name in ("ukp.py", "vibromotor.py"):
        path = PACKAGE / "scenes" / name
        text = path.read_text()
        assert not {"vibrocontact.display", "vibrocontact._paths"} & top_level_imports(path)
        for word in ("tqdm", "building_book", "from ..display", "from .. import display"):
            assert word not in text, f"scenes/{name} mentions {word!r}"


#: The package's layers, bottom first, and the one rule each obeys. A module imports only
#: from its own layer and the layers below it (lazy imports and ``importlib.import_module``
#: included), and no module uses a third-party library that its layer forbids. The README's
#: architecture picture shows the same list; a new module must be placed here.
LAYERS = {
    "figures": ("draw given arrays; import nothing of the package",
                {"plotting", "scenes.live_canvas"}),
    "core": ("numerics of one step and of the physics; no plotting, no bars, no widgets",
             {"_paths", "contact_laws", "contact_states", "contact_lcp", "_kernel", "model",
              "problem", "result", "energy", "newmark", "exact", "fe", "geometry",
              "transducer", "eddy", "friction_laws", "derived", "reference", "siconos_peer",
              "loop_parts", "linalg", "records", "events"}),
    "methods": ("the one driver of a run, and each family's set-up and compiled loop",
                {"driver", "methods", "methods.arctan", "methods.constraint",
                 "methods.moreau_jean", "methods.penalty"}),
    "entry": ("integrate(), the one entry point (and what warms and keeps its cache)",
              {"", "integrate", "warmup", "_numba_cache"}),
    "sweeps": ("cached parameter sweeps; the one place that decides whether a bar shows",
               {"sweep"}),
    "scenes": ("build a model and run it; no drawing, no bars, no look at the build switch",
               {"scenes", "scenes.ukp", "scenes.vibromotor", "scenes.frame_landing",
                "test_problems", "verification"}),
    "studies": ("loops over runs that the chapters show; figures, no widgets",
                {"studies", "studies.friction_law_steps", "studies.gn22_claims",
                 "studies.multi_contact_runs", "studies.paper_step", "studies.speed_timing",
                 "studies.big_models", "studies.stability_maps", "studies.ukp_breakdown",
                 "studies.ukp_runs", "studies.verification_runs", "studies.vibromotor_runs",
                 "work_precision", "multi_contact", "verdicts"}),
    "book helpers": ("widgets, animations and the scenes' figures, for the chapters",
                     {"display", "schematics", "scenes.ukp_plots", "scenes.vibromotor_plots"}),
}
#: Third-party libraries of display and progress, and the lowest layer that may use each.
LIBRARY_FLOOR = {"matplotlib": "figures", "tqdm": "sweeps", "ipywidgets": "book helpers",
                 "IPython": "book helpers"}


def _layer_of() -> dict[str, int]:
    rank = {}
    for level, (_, modules) in enumerate(LAYERS.values()):
        for m in modules:
            full = f"vibrocontact.{m}" if m else "vibrocontact"
            assert full not in rank, f"{full} is in two layers"
            rank[full] = level
    return rank


def _imports_by_name(path: Path) -> set[str]:
    """Modules named in ``importlib.import_module("vibrocontact...")`` calls of ``path``."""
    found = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if (isinstance(node, ast.Call) and getattr(node.func, "attr", None) == "import_module"
                and node.args and isinstance(node.args[0], ast.Constant)
                and str(node.args[0].value).startswith("vibrocontact")):
            found.add(node.args[0].value)
    return found


def _libraries(path: Path) -> set[str]:
    found = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            found |= {a.name.split(".")[0] for a in node.names}
        elif isinstance(node, ast.ImportFrom) and not node.level and node.module:
            found.add(node.module.split(".")[0])
    return found


def test_every_module_imports_only_from_its_layer_and_below():
    rank = _layer_of()
    names = list(LAYERS)
    modules = {module_name(p): p for p in PACKAGE.rglob("*.py")}
    assert set(modules) == set(rank), ("modules not placed in a layer (or placed but gone): "
                                       f"{sorted(set(modules) ^ set(rank))}")
    upward = []
    for m, path in modules.items():
        targets = {t for t in top_level_imports(path) | _imports_by_name(path) if t in modules}
        upward += [f"{m} ({names[rank[m]]}) imports {t} ({names[rank[t]]})"
                   for t in sorted(targets) if rank[t] > rank[m]]
        for library, floor in LIBRARY_FLOOR.items():
            if library in _libraries(path) and rank[m] < names.index(floor):
                upward.append(f"{m} ({names[rank[m]]}) uses {library} (from {floor} up)")
    assert not upward, "\n".join(upward)


def test_the_layer_check_finds_a_planted_upward_import(tmp_path):
    planted = tmp_path / "probe.py"
    planted.write_text("import importlib\nX = importlib.import_module('vibrocontact.display')\n"
                       "def f():\n    import matplotlib.pyplot\n")
    assert _imports_by_name(planted) == {"vibrocontact.display"}
    assert "matplotlib" in _libraries(planted)


#: The longest a function of the package may be (lines, docstring included).
LONGEST_FUNCTION = 200


def test_no_function_of_the_package_is_longer_than_the_limit():
    long = []
    for path in PACKAGE.rglob("*.py"):
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
                length = node.end_lineno - node.lineno + 1
                if length > LONGEST_FUNCTION:
                    long.append(f"{path.relative_to(PACKAGE)}:{node.lineno} {node.name} "
                                f"({length} lines)")
    assert not long, "\n".join(long)
