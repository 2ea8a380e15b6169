"""The batch package is a chain of modules, each importing only the ones below it."""

from __future__ import annotations

import ast
from pathlib import Path

import bridgecheck.batch

PACKAGE = Path(bridgecheck.batch.__file__).parent


def _imports(path: Path) -> set[str]:
    """Modules of bridgecheck.batch that ``path`` imports, at any depth (functions included)."""
    found = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.ImportFrom) and node.module:
            if node.module == "bridgecheck.batch":
                found.update(a.name for a in node.names)
            elif node.module.startswith("bridgecheck.batch."):
                found.add(node.module.split(".")[2])
        elif isinstance(node, ast.Import):
            found.update(
                a.name.split(".")[2] for a in node.names if a.name.startswith("bridgecheck.batch.")
            )
    return found


def test_no_import_cycles_between_batch_modules() -> None:
    graph = {p.stem: _imports(p) - {p.stem} for p in PACKAGE.glob("*.py") if p.stem != "__init__"}
    assert {"inventory", "hashing", "outputs", "runner", "summary"} <= set(graph)
    assert "runner" not in graph["summary"]  # the summary never reads the runner back
    done: set[str] = set()

    def visit(name: str, path: tuple[str, ...]) -> None:
        assert name not in path, "import cycle: " + " -> ".join((*path, name))
        if name in done:
            return
        for dep in graph.get(name, ()):
            visit(dep, (*path, name))
        done.add(name)

    for name in graph:
        visit(name, ())
