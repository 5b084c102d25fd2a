"""Cross-area wiring: FK modes checked against physical limits, cross-area scan metrics,
and the accuracy module's sag model running on the Rust catenary statics."""

import numpy as np

import parakin as pk
from parakin.cable import accuracy
from reference import catenary as refcat

H4 = pk.H4.chapter_example()
FAST = pk.CableRobot.fast_2001()


def test_fk_second_chapter_mode_is_not_realizable():
    # Chapter §3.2.2: of the two real modes for q = IK(5, -5, -30, π/6), the one at
    # θ ≈ -2.47 "cannot be realized ... because of the mutual interference of the
    # parallelograms" (true for the default rod-pair spacing; see docs/derivations).
    q = H4.ik([5, -5, -30, np.pi / 6])
    res = H4.fk(q, limits=True)
    assert res.count == 2
    th = res.poses[:, 3]
    good = int(np.argmin(np.abs(th - np.pi / 6)))
    assert res.realizable[good] and not res.realizable[1 - good]
    bad = H4.check_limits(res.poses[1 - good], q=q)
    assert bad.failed() == ["parallelogram_ok"]  # only the parallelograms interfere
    assert H4.check_limits(res.poses[good], q=q).failed() == []
    only = H4.fk(q, realizable=True)
    assert only.count == 1
    np.testing.assert_allclose(only.poses[0], [5, -5, -30, np.pi / 6], atol=1e-9)
    batch = H4.fk(np.stack([q, q]), limits=True)
    assert batch.realizable.sum() == 2


def test_cross_area_scan_metrics_equal_direct_calls():
    P = pk.fast_2001_trajectory(np.linspace(0, 200, 9))
    res = pk.scan(FAST, P, metrics=["feasible", "min_tension", "catenary_error"], progress=False)
    ff = FAST.force_feasibility(P)
    np.testing.assert_array_equal(res["feasible"], np.asarray(ff.feasible, float))
    np.testing.assert_array_equal(res["min_tension"], np.min(ff.tensions, axis=1))
    st = FAST.catenary_statics(P)
    np.testing.assert_array_equal(res["catenary_error"], np.max(np.abs(st.delta), axis=1))
    Q = np.array([[0, 0, -42, 0.0], [2, -1, -40, 0.3]])
    r = pk.scan(H4, Q, metrics=["lcaa_sigma", "det_js", "limits_ok"], progress=False)
    np.testing.assert_array_equal(r["lcaa_sigma"], H4.lcaa(Q).sigma)
    np.testing.assert_array_equal(r["det_js"], H4.singularities(Q).det)
    np.testing.assert_array_equal(r["limits_ok"], np.asarray(H4.check_limits(Q).ok, float))


def test_sag_model_uses_rust_statics_and_matches_reference():
    P = pk.fast_2001_trajectory(np.array([0.0, 100.0, 200.0]))
    delta, status, source = accuracy.sag_length_offset(FAST, P)
    assert source == "parakin catenary_statics"
    ref = refcat.catenary_statics(FAST.base, FAST.platform, FAST.mass, FAST.cable_mass * FAST.g, P, g=FAST.g)
    np.testing.assert_allclose(delta, np.atleast_2d(ref.delta), rtol=1e-8, atol=1e-9)
    assert (status == 0).all()
    np.testing.assert_allclose(delta[0], 0.439, atol=5e-4)  # 0.44 m at home (derivation note)
