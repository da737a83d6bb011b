"""The package's import graph: no cycles, and each layer imports only the layers below it.

The layers (docs/architecture.md), lowest first: ``core`` (nothing but itself), the scenes
``chain`` (core) and ``packing`` (core; chain for the reference solver of a strip, which is a
chain of rows), ``figures`` (core, the scenes), ``paper2013`` (core, chain, figures), then the
commands ``demo`` and ``cli``. Every
``import`` of a granwave module counts, at module level or inside a function.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

import granwave

PACKAGE = next(Path(p) for p in granwave.__path__ if (Path(p) / "core").is_dir()
               and (Path(p) / "cli.py").is_file())
ALLOWED = {
    "core": {"core"},
    "chain": {"core", "chain"},
    "packing": {"core", "chain", "packing"},
    "figures": {"core", "chain", "packing", "figures"},
    "paper2013": {"core", "chain", "figures", "paper2013"},
    "cli": {"core", "chain", "packing", "figures", "paper2013", "cli", "demo"},
    "demo": {"core", "chain", "packing", "figures", "demo"},
}


def modules() -> dict[str, Path]:
    """Every module of the package's source, by dotted name."""
    out = {}
    for path in PACKAGE.rglob("*.py"):
        parts = list(path.relative_to(PACKAGE.parent).with_suffix("").parts)
        if parts[-1] == "__init__":
            parts.pop()
        out[".".join(parts)] = path
    return out


def imports(path: Path, known: set[str]) -> set[str]:
    """The granwave modules a file imports (``from a import b`` counts ``a.b`` if a module)."""
    found: set[str] = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            found |= {a.name for a in node.names if a.name.split(".")[0] == "granwave"}
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            if node.module.split(".")[0] != "granwave":
                continue
            for a in node.names:
                sub = f"{node.module}.{a.name}"
                found.add(sub if sub in known else node.module)
    return found & known


def graph() -> dict[str, set[str]]:
    mods = modules()
    return {name: imports(path, set(mods)) - {name} for name, path in mods.items()}


def find_cycle(edges: dict[str, set[str]]) -> list[str] | None:
    """One import cycle of ``edges`` (as a path that returns to its start), or None."""
    state: dict[str, int] = {}      # 1: on the current path, 2: done
    path: list[str] = []

    def visit(node: str) -> list[str] | None:
        state[node] = 1
        path.append(node)
        for nxt in sorted(edges.get(node, ())):
            if state.get(nxt) == 1:
                return path[path.index(nxt):] + [nxt]
            if nxt not in state and (cycle := visit(nxt)):
                return cycle
        path.pop()
        state[node] = 2
        return None

    for start in sorted(edges):
        if start not in state and (cycle := visit(start)):
            return cycle
    return None


def layer(module: str) -> str | None:
    parts = module.split(".")
    return parts[1] if len(parts) > 1 and parts[1] in ALLOWED else None


def test_cycle_finder_finds_cycles() -> None:
    """The check itself can fail: a planted cycle is found, a tree passes."""
    assert find_cycle({"a": {"b"}, "b": {"c"}, "c": {"a"}}) == ["a", "b", "c", "a"]
    assert find_cycle({"a": {"b", "c"}, "b": {"c"}, "c": set()}) is None


def test_the_graph_is_read() -> None:
    """The walk sees the package's real imports (so an empty graph cannot pass silently)."""
    g = graph()
    assert "granwave.core.timestep" in g["granwave.chain.scene"]
    assert "granwave.core.law" in g["granwave.core.material"]
    assert len(g) > 25


def test_no_import_cycles() -> None:
    cycle = find_cycle(graph())
    assert cycle is None, "import cycle: " + " -> ".join(cycle or [])


@pytest.mark.parametrize("name", sorted(ALLOWED))
def test_layers_import_downwards(name: str) -> None:
    """core imports no scene, chain no paper or figure, and so on (see ALLOWED)."""
    bad = [f"{m} imports {d}" for m, deps in graph().items() if layer(m) == name
           for d in sorted(deps) if layer(d) is not None and layer(d) not in ALLOWED[name]]
    assert not bad, "; ".join(bad)
