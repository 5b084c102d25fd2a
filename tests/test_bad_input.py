"""Hostile inputs: clear typed errors or status codes, never a crash or a silent answer."""

import numpy as np
import pytest

import parakin as pk
from parakin import errors as E

FAST = pk.CableRobot.fast_2001()
H4 = pk.H4.chapter_example()


@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
def test_single_nonfinite_pose_raises(bad):
    with pytest.raises(E.NonFiniteError):
        FAST.ik([0, 0, bad, 0, 0, 0])
    with pytest.raises(E.NonFiniteError):
        H4.ik([0, 0, -42, bad])


def test_batched_nonfinite_rows_get_status():
    P = np.array([[0, 0, -150, 0, 0, 0], [np.nan, 0, -150, 0, 0, 0], [0, 0, np.inf, 0, 0, 0]], float)
    res = FAST.ik_full(P)
    assert list(res.status) == [pk.Status.OK, pk.Status.INVALID_INPUT, pk.Status.INVALID_INPUT]
    assert np.isfinite(res.lengths[0]).all() and np.isnan(res.lengths[1:]).all()


@pytest.mark.parametrize("shape", [(5,), (7,), (2, 5), (2, 3, 6), (0,)])
def test_wrong_shapes_quote_the_shape(shape):
    with pytest.raises(E.ShapeError) as ei:
        FAST.ik(np.zeros(shape))
    assert str(shape) in str(ei.value) or str(shape).replace(",)", ")") in str(ei.value)
    assert isinstance(ei.value, ValueError)


def test_empty_batch_gives_empty_results():
    assert FAST.ik(np.zeros((0, 6))).shape == (0, 6)
    assert FAST.jacobian(np.zeros((0, 6))).shape == (0, 6, 6)
    assert H4.ik(np.zeros((0, 4))).shape == (0, 4)


@pytest.mark.parametrize("bad", ["abc", [1, 2, "x", 4, 5, 6], np.array(["1"] * 6), np.zeros(6, complex), None,
                                 {"x": 1}, np.array([object()] * 6)])
def test_wrong_dtypes_raise_input_error(bad):
    with pytest.raises(E.InputError):
        FAST.ik(bad)


def test_other_dtypes_and_layouts_are_converted():
    P = np.zeros((10, 12))
    P[:, ::2] = [0, 0, -150, 0, 0, 0]
    view = P[:, ::2]  # non-contiguous
    assert not view.flags.c_contiguous
    np.testing.assert_allclose(FAST.ik(view), FAST.ik(np.ascontiguousarray(view)))
    np.testing.assert_allclose(FAST.ik(np.array([0, 0, -150, 0, 0, 0], np.int32)), FAST.ik(FAST.home))
    np.testing.assert_allclose(FAST.ik(np.asfortranarray(np.tile(FAST.home, (3, 1)))), FAST.ik(np.tile(FAST.home, (3, 1))))
    np.testing.assert_allclose(H4.ik(np.array([0, 0, -42, 0], np.float32)), 0, atol=1e-5)


def test_huge_values_do_not_crash():
    res = FAST.ik_full(np.array([[1e300, 1e300, 1e300, 1e300, 0, 0], [1e308, 0, 0, 0, 0, 0]]))
    assert res.lengths.shape == (2, 6)  # overflow → inf lengths, reported as singular directions
    assert all(s in (pk.Status.OK, pk.Status.SINGULAR) for s in res.status)
    r = H4.ik_full(np.array([[1e300, 0, 0, 0], [0, 0, 1e200, 1e10]]))
    assert r.q.shape == (2, 4)


def test_raw_core_rejects_bad_shapes_without_panicking():
    with pytest.raises(E.ShapeError):
        pk._core.cable_ik(FAST._model, np.zeros((3, 5)))
    with pytest.raises(E.InputError):
        pk._core.cable_ik(FAST._model, np.zeros((3, 12))[:, ::2])
    with pytest.raises(TypeError):
        pk._core.cable_ik(FAST._model, np.zeros((3, 6), np.float32))
    with pytest.raises(E.ShapeError):
        pk._core.h4_ik(H4._model, np.zeros((3, 4)), np.ones(3))
    with pytest.raises(E.InputError):
        pk._core.h4_jacobian(H4._model, np.zeros((3, 4)), np.ones(4), "sideways")


@pytest.mark.parametrize("field,kwargs", [
    ("base", dict(base=np.zeros((5, 3)), platform=np.zeros((5, 3)))),
    ("mass", dict(mass=-1.0)),
    # shared platform anchors are legal (real CASPR/WireX robots); a NaN anchor is not
    ("platform", dict(platform=np.where(np.eye(6, 3, dtype=bool), np.nan, FAST.platform))),
    ("base", dict(base=np.vstack([FAST.base[:5], FAST.base[:1]]))),
    ("base", dict(base=np.where(np.eye(6, 3, dtype=bool), np.nan, FAST.base))),
    ("cable_mass", dict(cable_mass=-1.0)),
    ("f_max", dict(f_min=10.0, f_max=5.0)),
    ("ea", dict(ea=0.0)),
    ("cable_mass", dict(cable_mass=np.ones(4))),
])
def test_cable_model_validation_names_field(field, kwargs):
    args = dict(base=FAST.base, platform=FAST.platform, mass=1.0)
    args.update(kwargs)
    with pytest.raises(E.ModelError) as ei:
        pk.CableRobot(**args)
    assert ei.value.field == field
    assert field in str(ei.value)


@pytest.mark.parametrize("field,kwargs", [
    ("rod_lengths", dict(rod_lengths=[1, 1, -1, 1])),
    ("h", dict(h=0.0)),
    ("e1", dict(e1=[1, 1, 0, 1])),
    ("axis", dict(axis=[0, 1, 0])),
    ("rail_dirs", dict(rail_dirs=np.zeros((4, 3)))),
    ("rail_origins", dict(rail_origins=np.zeros((4, 3)))),
    ("rail_origins", dict(rail_origins=np.zeros((3, 3)))),
    ("d", dict(d=np.nan)),
])
def test_h4_model_validation_names_field(field, kwargs):
    args = dict(rail_origins=H4.rail_origins, rod_lengths=H4.rod_lengths, h=6.0, d=6.0)
    args.update(kwargs)
    with pytest.raises(E.ModelError) as ei:
        pk.H4(**args)
    assert ei.value.field == field


def test_bad_branch_and_threads():
    with pytest.raises(ValueError):
        H4.ik([0, 0, -42, 0], branch=0)
    with pytest.raises(ValueError):
        FAST.ik(FAST.home, threads=-1)
