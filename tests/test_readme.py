"""The README's tour runs as written (code blocks executed in order, one namespace), from a
folder outside the repository, with nothing but the installed package: never skipped."""

import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def test_readme_tour_runs(tmp_path, monkeypatch):
    text = (ROOT / "README.md").read_text()
    tour = text[text.index("## Tour"):]
    blocks = re.findall(r"```python\n(.*?)```", tour, flags=re.S)
    assert len(blocks) >= 5
    assert not any("../shared" in b for b in blocks), "the tour must use the bundled examples, not ../shared"
    monkeypatch.chdir(tmp_path)
    ns = {}
    for code in blocks:
        exec(compile(code, "README.md", "exec"), ns)
    assert ns["fk"].realizable.tolist() == [False, True]
    assert abs(ns["st"].delta[0] - 0.439) < 1e-3
    assert ns["ipa"].n_cables == 8 and ns["cogiro"].n_cables == 8
