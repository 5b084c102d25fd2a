"""The README's tour runs as written (code blocks executed in order, one namespace)."""

import os
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
SHARED = ROOT.parent / "shared"


@pytest.mark.skipif(not (SHARED / "data").exists(), reason="shared/ data not beside the repository")
def test_readme_tour_runs(tmp_path, monkeypatch):
    text = (ROOT / "README.md").read_text()
    tour = text[text.index("## Tour"):]
    blocks = re.findall(r"```python\n(.*?)```", tour, flags=re.S)
    assert len(blocks) >= 5
    monkeypatch.chdir(tmp_path)
    ns = {}
    for code in blocks:
        code = code.replace("../shared", str(SHARED))
        exec(compile(code, "README.md", "exec"), ns)
    assert ns["fk"].realizable.tolist() == [False, True]
    assert abs(ns["st"].delta[0] - 0.439) < 1e-3
