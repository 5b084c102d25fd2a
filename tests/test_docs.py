"""The documentation sources agree with what they document (the Sphinx build itself runs in
CI through docs/build.sh; these checks need no Sphinx)."""

import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
DOCS = ROOT / "docs"
SHARED = ROOT.parent / "shared" / "CONVENTIONS.md"


def test_conventions_page_is_the_binding_conventions():
    """docs/conventions.md carries CONVENTIONS.md word for word after its own intro."""
    if not SHARED.exists():
        pytest.skip(f"{SHARED} is not beside this checkout (CI lays a copy of shared/ there)")
    binding = SHARED.read_text()
    body = binding[binding.index("## Units"):]
    page = (DOCS / "conventions.md").read_text()
    assert page.rstrip().endswith(body.rstrip()), "docs/conventions.md differs from CONVENTIONS.md: copy it again"


def test_every_markdown_page_is_in_a_toctree():
    """Sphinx warns about orphans too; this names the page without a build."""
    index = (DOCS / "index.md").read_text()
    der = (DOCS / "derivations" / "index.md").read_text()
    for page in ("conventions", "api/index", "derivations/index", "benchmarks"):
        assert f"\n{page}\n" in index, page
    for note in sorted((DOCS / "derivations").glob("*.md")):
        if note.stem != "index":
            assert f"\n{note.stem}\n" in der, f"derivations/{note.name} is not in derivations/index.md"


def test_docs_extra_and_build_script():
    text = (ROOT / "pyproject.toml").read_text()
    assert "docs = [" in text and "sphinx>=" in text and "myst-parser>=" in text
    script = (DOCS / "build.sh").read_text()
    assert "-m sphinx -W --keep-going" in script
    installs = [ln for ln in script.splitlines()
                if re.match(r'\s*("\$PY"|python3?|pip3?)\s+(-m\s+pip\s+)?install', ln)]
    assert not installs, f"docs/build.sh must install nothing: {installs}"


def test_every_top_level_name_is_public_in_its_module():
    """The API index links each name of ``parakin.__all__`` to the page of the module that
    defines it, and that page lists the module's ``__all__``: a name missing there is a
    dead link (the strict docs build fails; this catches it in the test suite)."""
    import inspect

    import parakin as pk

    missing = []
    for name in pk.__all__:
        obj = getattr(pk, name)
        if not (inspect.isfunction(obj) or inspect.isclass(obj)):
            continue
        mod = __import__(obj.__module__, fromlist=["__all__"])
        if obj.__module__.startswith("parakin.") and name not in getattr(mod, "__all__", ()):
            missing.append(f"{name} (defined in {obj.__module__})")
    assert missing == []
