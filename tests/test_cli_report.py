"""CLI and reports: the main job runs, writes its files, and the reproduction list is sound."""

import subprocess
import sys

import numpy as np
import pytest

import parakin as pk
from parakin.report import cli
from parakin.papers import STATUSES, collect


@pytest.mark.parametrize("robot", ["h4-chapter", "fast-2001"])
def test_analyze_writes_report(robot, tmp_path):
    assert cli.main(["analyze", robot, "--out", str(tmp_path), "--quick", "--no-progress"]) == 0
    md = (tmp_path / "report.md").read_text()
    assert "This section failed" not in md
    assert (tmp_path / "geometry.png").stat().st_size > 10_000
    html = (tmp_path / "report.html").read_text()
    assert "data:image/png;base64," in html and "<table>" in html


def test_analyze_from_a_toml_file(tmp_path):
    f = tmp_path / "h4.toml"
    pk.H4.chapter_example().to_toml(f)
    assert cli.main(["analyze", str(f), "--out", str(tmp_path / "r"), "--quick", "--no-progress"]) == 0


def test_cli_ik_and_info(capsys):
    assert cli.main(["ik", "h4-chapter", "5", "-5", "-30", str(np.pi / 6)]) == 0
    out = capsys.readouterr().out
    assert "13.0208" in out and "15.7697" in out
    assert cli.main(["ik", "h4-chapter", "500 0 -42 0"]) == 1
    assert cli.main(["ik", "fast-2001", "0 0 -150"]) == 2
    assert cli.main(["info", "fast-2001"]) == 0
    assert cli.main(["info", "nonexistent-robot"]) == 2


def test_console_script_entry_point():
    r = subprocess.run([sys.executable, "-m", "parakin.report.cli", "--help"], capture_output=True, text=True)
    assert r.returncode == 0 and "analyze" in r.stdout


def test_reproduction_entries_are_well_formed_and_evaluate():
    entries = collect()
    assert len(entries) >= 20
    for e in entries:
        assert e["source"] in ("Su2001", "H4chapter"), e
        assert e["status"] in STATUSES, e
        assert e["reason"] and e["item"], e
        assert not e.get("error"), (e["module"], e["item"], e["computed_value"])


def test_reproduce_writes_report(tmp_path):
    assert cli.main(["reproduce", "--out", str(tmp_path), "--no-progress"]) == 0
    md = (tmp_path / "report.md").read_text()
    assert "Su et al. 2001" in md and "H4 chapter" in md
