"""No scenario data is ever executed: the source of the three packages is scanned with ast.

Forbidden everywhere: pickle-like modules, eval/exec/compile/__import__, runpy, shell
commands, `np.load` (pickles unless told not to), yaml. The one deliberate import of code
named by the user is `importlib.import_module` in comparisons/solvers/registry.py (`--solver
module:function`); `importlib.resources` only reads packaged data files. Two modules may use
`subprocess`, neither on data: comparisons/versions.py asks git for the commit, and
comparisons/solvers/isolated.py runs the user's own solver (already named by the user, so
trusted as code) in a child process, talking to it over pickles on pipes it owns.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest
from reliability_helpers import ROOT

PACKAGES = ("analytic", "oracle", "comparisons")
SOURCES = sorted(p for pkg in PACKAGES for p in (ROOT / pkg).rglob("*.py"))
FORBIDDEN_MODULES = {"pickle", "cPickle", "_pickle", "dill", "cloudpickle", "marshal", "shelve",
                     "runpy", "yaml", "subprocess", "code", "codeop"}
FORBIDDEN_CALLS = {"eval", "exec", "compile", "__import__", "execfile", "system", "popen",
                   "import_module", "load"}
"""Called names (bare or as an attribute); `load` is checked against its owner below."""
SAFE_LOADS = {"json", "tomllib", "scenario", "Scenario", "scenario.Scenario"}
"""Owners of a `.load(...)` call that parse data, never code."""
REGISTRY = ROOT / "comparisons" / "solvers" / "registry.py"
ALLOWED_MODULES = {
    ROOT / "comparisons" / "versions.py": {"subprocess"},
    ROOT / "comparisons" / "solvers" / "isolated.py": {"subprocess", "pickle"},
}
"""The reasoned exceptions of the module docstring, file by file."""


def imported_modules(tree: ast.AST) -> set[str]:
    out = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            out |= {a.name for a in node.names}
        elif isinstance(node, ast.ImportFrom) and node.module:
            out |= {node.module} | {f"{node.module}.{a.name}" for a in node.names}
    return out


def called(tree: ast.AST) -> list[tuple[str, str, int]]:
    """(owner, name, line) of every call; owner is '' for a bare name."""
    out = []
    for node in ast.walk(tree):
        if not isinstance(node, ast.Call):
            continue
        f = node.func
        if isinstance(f, ast.Name):
            out.append(("", f.id, node.lineno))
        elif isinstance(f, ast.Attribute):
            owner = f.value.id if isinstance(f.value, ast.Name) else ast.unparse(f.value)
            out.append((owner, f.attr, node.lineno))
    return out


def test_the_scan_sees_the_packages():
    assert len(SOURCES) > 30
    assert REGISTRY in SOURCES


@pytest.mark.parametrize("path", SOURCES, ids=lambda p: str(p.relative_to(ROOT)))
def test_no_code_execution_on_data(path: Path):
    tree = ast.parse(path.read_text(), filename=str(path))
    roots = {m.split(".")[0] for m in imported_modules(tree)}
    assert not roots & FORBIDDEN_MODULES - ALLOWED_MODULES.get(path, set()), roots
    own = {n.name for n in ast.walk(tree) if isinstance(n, ast.FunctionDef)}
    for owner, name, line in called(tree):
        if name not in FORBIDDEN_CALLS or (not owner and name in own):
            continue
        where = f"{path.relative_to(ROOT)}:{line}: {owner + '.' if owner else ''}{name}"
        if name == "load":
            assert owner in SAFE_LOADS or owner.endswith("scenario"), where
        elif name == "import_module":
            assert (path, owner) == (REGISTRY, "importlib"), where
        else:
            raise AssertionError(where)


def test_importlib_is_used_only_for_solvers_and_packaged_data():
    for path in SOURCES:
        mods = {m for m in imported_modules(ast.parse(path.read_text()))
                if m.split(".")[0] == "importlib"}
        allowed = {"importlib"} if path == REGISTRY else {
            "importlib", "importlib.resources", "importlib.resources.files",
            "importlib.metadata"}  # packaged data and installed versions: text, never code
        if path == ROOT / "comparisons" / "solvers" / "orekit.py":
            allowed |= {"importlib.util"}  # find_spec: is the optional extra installed?
        assert mods <= allowed, (path, mods)
        if path != REGISTRY:
            assert "import_module" not in path.read_text(), path
    assert "importlib.import_module" in REGISTRY.read_text()
    assert "deliberate import" in REGISTRY.read_text()


def test_a_scenario_file_with_code_is_only_data(tmp_path):
    """Strings that look like code stay strings: nothing is evaluated or imported."""
    from comparisons import scenario

    marker = tmp_path / "executed"
    text = (f'name = "__import__(\'os\').system(\'touch {marker}\')"\n'
            f'notes = "exec(open(\'{marker}\', \'w\').write(\'x\'))"\n'
            "[attitude]\nsigma_BN = [0.0, 0.0, 0.0]\n"
            '[[requirements]]\nkind = "align"\nbody_B = [0.0, 0.0, 1.0]\n'
            "inertial_N = [1.0, 0.0, 0.0]\n")
    path = tmp_path / "code.toml"
    path.write_text(text)
    sc = scenario.load(path)
    assert sc.name.startswith("__import__") and not marker.exists()
    scenario.dump(sc, tmp_path / "back.json")
    assert scenario.load(tmp_path / "back.json") == sc and not marker.exists()
