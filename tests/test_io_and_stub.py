"""Robot files (parakin TOML round trip, malformed files). The _core stub: tests/test_stub.py."""

import numpy as np
import pytest

import parakin as pk
from parakin import errors as E


@pytest.mark.parametrize("robot", [pk.CableRobot.fast_2001(), pk.H4.chapter_example(),
                                   pk.CableRobot(pk.CableRobot.fast_2001().base, pk.CableRobot.fast_2001().platform,
                                                 mass=12.5, com=[0.1, 0, 0.2], cable_mass=np.arange(6) * 0.1,
                                                 ea=1e7, f_min=5.0, f_max=[1e4] * 6, g=9.81, name='custom "q"')])
def test_toml_round_trip(robot, tmp_path):
    path = tmp_path / "robot.toml"
    robot.to_toml(path)
    back = pk.load_robot(path)
    assert type(back) is type(robot)
    a, b = robot.to_dict(), back.to_dict()
    assert a.keys() == b.keys()
    for k in a:
        if isinstance(a[k], (list, float, int)):
            np.testing.assert_array_equal(np.asarray(a[k], float), np.asarray(b[k], float))  # bit-exact floats
        else:
            assert a[k] == b[k]


def test_presets_by_name():
    assert isinstance(pk.load_robot("fast-2001"), pk.CableRobot)
    assert isinstance(pk.load_robot("h4-chapter"), pk.H4)
    with pytest.raises(FileNotFoundError):
        pk.load_robot("no-such-robot")


BAD = {
    "syntax": ("kind = 'cable'\nbase = [[1, 2", None),
    "kind": ('kind = "delta"\n', "kind"),
    "missing": ('kind = "cable"\nplatform = [[0,0,0]]\nmass = 1\n', "base"),
    "type": ('kind = "h4"\nrail_origins = "here"\nrod_lengths = [1,1,1,1]\nh = 1\nd = 1\n', "rail_origins"),
    "unknown": ('kind = "h4"\nrail_origins = [[0,0,0]]\nrod_lengths = [1,1,1,1]\nh = 1\nd = 1\ncolour = 3\n', "colour"),
    "model": ('kind = "cable"\nbase = [[0,0,0],[1,0,0],[0,1,0],[1,1,0],[2,0,0],[0,2,0]]\n'
              'platform = [[0,0,0],[1,0,0],[0,1,0],[1,1,0],[2,0,0],[0,2,0]]\nmass = -3\n', "mass"),
    "shape": ('kind = "h4"\nrail_origins = [[0,0,0],[1,0,0]]\nrod_lengths = [1,1,1,1]\nh = 1\nd = 1\n', "rail_origins"),
    "bool": ('kind = "cable"\nbase = true\nplatform = [[0,0,0]]\nmass = 1\n', "base"),
    "version": ('version = 7\nkind = "cable"\n', "version"),
}


@pytest.mark.parametrize("case", sorted(BAD))
def test_malformed_files_name_file_and_key(case, tmp_path):
    text, key = BAD[case]
    path = tmp_path / f"{case}.toml"
    path.write_text(text)
    with pytest.raises(E.RobotFileError) as ei:
        pk.load_robot(path)
    assert str(path) in str(ei.value)
    assert ei.value.key == key
    if key:
        assert repr(key) in str(ei.value) or key in str(ei.value)


def test_unsupported_extension(tmp_path):
    p = tmp_path / "robot.yaml"
    p.write_text("x: 1")
    with pytest.raises(E.RobotFileError):
        pk.load_robot(p)
