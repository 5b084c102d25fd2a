"""The shape of the Python package (issue: one redesign, no import circles).

Walks ``python/parakin`` with ``ast`` (nothing is imported) and checks that
* module-level imports between parakin modules form no circle (an import of
  ``parakin.a.b`` also runs ``parakin/a/__init__.py``, so that edge counts too);
* no product module imports the numpy oracles (``tests/reference``) or the tests;
* imports inside functions are only of optional heavy third-party dependencies
  (plotting, Dask, xarray, progress bars, scipy) — never of parakin itself;
* the oracles are not inside the package (so the wheel cannot ship them).
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1] / "python" / "parakin"
LAZY_OK = {"matplotlib", "mpl_toolkits", "dask", "distributed", "xarray", "tqdm", "scipy", "netCDF4", "zarr"}


def _modules():
    out = {}
    for p in sorted(ROOT.rglob("*.py")):
        rel = p.relative_to(ROOT.parent).with_suffix("")
        parts = list(rel.parts)
        is_pkg = parts[-1] == "__init__"
        if is_pkg:
            parts = parts[:-1]
        out[".".join(parts)] = (p, is_pkg)
    return out


MODULES = _modules()


def _resolve(mod: str, is_pkg: bool, node: ast.ImportFrom) -> str:
    if node.level == 0:
        return node.module or ""
    base = mod.split(".") if is_pkg else mod.split(".")[:-1]
    base = base[: len(base) - (node.level - 1)]
    return ".".join(base + ([node.module] if node.module else []))


def _imports(mod: str, path: Path, is_pkg: bool):
    """(module-level targets, function-level targets) as absolute dotted names."""
    tree = ast.parse(path.read_text(), filename=str(path))
    top, inner = [], []

    def visit(node, depth):
        for child in ast.iter_child_nodes(node):
            d = depth + isinstance(child, (ast.FunctionDef, ast.AsyncFunctionDef, ast.Lambda))
            if isinstance(child, ast.Import):
                names = [a.name for a in child.names]
                (inner if d else top).extend((n, child.lineno) for n in names)
            elif isinstance(child, ast.ImportFrom):
                base = _resolve(mod, is_pkg, child)
                targets = []
                for a in child.names:
                    full = f"{base}.{a.name}"
                    targets.append(full if full in MODULES else base)
                (inner if d else top).extend((t, child.lineno) for t in targets)
            visit(child, d)

    visit(tree, 0)
    return top, inner


def _edges():
    edges = {}
    for mod, (path, is_pkg) in MODULES.items():
        top, _ = _imports(mod, path, is_pkg)
        own = {".".join(mod.split(".")[:k]) for k in range(1, len(mod.split(".")) + 1)}
        tgt = set()
        for t, _line in top:
            if not (t == "parakin" or t.startswith("parakin.")):
                continue
            parts = t.split(".")
            for k in range(2, len(parts) + 1):  # the target and the package __init__s it runs
                name = ".".join(parts[:k])
                if name in MODULES and name not in own:
                    tgt.add(name)
        edges[mod] = tgt
    return edges


def _cycles(edges):
    """Strongly connected components with more than one module (Tarjan)."""
    index, low, stack, on, out = {}, {}, [], set(), []
    counter = [0]

    def strong(v):
        index[v] = low[v] = counter[0]
        counter[0] += 1
        stack.append(v)
        on.add(v)
        for w in edges.get(v, ()):
            if w not in index:
                strong(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1 or v in edges.get(v, ()):
                out.append(sorted(comp))

    for v in sorted(edges):
        if v not in index:
            strong(v)
    return out


def test_the_walker_sees_the_package():
    assert "parakin.cable.model" in MODULES and "parakin.h4.model" in MODULES
    edges = _edges()
    assert "parakin.cable.statics" in edges["parakin.cable.model"]
    # the walker finds a circle when there is one
    assert _cycles({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}) == [["a", "b", "c"]]


def test_no_import_circles():
    assert _cycles(_edges()) == []


@pytest.mark.parametrize("mod", sorted(MODULES))
def test_no_oracle_or_test_imports_and_no_lazy_parakin_imports(mod):
    path, is_pkg = MODULES[mod]
    top, inner = _imports(mod, path, is_pkg)
    for t, line in top + inner:
        root = t.split(".")[0]
        assert root not in ("reference", "tests", "conftest"), f"{path}:{line} imports the test oracle {t}"
        assert not t.startswith("parakin.reference"), f"{path}:{line} imports {t}"
    for t, line in inner:
        root = t.split(".")[0]
        assert root in LAZY_OK, (f"{path}:{line}: import of {t} inside a function (only optional heavy "
                                 f"dependencies {sorted(LAZY_OK)} may be imported lazily)")


def test_oracles_live_outside_the_package():
    assert not (ROOT / "reference").exists()
    assert (ROOT.parents[1] / "tests" / "reference" / "__init__.py").exists()
