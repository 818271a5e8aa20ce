"""The layout of `comparisons/`: no module over 500 lines without a reason written at its top,
and no import cycle between its modules (the import graph read with `ast`, imports inside
functions included: a late import that closes a cycle is still a cycle)."""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PACKAGE = ROOT / "comparisons"
MAX_LINES = 500
REASON = "Over 500 lines:"
"""How a module's docstring states why it is longer: a paragraph starting with this."""


def module_name(path: Path, root: Path) -> str:
    """Dotted name of a source file under `root`'s parent (`a/b/__init__.py` -> `a.b`)."""
    parts = list(path.relative_to(root.parent).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def modules(root: Path) -> dict[str, Path]:
    """Every module of the package at `root`, by dotted name."""
    return {module_name(p, root): p for p in sorted(root.rglob("*.py"))}


def code_lines(text: str) -> int:
    """Lines that are not blank."""
    return sum(1 for line in text.splitlines() if line.strip())


def states_a_reason(text: str) -> bool:
    """Whether the module docstring has a paragraph starting with REASON."""
    doc = ast.get_docstring(ast.parse(text)) or ""
    return any(p.strip().startswith(REASON) for p in doc.split("\n\n"))


def oversized(root: Path) -> list[str]:
    """Modules over MAX_LINES non-blank lines whose docstring gives no reason."""
    out = []
    for name, path in modules(root).items():
        text = path.read_text(encoding="utf-8")
        if code_lines(text) > MAX_LINES and not states_a_reason(text):
            out.append(f"{name}: {code_lines(text)} lines")
    return out


def _type_checking(node: ast.If) -> bool:
    test = node.test
    return (isinstance(test, ast.Name) and test.id == "TYPE_CHECKING") or (
        isinstance(test, ast.Attribute) and test.attr == "TYPE_CHECKING")


def imported(tree: ast.Module, name: str, is_package: bool, known: set[str]) -> set[str]:
    """The modules of `known` that module `name` imports anywhere in its body (not under
    `if TYPE_CHECKING:`). `from a import b` counts as importing `a.b` when that is a module,
    else `a`. The parent packages Python imports on the way are not counted: every submodule
    would otherwise close a cycle with an `__init__` that re-exports it."""
    package = name if is_package else name.rpartition(".")[0]
    out: set[str] = set()
    stack: list[ast.AST] = [tree]
    while stack:
        node = stack.pop()
        if isinstance(node, ast.If) and _type_checking(node):
            stack.extend(node.orelse)
            continue
        if isinstance(node, ast.Import):
            out.update(a.name for a in node.names if a.name in known)
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                up = package.split(".")[: len(package.split(".")) - node.level + 1]
                base = ".".join([*up, base] if base else up)
            for alias in node.names:
                full = f"{base}.{alias.name}"
                if full in known:
                    out.add(full)
                elif base in known:
                    out.add(base)
        stack.extend(ast.iter_child_nodes(node))
    out.discard(name)
    return out


def import_graph(root: Path) -> dict[str, set[str]]:
    """Module -> the modules of the same package it imports."""
    found = modules(root)
    known = set(found)
    return {name: imported(ast.parse(path.read_text(encoding="utf-8")), name,
                           path.name == "__init__.py", known)
            for name, path in found.items()}


def cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """The strongly connected components of more than one module, or of one importing itself
    (Tarjan's algorithm)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    out: list[list[str]] = []

    def visit(v: str) -> None:
        index[v] = low[v] = len(index)
        stack.append(v)
        on_stack.add(v)
        for w in sorted(graph.get(v, ())):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            component = []
            while True:
                w = stack.pop()
                on_stack.discard(w)
                component.append(w)
                if w == v:
                    break
            if len(component) > 1 or v in graph.get(v, ()):
                out.append(sorted(component))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    return out


def test_no_module_over_500_lines_without_a_stated_reason() -> None:
    assert oversized(PACKAGE) == []


def test_no_import_cycle_between_modules() -> None:
    assert cycles(import_graph(PACKAGE)) == []


def test_the_graph_sees_what_the_layout_promises() -> None:
    """The checks look at real edges: the CLI reaches the campaign runner through the commands,
    and the campaign's modules import one way (spec before chunks before the runner)."""
    graph = import_graph(PACKAGE)
    assert "comparisons.campaign.spec" in graph["comparisons.campaign.chunks"]
    assert "comparisons.campaign.chunks" in graph["comparisons.campaign.runner"]
    assert "comparisons.campaign.runner" not in graph["comparisons.campaign.chunks"]
    assert "comparisons.commands.run" in graph["comparisons.cli"]


@pytest.mark.parametrize(("sources", "expected"), [
    ({"a/__init__.py": "", "a/x.py": "from a import y\n", "a/y.py": "def f():\n    import a.x\n"},
     [["a.x", "a.y"]]),
    ({"a/__init__.py": "from a.x import f\n", "a/x.py": "from a.y import g\n",
      "a/y.py": "from typing import TYPE_CHECKING\nif TYPE_CHECKING:\n    from a.x import f\n"},
     []),
    ({"a/__init__.py": "", "a/x.py": "from . import y\n", "a/y.py": "from .x import f\n"},
     [["a.x", "a.y"]]),
])
def test_cycle_finder_on_small_packages(tmp_path: Path, sources: dict[str, str],
                                        expected: list[list[str]]) -> None:
    """A late import closing a loop is a cycle, a TYPE_CHECKING import is not, and relative
    imports resolve."""
    for rel, text in sources.items():
        (tmp_path / rel).parent.mkdir(parents=True, exist_ok=True)
        (tmp_path / rel).write_text(text)
    assert cycles(import_graph(tmp_path / "a")) == expected


def test_length_rule_reads_the_docstring(tmp_path: Path) -> None:
    body = "x = 1\n" * (MAX_LINES + 1)
    root = tmp_path / "p"
    root.mkdir()
    (root / "__init__.py").write_text("")
    (root / "long.py").write_text('"""Long."""\n' + body)
    reason = f"{REASON} one table, split it and it reads worse."
    (root / "why.py").write_text(f'"""Long.\n\n{reason}\n"""\n' + body)
    (root / "short.py").write_text("\n\n".join(["y = 2"] * 10))
    assert oversized(root) == [f"p.long: {MAX_LINES + 2} lines"]
