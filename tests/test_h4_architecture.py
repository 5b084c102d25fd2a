"""H4 architecture conditions, physical limits and workspace (parakin.h4.architecture, Rust
core rust/h4_architecture.rs) against the pure-numpy reference
(reference.h4_architecture), the chapter's numbers (equation numbers cited),
brute-force sampled distances and the velocity-constraint oracle."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
from hypothesis import given, strategies as st

import parakin as pk
from parakin import errors as E
from parakin.h4 import architecture as A
from reference import h4_architecture as H
from reference.kinematics import h4_ik as ref_h4_ik
from parakin.status import Status

CH = pk.H4.chapter_example()
# the reference with the same (unit) u_i as the model; the rule reproduces the printed ones
REF = replace(H.chapter_params(), u=CH.u)
REF_LIM = H.H4Limits()

pose_st = st.tuples(st.floats(-25, 25), st.floats(-25, 25), st.floats(-80, -10), st.floats(-1.4, 1.4))


def brute_segment_distance(p1, q1, p2, q2, n=301):
    s = np.linspace(0.0, 1.0, n)
    a = p1 + s[:, None] * (q1 - p1)
    b = p2 + s[:, None] * (q2 - p2)
    return np.min(np.linalg.norm(a[:, None, :] - b[None, :, :], axis=-1))


# ------------------------------------------------------------------ Eq. (1)


def test_mobility_chapter_eq1_and_variants_match_reference():
    m = CH.mobility()
    # §2.1.2: 4 × 5 (P-U-U) + 2 (R joints) = 22 = 4 + 6 × 3
    assert (m.mobility, m.dof_sum, m.loops) == (4, 22, 3)
    assert m.terms["chain1 P-U-U"] == 5 and m.terms["nacelle joints R-R"] == 2 and m.terms["-6 L"] == -18
    for chains, nac in [(("P-(S-S)2",) * 4, "articulated"), (("R-U-U",) * 4, "articulated"),
                        (("P-U-U", "P-U-U", "P-U-S", "P-U-S"), "rigid"), (("R-(S-S)2",) * 3, "rigid"),
                        (("P-(U-S)2", "P-(U-S)2", "P-U-S", "P-U-S"), "rigid")]:
        r = H.h4_mobility(chains, nac)
        mine = A.mobility(chains, nac)
        assert (mine.mobility, mine.dof_sum, mine.loops, mine.idle) == (r.mobility, r.dof_sum, r.loops, r.idle)
    assert A.mobility(("R-(S-S)2",) * 3, "rigid").mobility == 3  # Clavel's Delta
    with pytest.raises(E.InputError):
        A.mobility(("P-X-U",) * 4)


# ------------------------------------------------------------------ Eqs. (2)-(6), (57)


def test_default_u_reproduces_printed_u_332():
    printed = np.array([[-1.0, 1.0, 0.0], [1.0, 1.0, 0.0], [1.0, 0.0, 0.0], [0.0, -1.0, 0.0]])
    np.testing.assert_allclose(CH.u, printed / np.linalg.norm(printed, axis=1, keepdims=True), atol=1e-15)


@given(pose_st)
def test_conditions_match_reference(pose):
    c = CH.architecture_conditions(pose)
    r = H.architecture_conditions(REF, np.array(pose))
    assert c.reachable == bool(r.reachable)
    if not c.reachable:
        assert np.isnan(c.sc_sine) and not c.ok
        return
    for k in ("AB", "w", "w12", "w34", "S_C1", "S_C2"):
        np.testing.assert_allclose(getattr(c, k), getattr(r, k), rtol=1e-10, atol=1e-9 * (1 + np.abs(getattr(r, k)).max()))
    for k in ("eq5_value", "eq5_normalized", "sin_w12", "sin_w34", "eq6_sine_12", "eq6_sine_34", "sc_sine"):
        np.testing.assert_allclose(getattr(c, k), getattr(r, k), rtol=1e-9, atol=1e-12)
    for k in ("pair12_ok", "pair34_ok", "translation_ok_12", "translation_ok_34", "rotation_ok", "ok"):
        assert getattr(c, k) == bool(getattr(r, k))


def test_eq63_constraint_singularity():
    # §4.4, Eq. (63): S_C1 = −S_C2 = (0.3599, −0.9330, 0) at (−3.6683, 3.3709, z, −2.3905), any z
    for z in (-42.0, -30.0):
        c = CH.architecture_conditions([-3.6683, 3.3709, z, -2.3905])
        np.testing.assert_allclose(c.S_C1, [0.3599, -0.9330, 0.0], atol=1e-4)
        np.testing.assert_allclose(c.S_C2, [-0.3599, 0.9330, 0.0], atol=1e-4)
        assert abs(c.sc_sine) < 1e-4  # zero up to the printed 4 digits of the pose


def test_home_conditions_hold_and_agree_with_velocity_oracle():
    c = CH.architecture_conditions(CH.home)
    assert c.ok and c.failed() == []
    free, locked, _ = H.instantaneous_mobility(REF, CH.home)
    assert (free, locked) == (4, 0)


@pytest.mark.parametrize("z,th", [(-42.0, 0.0), (-30.0, 0.5), (-55.0, -0.8)])
def test_symmetric_arrangement_fails_eq5_on_axis(z, th):
    # §2.2: the 90° arrangement has internal singularities; the half-turn maps chains 1,2 onto 3,4
    sym = pk.H4.symmetric()
    c = sym.architecture_conditions([0.0, 0.0, z, th])
    assert c.reachable and not c.rotation_ok and abs(c.sc_sine) < 1e-9
    assert "rotation_ok" in c.failed()
    ref = H.symmetric_params()
    assert H.instantaneous_mobility(replace(ref, u=sym.u), np.array([0.0, 0.0, z, th]))[0] == 5  # extra DOF
    c2 = sym.architecture_conditions([6.0, 4.0, z, th])
    assert c2.ok
    # plane θ = 0, y = 0 (mirror symmetry)
    assert not sym.architecture_conditions([7.0, 0.0, -40.0, 0.0]).rotation_ok


@given(pose_st, st.floats(-20, 20))
def test_conditions_invariant_under_translation_along_parallel_rails(pose, dz):
    # all rails along +z: moving the nacelle by dz moves every q_i by dz (§4.4 "z is independent")
    p0 = np.array(pose)
    p1 = p0 + [0, 0, dz, 0]
    c0, c1 = CH.architecture_conditions(p0), CH.architecture_conditions(p1)
    if not (c0.reachable and c1.reachable):
        return
    for k in ("eq5_value", "eq5_normalized", "sc_sine", "eq6_sine_12", "eq6_sine_34", "sin_w12"):
        np.testing.assert_allclose(getattr(c1, k), getattr(c0, k), rtol=1e-9, atol=1e-9)
    assert c1.ok == c0.ok


@given(pose_st, st.floats(-10, 10))
def test_conditions_invariant_along_common_inclined_rail_direction(pose, t):
    d = np.array([0.3, -0.2, 1.0])
    d /= np.linalg.norm(d)
    rob = pk.H4(CH.rail_origins, CH.rod_lengths, CH.h, CH.d, rail_dirs=np.tile(d, (4, 1)), home=CH.home)
    p0 = np.array(pose)
    p1 = p0 + np.r_[t * d, 0.0]
    c0, c1 = rob.architecture_conditions(p0), rob.architecture_conditions(p1)
    if not (c0.reachable and c1.reachable):
        return
    np.testing.assert_allclose(c1.sc_sine, c0.sc_sine, rtol=1e-8, atol=1e-9)
    np.testing.assert_allclose(c1.eq5_value, c0.eq5_value, rtol=1e-8, atol=1e-6)


def test_conditions_not_invariant_under_horizontal_translation():
    a = CH.architecture_conditions([0.0, 0.0, -42.0, 0.3]).sc_sine
    b = CH.architecture_conditions([10.0, 0.0, -42.0, 0.3]).sc_sine
    assert abs(a - b) > 1e-3


def test_inclined_rails_ik_and_conditions_match_reference():
    rob = pk.H4.inclined_rails(20.0)
    ref = replace(H.inclined_rails_params(20.0), u=CH.u)
    np.testing.assert_allclose(rob.rail_dirs, ref.rail_dirs, atol=1e-15)
    P = np.array([[0.0, 0.0, -42.0, 0.0], [5.0, -5.0, -30.0, np.pi / 6], [-8.0, 3.0, -50.0, -0.5]])
    np.testing.assert_allclose(rob.ik(P), H.ik(ref, P), atol=1e-10)
    c = rob.architecture_conditions(P)
    np.testing.assert_allclose(c.sc_sine, H.architecture_conditions(ref, P).sc_sine, atol=1e-10)


def test_validation_rejects_design_that_cannot_rotate():
    # rod pairs parallel to v: w_i ⟂ v, so w1 × w2 ∥ v everywhere and Eq. (6) fails
    with pytest.raises(E.ModelError) as ei:
        pk.H4(CH.rail_origins, CH.rod_lengths, 6, 6, u=np.tile([0.0, 0.0, 1.0], (4, 1)), home=CH.home,
              check_architecture=True)
    assert ei.value.field == "architecture" and ei.value.condition == "translation_ok_12"
    assert "Eq. 6" in str(ei.value)
    # opt-in: the same design builds without the check, and the chapter design passes it
    pk.H4(CH.rail_origins, CH.rod_lengths, 6, 6, u=np.tile([0.0, 0.0, 1.0], (4, 1)), home=CH.home)
    assert CH.validate_architecture() > 0.9
    with pytest.raises(E.ModelError):
        pk.H4(CH.rail_origins, CH.rod_lengths, 6, 6, u=np.zeros((4, 3)))


def test_conditions_batched_equal_single_and_threads_bitwise():
    rng = np.random.default_rng(1)
    P = rng.uniform([-20, -20, -70, -1.2], [20, 20, -15, 1.2], (700, 4))
    P[5] = np.nan
    b1 = CH.architecture_conditions(P, threads=1)
    b2 = CH.architecture_conditions(P, threads=2)
    assert b1.status[5] == Status.INVALID_INPUT and not b1.ok[5]
    for k in ("w", "sc_sine", "eq5_value", "S_C1"):
        assert getattr(b1, k).tobytes() == getattr(b2, k).tobytes()
    i = int(np.flatnonzero(b1.reachable)[0])
    s = CH.architecture_conditions(P[i])
    assert s.sc_sine == b1.sc_sine[i] and s.ok == b1.ok[i]
    with pytest.raises(E.NonFiniteError):
        CH.architecture_conditions([np.nan, 0, 0, 0])
    with pytest.raises(E.ShapeError):
        CH.architecture_conditions(np.zeros((3, 5)))


# ------------------------------------------------------------------ limits (§5)


def _cmp_limits(c, r, i=None):
    sel = (lambda a: a) if i is None else (lambda a: a[i])
    assert bool(sel(c.reachable)) == bool(sel(r.reachable))
    if not sel(c.reachable):
        return
    for k in ("q", "stroke_margin", "cone_A", "cone_B", "cone_margin", "rod_rod_min", "parallelogram_min",
              "rod_rail_min", "rod_nacelle_min", "nacelle_self_min"):
        np.testing.assert_allclose(sel(getattr(c, k)), sel(getattr(r, k)), rtol=1e-9, atol=1e-7, err_msg=k)
    for k in ("stroke_ok", "cone_ok", "rod_rod_ok", "parallelogram_ok", "rod_rail_ok", "rod_nacelle_ok",
              "nacelle_self_ok", "ok"):
        assert bool(sel(getattr(c, k))) == bool(sel(getattr(r, k))), k
    np.testing.assert_array_equal(sel(c.parallelogram_crossing), sel(r.parallelogram_crossing))
    np.testing.assert_array_equal(sel(c.rod_rod_pair), sel(r.rod_rod_pair))


@given(pose_st)
def test_check_limits_matches_reference(pose):
    c = CH.check_limits(pose)
    r = H.check_limits(REF, REF_LIM, np.array(pose))
    _cmp_limits(c, r)


def test_check_limits_batch_matches_reference_and_threads_bitwise():
    rng = np.random.default_rng(2)
    P = rng.uniform([-30, -30, -80, -1.5], [30, 30, -10, 1.5], (600, 4))
    c1 = CH.check_limits(P, threads=1)
    c2 = CH.check_limits(P, threads=2)
    for k in ("rod_rod_min", "parallelogram_min", "rod_rail_min", "cone_A", "q"):
        assert getattr(c1, k).tobytes() == getattr(c2, k).tobytes()
    r = H.check_limits(REF, REF_LIM, P)
    for i in range(0, 600, 7):
        _cmp_limits(c1, r, i)
    assert np.all((c1.status == Status.OK) == c1.ok)
    assert np.all(c1.status[~c1.reachable] == Status.UNREACHABLE)


@given(pose_st, st.floats(0.5, 8.0))
def test_interference_distances_vs_brute_force_sampling(pose, s):
    # rods built independently (kinematics.py IK, Eq. 12) and sampled: the closed form must be
    # the minimum of the sampled distances up to one sampling step
    lim = pk.H4Limits(pair_spacing=s)
    c = CH.check_limits(pose, lim)
    q = ref_h4_ik(CH.h, CH.d, CH.rail_origins, CH.rail_dirs, CH.rod_lengths, np.array(pose))
    if not np.all(np.isfinite(q)):
        assert not c.reachable
        return
    B = CH.ball_joints(pose)
    Apt = CH.rail_origins + q[:, None] * CH.rail_dirs
    n = 121
    t = np.linspace(0.0, 1.0, n)[:, None]
    # sampled rods: (chain, rod, n, 3)
    pts = np.array([[(Apt[i] + sg * s / 2 * CH.u[i]) + t * (B[i] - Apt[i]) for sg in (-1, 1)] for i in range(4)])
    step = 2 * np.max(np.linalg.norm(B - Apt, axis=1)) / (n - 1)
    best = np.inf
    for i in range(4):
        for j in range(i + 1, 4):
            a, b = pts[i].reshape(-1, 3), pts[j].reshape(-1, 3)
            best = min(best, np.min(np.linalg.norm(a[:, None] - b[None], axis=-1)))
    assert c.rod_rod_min <= best + 1e-9
    assert best - c.rod_rod_min <= step + 1e-9
    # rods vs the other chains' rails (stroke ±40)
    best = np.inf
    tr = np.linspace(-40.0, 40.0, n)[:, None]
    for j in range(4):
        rail = CH.rail_origins[j] + tr * CH.rail_dirs[j]
        others = np.concatenate([pts[i].reshape(-1, 3) for i in range(4) if i != j])
        best = min(best, np.min(np.linalg.norm(others[:, None] - rail[None], axis=-1)))
    assert c.rod_rail_min <= best + 1e-9 and best - c.rod_rail_min <= step + 80 / (n - 1) + 1e-9


@given(st.lists(st.floats(-3, 3), min_size=12, max_size=12))
def test_segment_distance_vs_brute_force(v):
    p1, q1, p2, q2 = (np.array(v[3 * k:3 * k + 3]) for k in range(4))
    d = A.segment_distance(p1, q1, p2, q2)
    bf = brute_segment_distance(p1, q1, p2, q2, 401)
    step = (np.linalg.norm(q1 - p1) + np.linalg.norm(q2 - p2)) / 400
    assert d <= bf + 1e-12 and bf - d <= step + 1e-12
    assert abs(d - float(H.segment_distance(p1, q1, p2, q2).distance)) < 1e-12


def test_lateral_bars_closed_form_and_rotation_range():
    for th in (0.0, 0.7, -1.1):
        c = CH.check_limits([2.0, -1.0, -40.0, th])
        assert abs(c.nacelle_self_min - 12 * abs(np.cos(th))) < 1e-12  # 2h|cos θ|, Eq. (12)
    lim = pk.H4Limits(theta_min=-0.5, theta_max=0.5)
    assert CH.check_limits([0, 0, -42, 0.6], lim).failed() == ["rotation_ok"]
    assert CH.check_limits([0, 0, -42, 0.4], lim).ok


def test_check_limits_stroke_and_disabled_checks():
    lim = pk.H4Limits(q_min=-5.0, q_max=5.0)
    c = CH.check_limits([5.0, -5.0, -30.0, np.pi / 6], lim)  # Eq. (33): q = 13.0, −7.5, 9.7, 15.8
    assert not c.stroke_ok and "stroke_ok" in c.failed() and c.status == Status.OUT_OF_BOUNDS
    np.testing.assert_allclose(c.stroke_margin, [5 - 13.0208, -7.4880 + 5, 5 - 9.6786, 5 - 15.7697], atol=1e-3)
    off = pk.H4Limits(check_rod_rod=False, check_cone=False)
    c = CH.check_limits(CH.home, off)
    assert c.rod_rod_min == np.inf and np.all(c.cone_margin == np.inf) and c.ok
    unreachable = CH.check_limits([500.0, 0, -42, 0])
    assert not unreachable.reachable and unreachable.status == Status.UNREACHABLE and not unreachable.ok
    with pytest.raises(E.ModelError):
        pk.H4Limits(q_min=10.0, q_max=0.0)
    with pytest.raises(E.ModelError):
        pk.H4Limits(cone_max=-1.0)
    with pytest.raises(E.ModelError):
        pk.H4Limits(rod_diameter=np.nan)
    with pytest.raises(E.InputError):
        CH.check_limits(CH.home, q=np.zeros(3))


def test_second_fk_solution_interference():
    # §3.2.2 / Fig. 11: the second real assembly mode for q = IK(5, −5, −30, π/6)
    r = A.second_solution_check(pk.H4.chapter_example())
    np.testing.assert_allclose(r.pose2, [3.00327, -7.95104, -14.57907, -2.47368], atol=1e-5)
    np.testing.assert_allclose(np.tan(r.pose2[3] / 2), -2.882, atol=1e-3)  # printed T
    assert r.check1.ok
    assert not r.realizable2 and r.failed2 == ["parallelogram_ok"]
    cr = r.check2.parallelogram_crossing
    assert cr[0, 3] and cr[3, 0] and cr.sum() == 2  # chains 1 and 4 cross
    ref = H.second_solution_interference(spacings=())
    _cmp_limits(r.check2, ref["check2"])
    _cmp_limits(r.check1, ref["check1"])
    assert tuple(r.check2.rod_rod_pair) == (1, 4)
    # the verdict depends on the assumed spacing: slim parallelograms (s = 1) do not cross
    slim = A.second_solution_check(pk.H4.chapter_example(), limits=pk.H4Limits(pair_spacing=1.0))
    assert slim.check2.parallelogram_ok


# ------------------------------------------------------------------ workspace (§5)


@pytest.fixture(scope="module")
def coarse_ws():
    xs = np.linspace(-40, 40, 9)
    zs = np.linspace(-90, 0, 10)
    th = np.radians([0.0, 60.0, -70.0])
    return xs, zs, th, CH.workspace(xs, xs, zs, th)


def test_workspace_matches_reference_grid(coarse_ws):
    xs, zs, th, ws = coarse_ws
    r = H.workspace_grid(REF, REF_LIM, xs, xs, zs, th)
    np.testing.assert_array_equal(ws.reachable, r.reachable)
    np.testing.assert_allclose(ws.volume, r.volume)
    assert ws.failures == {**r.failures, "rotation_ok": 0}
    assert ws.volume[0] > 0 and ws.volume[2] == 0  # past θ ≈ −66° the flat nacelle's bars interfere


def test_workspace_reported_poses_never_violate_limits(coarse_ws):
    xs, zs, th, ws = coarse_ws
    P = ws.poses()
    assert len(P) > 50
    c = H.check_limits(REF, REF_LIM, P)  # independent re-check by the reference
    assert np.all(c.ok)
    assert np.all(CH.check_limits(P).ok)
    np.testing.assert_allclose(ws.volume, ws.reachable.reshape(3, -1).sum(1) * ws.voxel_volume)


@given(st.floats(-1.2, 1.2), st.booleans())
def test_workspace_poses_respect_limits_property(theta, cond):
    xs = np.linspace(-30, 30, 5)
    zs = np.linspace(-80, -10, 5)
    ws = CH.workspace(xs, xs, zs, [theta], require_conditions=cond)
    P = ws.poses()
    if len(P) == 0:
        return
    assert np.all(CH.check_limits(P).ok)
    if cond:
        assert np.all(CH.architecture_conditions(P).ok)


def test_workspace_conditions_filter_symmetric_axis():
    sym = pk.H4.symmetric()
    xs = np.linspace(-8, 8, 5)  # contains x = y = 0
    ws = sym.workspace(xs, xs, [-42.0], [0.3], require_conditions=True)
    assert not ws.reachable[0, 2, 2, 0]  # the central axis fails Eq. (5)
    assert ws.failures["conditions_ok"] >= 1
    ws0 = sym.workspace(xs, xs, [-42.0], [0.3])
    assert ws0.reachable[0, 2, 2, 0]


def test_workspace_bad_axes():
    with pytest.raises(E.InputError):
        CH.workspace([0, 1, 3], [0], [-42], [0])
    with pytest.raises(E.InputError):
        CH.workspace([], [0], [-42], [0])


# ------------------------------------------------------------------ robot files


def test_toml_round_trip_with_u_and_limits(tmp_path):
    rob = pk.H4.inclined_rails(15.0, limits=pk.H4Limits(q_min=[-30, -31, -32, -33], cone_max=0.6,
                                                        check_rod_rail=False))
    path = tmp_path / "r.toml"
    rob.to_toml(path)
    back = pk.load_robot(path)
    assert back.to_dict() == rob.to_dict()
    np.testing.assert_array_equal(back.u, rob.u)
    np.testing.assert_array_equal(back.rail_dirs, rob.rail_dirs)
    assert back.limits.to_dict() == rob.limits.to_dict()
    path.write_text(path.read_text().replace("cone_max = 0.6", "cone_maxx = 0.6"))
    with pytest.raises(E.RobotFileError):
        pk.load_robot(path)
