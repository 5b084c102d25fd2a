"""Bundled example robots: every name pk.examples() lists loads (or, for the planar WireX
file, fails with a clear RobotFileError), with the licences shipped beside the files."""

import pytest

import parakin as pk
from parakin.errors import RobotFileError
from parakin.io.examples import DATA

NAMES = sorted(pk.examples())


def test_examples_list_presets_caspr_and_wirex():
    ex = pk.examples()
    assert {"fast-2001", "h4-chapter", "caspr:IPAnema_2", "caspr:CoGiRo", "wirex:CoGiRo"} <= set(ex)
    assert all(isinstance(v, str) and len(v) > 10 for v in ex.values())
    assert "8 cables" in ex["caspr:IPAnema_2"]
    assert (DATA / "caspr" / "LICENSE").read_text().startswith("BSD 3-Clause")
    assert "MIT" in (DATA / "wirex" / "LICENSE").read_text() or "Permission is hereby granted" in \
        (DATA / "wirex" / "LICENSE").read_text()


@pytest.mark.parametrize("name", NAMES)
def test_every_example_loads_by_name(name):
    desc = pk.examples()[name]
    if "planar" in desc:
        with pytest.raises(RobotFileError):
            pk.load_robot(name)
        return
    r = pk.load_robot(name)
    if r.kind == "cable":
        assert f"{r.n_cables} cables" in desc or name == "fast-2001"
        assert r.ik(r.home).shape == (r.n_cables,)
    else:
        assert r.ik(r.home).shape == (4,)


def test_unknown_example_names_the_choices():
    with pytest.raises(FileNotFoundError) as ei:
        pk.load_robot("caspr:NoSuchRobot")
    assert "caspr:IPAnema_2" in str(ei.value)
