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
