"""Dense workspace scans (pk.scan, pk.grid, find_singularity): against the numpy reference
implementations, reductions against numpy on the full output, determinism, interrupts,
persistence, Dask, pickling, bad input."""

import pickle

import numpy as np
import pytest

import parakin as pk
from parakin import errors as E
from reference import cable_singularity as cs
from reference import kinematics as ref
from parakin.scans import NOT_EVALUATED, load_scan

CR = pk.CableRobot.fast_2001()
H4 = pk.H4.chapter_example()
H4ARGS = (H4.h, H4.d, H4.rail_origins, H4.rail_dirs, H4.rod_lengths)
WIDE = cs.fast_workspace_box("wide")


def _wide_poses(n, seed=0):
    rng = np.random.default_rng(seed)
    return rng.uniform(WIDE[0], WIDE[1], (n, 6))


def test_cable_metrics_match_the_numpy_reference():
    P = _wide_poses(300)
    P[7, 0] = np.nan
    res = pk.scan(CR, P, metrics=["det", "sigma_min", "sigma_max", "cond", "det_j2", "min_length", "max_length",
                                  "reachable"], progress=False)
    ok = np.ones(len(P), bool)
    ok[7] = False
    jm = cs.jacobian_metrics(CR.base, CR.platform, P[ok])
    np.testing.assert_allclose(res["det"][ok], jm.det, rtol=1e-10)
    np.testing.assert_allclose(res["sigma_min"][ok], jm.sigma_min, rtol=1e-10)
    np.testing.assert_allclose(res["sigma_max"][ok], jm.sigma_max, rtol=1e-12)
    np.testing.assert_allclose(res["cond"][ok], jm.condition, rtol=1e-9)
    np.testing.assert_allclose(res["det_j2"][ok], cs.det_j2_eq39(CR.base, CR.platform, P[ok]), rtol=1e-9)
    L = ref.cable_ik(CR.base, CR.platform, P[ok])[0]
    np.testing.assert_allclose(res["min_length"][ok], L.min(axis=1), rtol=1e-14)
    np.testing.assert_allclose(res["max_length"][ok], L.max(axis=1), rtol=1e-14)
    assert res.status[7] == pk.Status.INVALID_INPUT and np.isnan(res["det"][7]) and res["reachable"][7] == 0
    assert np.all(res.status[ok] == 0) and np.all(res["reachable"][ok] == 1)
    assert res.shape == (300,) and res.complete and res.n_evaluated == 300


def _near_singular_poses(count, seed=3):
    """FAST poses next to the Fichter-type singularity near alpha = pi/2: det (numpy) bisected
    along alpha in [1.2, 1.9] (det changes sign there) from random positions, to ~1e-9 rad."""
    rng = np.random.default_rng(seed)

    def det(p):
        return np.linalg.det(ref.cable_jacobian(CR.base, CR.platform, p[None])[0])

    near = []
    for _ in range(count):
        base = np.r_[rng.uniform(-20, 20, 2), rng.uniform(-170, -130), 0.0, rng.uniform(-0.05, 0.05, 2)]
        a, b = base.copy(), base.copy()
        a[3], b[3] = 1.2, 1.9
        da = det(a)
        assert da * det(b) < 0
        for _ in range(30):
            m = 0.5 * (a + b)
            dm = det(m)
            if dm * da > 0:
                a, da = m, dm
            else:
                b = m
        near.append(0.5 * (a + b))
    return np.array(near)


def test_sigma_min_matches_numpy_svd_on_random_and_near_singular_poses():
    # oracle: numpy's SVD of the reference Jacobian (shares no code with the Jacobi kernel)
    P = _wide_poses(2000, seed=5)
    J = ref.cable_jacobian(CR.base, CR.platform, P)
    sv = np.linalg.svd(J, compute_uv=False)
    res = pk.scan(CR, P, metrics=["det", "sigma_min", "sigma_max"], progress=False, threads=1)
    # numpy's sigma_min carries ~eps*sigma_max absolute error: compare where that is below 1e-13 relative
    good = sv[:, 0] / sv[:, -1] < 1e3
    assert good.sum() > 1000
    np.testing.assert_allclose(res["sigma_min"][good], sv[good, -1], rtol=1e-12)
    np.testing.assert_allclose(res["sigma_max"], sv[:, 0], rtol=1e-12)
    near = _near_singular_poses(12)
    Jn = ref.cable_jacobian(CR.base, CR.platform, near)
    svn = np.linalg.svd(Jn, compute_uv=False)
    rn = pk.scan(CR, near, metrics=["sigma_min"], progress=False, threads=2)
    assert np.all(svn[:, -1] < 1e-6 * svn[:, 0])
    # both sides are accurate to ~eps * sigma_max absolutely (the matrices differ by rounding)
    np.testing.assert_allclose(rn["sigma_min"], svn[:, -1], rtol=0, atol=1e-13 * svn[:, 0].max())
    np.testing.assert_array_equal(rn["sigma_min"], pk.scan(CR, near, metrics=["sigma_min"], progress=False,
                                                           threads=1)["sigma_min"])


def test_sigma_after_the_tiny_rotation_stop_matches_an_independent_svd():
    # at most of the benchmark's poses the four-lane Jacobi ends on a sweep of tiny
    # rotations instead of a checking sweep (rust/scan/sigma.rs): its singular values keep
    # the accuracy of a converged sweep. Oracles: numpy's SVD (LAPACK) of the reference
    # Jacobian, and mpmath's SVD at 40 digits where numpy's eps*sigma_max absolute error is
    # too coarse (badly scaled robot, near-singular poses); neither shares code with the kernel
    mpmath = pytest.importorskip("mpmath")
    rng = np.random.default_rng(17)
    P = rng.uniform([-50, -50, -200, -0.3, -0.3, -0.3], [50, 50, -100, 0.3, 0.3, 0.3], (1000, 6))
    sv = np.linalg.svd(ref.cable_jacobian(CR.base, CR.platform, P), compute_uv=False)
    res = pk.scan(CR, P, metrics=["det", "sigma_min", "sigma_max", "cond"], progress=False, threads=1)
    assert (sv[:, 0] / sv[:, -1]).max() < 1e3
    np.testing.assert_allclose(res["sigma_min"], sv[:, -1], rtol=1e-12)
    np.testing.assert_allclose(res["sigma_max"], sv[:, 0], rtol=1e-12)
    np.testing.assert_allclose(res["cond"], sv[:, 0] / sv[:, -1], rtol=2e-12)

    def mp_sv(j):
        with mpmath.workdps(40):
            s = mpmath.svd_r(mpmath.matrix(j.tolist()), compute_uv=False)
            return np.array([float(s[i]) for i in range(s.rows)])

    # badly scaled: the platform shrunk 1e6 times, the rotation columns ~1e-6 of the
    # translation ones (cond > 1e5, but well conditioned up to a column scaling: there the
    # Jacobi is accurate relatively, numpy only to eps*sigma_max)
    small = pk.CableRobot(CR.base, CR.platform * 1e-6, mass=CR.mass)
    ps = P[:40]
    want = np.array([mp_sv(j) for j in ref.cable_jacobian(small.base, small.platform, ps)])
    assert np.all(want.max(1) / want.min(1) > 1e5)
    rs = pk.scan(small, ps, metrics=["sigma_min", "sigma_max"], progress=False, threads=1)
    np.testing.assert_allclose(rs["sigma_min"], want.min(1), rtol=1e-12)
    np.testing.assert_allclose(rs["sigma_max"], want.max(1), rtol=1e-12)
    # near singular (sigma_min ~1e-9 sigma_max): to 1e-13 sigma_max absolutely
    near = _near_singular_poses(8, seed=8)
    wn = np.array([mp_sv(j) for j in ref.cable_jacobian(CR.base, CR.platform, near)])
    assert np.all(wn.min(1) < 1e-6 * wn.max(1))
    rn = pk.scan(CR, near, metrics=["det", "sigma_min"], progress=False, threads=1)
    np.testing.assert_allclose(rn["sigma_min"], wn.min(1), rtol=0, atol=1e-13 * wn.max())


def test_fast_trajectory_det_is_positive_with_the_documented_minimum():
    # docs/derivations/singularity.md §3: det J along t in [0, 200 s] is 31.18 ... 34.63 m³,
    # minimum at t = 200 s (Su et al. Fig. 6 / "det J2 > 0 along the trajectory").
    t = np.linspace(0, 200, 401)
    res = pk.scan(CR, pk.fast_2001_trajectory(t), metrics=["det"], progress=False)
    d = res["det"]
    assert np.all(d > 0)
    assert d.argmin() == 400 and abs(d.min() - 31.18) < 0.01 and abs(d.max() - 34.625) < 0.01


def test_grid_axes_order_and_base():
    xs, ys = np.linspace(-40, 40, 9), np.linspace(-30, 30, 7)
    base = np.array([0, 0, -160, 0.05, -0.02, 0.1])
    g = pk.grid(CR, y=ys, x=xs, base=base)
    res = pk.scan(CR, g, metrics=["det", "sigma_min"], progress=False, chunk_size=10)
    assert res["det"].shape == (7, 9) and list(res.axes) == ["y", "x"]
    Y, X = np.meshgrid(ys, xs, indexing="ij")
    P = np.tile(base, (63, 1))
    P[:, 0], P[:, 1] = X.ravel(), Y.ravel()
    np.testing.assert_allclose(res["det"].ravel(), np.linalg.det(ref.cable_jacobian(CR.base, CR.platform, P)),
                               rtol=1e-10)
    np.testing.assert_array_equal(res.pose((2, 3)), P[2 * 9 + 3])
    # a dict of axes works the same way (others at robot.home)
    r2 = pk.scan(CR, {"alpha": [0.0, np.pi / 2]}, metrics=["det"], progress=False)
    assert r2["det"].shape == (2,) and abs(r2["det"][1]) < 1e-9 * r2["det"][0]  # Fichter singularity


def test_h4_metrics_match_the_reference():
    g = pk.grid(H4, x=np.linspace(-30, 30, 25), y=np.linspace(-30, 30, 21), theta=np.linspace(-1, 1, 5))
    res = pk.scan(H4, g, metrics=["det", "det_jx", "cond", "sigma_min", "reachable"], progress=False)
    P = g.poses()
    q = ref.h4_ik(*H4ARGS, P)
    reach = ~np.isnan(q).any(axis=1)
    assert 0.2 < reach.mean() < 0.95
    np.testing.assert_array_equal(res["reachable"].ravel(), reach.astype(float))
    assert np.all(res.status.ravel()[~reach] == pk.Status.UNREACHABLE)
    Ji = ref.h4_inverse_jacobian(*H4ARGS, P[reach])
    np.testing.assert_allclose(res["det"].ravel()[reach], np.linalg.det(Ji), rtol=1e-9, atol=1e-12)
    jx = ref.h4_jacobians(*H4ARGS, P[reach])[1]
    np.testing.assert_allclose(res["det_jx"].ravel()[reach], np.linalg.det(jx), rtol=1e-9, atol=1e-9)
    np.testing.assert_allclose(res["cond"].ravel()[reach], np.linalg.cond(Ji), rtol=1e-8)
    assert np.all(np.isnan(res["det"].ravel()[~reach]))
    # the origin: J⁻¹ of §3.4 (4th column sign per the definition) has det 48 (numpy)
    printed = np.array([[-1, -1, 1, 6], [-1, 1, 1, -6], [0, 1, 1, 6], [1, 0, 1, 0.0]])
    assert pk.scan(H4, H4.home, metrics=["det"], progress=False)["det"][0] == pytest.approx(np.linalg.det(printed),
                                                                                          rel=1e-12)


def test_threads_and_chunking_do_not_change_values():
    P = _wide_poses(5000, seed=3)
    a = pk.scan(CR, P, metrics=["det", "sigma_min"], threads=1, chunk_size=1000, progress=False)
    b = pk.scan(CR, P, metrics=["det", "sigma_min"], threads=2, chunk_size=777, progress=False)
    for m in ("det", "sigma_min"):
        assert a[m].tobytes() == b[m].tobytes()
    g = pk.grid(H4, x=np.linspace(-30, 30, 61), y=np.linspace(-30, 30, 61), theta=[-0.5, 0.0, 0.5])
    r1 = pk.scan(H4, g, metrics=["det", "cond"], reduce="min", threads=1, chunk_size=3000, progress=False)
    r2 = pk.scan(H4, g, metrics=["det", "cond"], reduce="min", threads=2, chunk_size=3000, progress=False)
    for m in ("det", "cond"):
        for f in ("min", "argmin", "max", "argmax", "mean", "count"):
            assert np.asarray(getattr(r1[m], f)).tobytes() == np.asarray(getattr(r2[m], f)).tobytes(), (m, f)
    assert r1["det"].mean == r2["det"].mean and r1["cond"].argmax == r2["cond"].argmax


@pytest.mark.parametrize("chunk", [997, 100_000])
def test_reductions_match_numpy_on_the_full_output(chunk):
    g = pk.grid(H4, x=np.linspace(-35, 35, 71), y=np.linspace(-35, 35, 51), theta=[-0.8, 0.3])
    full = pk.scan(H4, g, metrics=["det", "sigma_min"], progress=False)
    bins = np.linspace(-50, 50, 11)
    red = pk.scan(H4, g, metrics=["det", "sigma_min"], reduce={"det": ["min", ("hist", bins)], "sigma_min": "max"},
                  chunk_size=chunk, progress=False)
    assert red.status is None and red["det"].hist is not None
    for m in ("det", "sigma_min"):
        v = full[m].ravel()
        s = red[m]
        assert s.min == np.nanmin(v) and s.argmin == np.nanargmin(v)
        assert s.max == np.nanmax(v) and s.argmax == np.nanargmax(v)
        assert s.count == np.count_nonzero(~np.isnan(v))
        assert s.mean == pytest.approx(np.nanmean(v), rel=1e-12)
        np.testing.assert_array_equal(s.argmin_pose, g.pose(int(np.nanargmin(v))))
        assert s.argmin_index == np.unravel_index(np.nanargmin(v), g.shape)
    np.testing.assert_array_equal(red["det"].hist, np.histogram(full["det"][~np.isnan(full["det"])], bins)[0])
    np.testing.assert_array_equal(red.status_counts, np.bincount(full.status.ravel(), minlength=8)[:8])


@pytest.mark.parametrize("chunk", [997, 1 << 20])
def test_status_counts_of_a_full_scan_count_every_code(chunk):
    # a grid reaching outside the H4's workspace: OK and failed poses in every chunk
    g = pk.grid(H4, x=np.linspace(-400, 400, 61), y=np.linspace(-400, 400, 41), theta=[-0.8, 0.3])
    full = pk.scan(H4, g, metrics=["det"], chunk_size=chunk, progress=False)
    want = np.bincount(full.status.ravel().astype(np.int64), minlength=8)
    assert want[0] > 0 and want[1:].sum() > 0
    np.testing.assert_array_equal(full.status_counts, want)


def test_python_metrics_inline_and_registered():
    P = _wide_poses(700, seed=5)

    def cond_np(poses):
        return np.linalg.cond(CR.jacobian(poses))

    def flagged(poses):  # a metric with its own status: "out of bounds" where x > 0
        v = poses[:, 0] ** 2
        return v, np.where(poses[:, 0] > 0, pk.Status.OUT_OF_BOUNDS, 0).astype(np.uint8)

    res = pk.scan(CR, P, metrics=["cond", ("cond_np", cond_np), flagged], chunk_size=256, progress=False)
    np.testing.assert_allclose(res["cond_np"], res["cond"], rtol=1e-9)
    np.testing.assert_array_equal(res["flagged"], P[:, 0] ** 2)
    np.testing.assert_array_equal(res.status == pk.Status.OUT_OF_BOUNDS, P[:, 0] > 0)
    pk.register_metric("test_height", "any", fn=lambda robot, poses: poses[:, 2] - robot.home[2], overwrite=True)
    r = pk.scan(H4, np.c_[np.zeros((4, 2)), [-40, -41, -42, -43], np.zeros(4)], metrics=["test_height"],
                reduce={"test_height": "min"}, progress=False)
    assert r["test_height"].min == -1.0 and r["test_height"].argmin == 3 and r["test_height"].max == 2.0
    with pytest.raises(E.InputError):
        pk.register_metric("test_height", "h4", fn=lambda r, p: p[:, 0])
    with pytest.raises(E.InputError):
        pk.scan(CR, P, metrics=[("bad", lambda p: p[:3, 0])], progress=False)


def test_keyboard_interrupt_returns_a_flagged_partial_result():
    P = _wide_poses(1000, seed=7)
    calls = []

    def progress(done, total):
        calls.append((done, total))
        if len(calls) == 3:
            raise KeyboardInterrupt

    res = pk.scan(CR, P, metrics=["det"], chunk_size=100, progress=progress)
    assert not res.complete and res.n_evaluated == 300 and calls[-1] == (300, 1000)
    full = pk.scan(CR, P, metrics=["det"], progress=False)
    np.testing.assert_array_equal(res["det"][:300], full["det"][:300])
    assert np.all(np.isnan(res["det"][300:])) and np.all(res.status[300:] == NOT_EVALUATED)
    assert res.evaluated.sum() == 300
    calls.clear()
    red = pk.scan(CR, P, metrics=["det"], reduce="min", chunk_size=100, progress=progress)
    assert not red.complete and red.n_evaluated == 300 and red["det"].min == full["det"][:300].min()
    assert red.status_counts.sum() == 300


def test_ctrl_c_inside_a_reduced_chunk_keeps_its_finished_prefix():
    """Ctrl-C inside one big chunk threw the chunk's finished work away (n_evaluated 0
    after seconds of work): the kernel's partial reduction of the chunk is kept."""
    import _thread
    import threading

    h4 = pk.H4.chapter_example()
    g = pk.grid(h4, x=np.linspace(-8, 8, 400), y=np.linspace(-8, 8, 400), theta=np.linspace(-0.5, 0.5, 400))
    # the setup of a scan takes milliseconds; the first chunk (1.7e7 poses) takes seconds
    timer = threading.Timer(1.0, _thread.interrupt_main)
    timer.start()
    try:
        res = pk.scan(h4, g, ["det_inv"], reduce="summary", chunk_size=2**24, progress=False, threads=2)
    finally:
        timer.join()
    k = res.n_evaluated
    assert not res.complete and 0 < k < 2**24, k  # inside the first chunk
    assert res.status_counts.sum() == k
    # the kept reduction is that of the first k poses (numpy on their full output)
    P = g.poses(0, k)
    ref = pk.scan(h4, P, ["det_inv"], progress=False)
    v = ref["det_inv"]
    ok = ~np.isnan(v)
    assert ok.any()
    assert res["det_inv"].count == ok.sum() and res["det_inv"].min == v[ok].min() and res["det_inv"].max == v[ok].max()


def test_ctrl_c_inside_a_full_output_chunk_keeps_its_finished_prefix():
    """The same for a scan that keeps every value: Ctrl-C inside one big chunk kept
    nothing of it; now the chunk's evaluated prefix lands in the result."""
    import _thread
    import threading

    h4 = pk.H4.chapter_example()
    # the first chunk (2**24 poses) takes ~1.6 s on two idle cores: the signal at 0.5 s
    # lands inside it (the scan's set-up takes milliseconds)
    g = pk.grid(h4, x=np.linspace(-8, 8, 300), y=np.linspace(-8, 8, 300), theta=np.linspace(-0.5, 0.5, 200))
    timer = threading.Timer(0.5, _thread.interrupt_main)
    timer.start()
    try:
        res = pk.scan(h4, g, ["det_inv"], chunk_size=2**24, progress=False, threads=2)
    finally:
        timer.join()
    k = res.n_evaluated
    assert not res.complete and 0 < k < 2**24, k  # inside the first chunk
    ev = res.evaluated.reshape(-1)
    assert ev[:k].all() and not ev[k:].any()
    st = res.status.reshape(-1)
    v = res["det_inv"].reshape(-1)
    assert np.all(st[k:] == NOT_EVALUATED) and np.all(np.isnan(v[k:]))
    assert res.status_counts.sum() == k
    # the kept values are those of a scan of the first k poses
    idx = np.arange(0, k, max(1, k // 2000))
    ref = pk.scan(h4, g.poses(0, k)[idx], ["det_inv"], progress=False)
    np.testing.assert_array_equal(v[idx], ref["det_inv"])
    np.testing.assert_array_equal(st[idx], ref.status)


def test_xarray_and_save_round_trip(tmp_path):
    g = pk.grid(CR, x=np.linspace(-5, 5, 4), gamma=np.linspace(-0.1, 0.1, 3))
    res = pk.scan(CR, g, metrics=["det", "sigma_min"], reduce={"sigma_min": ("hist", [0, 0.5, 1, 2])}, progress=False)
    ds = res.to_xarray()
    assert ds["det"].dims == ("x", "gamma") and ds["det"].shape == (4, 3)
    np.testing.assert_array_equal(ds["x"].values, g.axes[0])
    np.testing.assert_array_equal(ds["det"].values, res["det"])
    assert ds.attrs["sigma_min_count"] == 12
    res.save(tmp_path / "s.npz")
    back = load_scan(tmp_path / "s.npz")
    np.testing.assert_array_equal(back["det"], res["det"])
    np.testing.assert_array_equal(back.status, res.status)
    assert back["sigma_min"].min == res["sigma_min"].min and list(back.axes) == ["x", "gamma"]
    np.testing.assert_array_equal(back["sigma_min"].hist, res["sigma_min"].hist)
    np.testing.assert_array_equal(back["sigma_min"].argmin_pose, res["sigma_min"].argmin_pose)
    pytest.importorskip("scipy")
    try:
        res.save(tmp_path / "s.nc")
    except (ValueError, ImportError) as exc:  # no netCDF engine installed
        pytest.skip(f"no netCDF engine: {exc}")
    import xarray as xr

    with xr.open_dataset(tmp_path / "s.nc") as d2:
        np.testing.assert_array_equal(d2["det"].values, res["det"])


def test_robots_pickle():
    for r in (CR, H4, pk.CableRobot(CR.base, CR.platform, mass=3.0, ea=1e6, f_max=1e5, name="c")):
        b = pickle.loads(pickle.dumps(r))
        assert type(b) is type(r) and b.to_dict() == r.to_dict()
        pose = r.home
        assert b.ik(pose).tobytes() == r.ik(pose).tobytes()


def test_bad_input_is_reported_clearly():
    with pytest.raises(E.InputError, match="unknown scan metric"):
        pk.scan(CR, CR.home, metrics=["nope"], progress=False)
    with pytest.raises(E.InputError, match=r"\(N, 6\)"):
        pk.scan(CR, np.zeros((3, 4)), progress=False)
    with pytest.raises(E.InputError, match="coordinate"):
        pk.grid(CR, theta=[0.0])
    with pytest.raises(E.InputError, match="non-finite"):
        pk.grid(CR, x=[0.0, np.nan])
    with pytest.raises(E.InputError, match="bins"):
        pk.scan(CR, CR.home, reduce={"det": ("hist", [1.0, 0.0])}, progress=False)
    with pytest.raises(E.InputError, match="reducer"):
        pk.scan(CR, CR.home, reduce={"det": "median"}, progress=False)
    with pytest.raises(E.InputError, match="not one of"):
        pk.scan(CR, CR.home, metrics=["det"], reduce={"cond": "min"}, progress=False)
    with pytest.raises(E.InputError, match="chunk_size"):
        pk.scan(CR, CR.home, chunk_size=0, progress=False)
    base = np.r_[CR.base, [[0.0, 300.0, 10.0]]]
    plat = np.r_[CR.platform, [[0.0, 1.0, 1.0]]]
    c7 = pk.CableRobot(base, plat, mass=1.0, home=CR.home)
    with pytest.raises(E.InputError, match="6 cables"):
        pk.scan(c7, c7.home, metrics=["det"], progress=False)
    r7 = pk.scan(c7, c7.home, metrics=["sigma_min"], progress=False)
    assert r7["sigma_min"][0] > 0
    with pytest.raises(E.InputError, match="box_hi"):
        pk.find_singularity(CR, CR.home, CR.home - 1)
    with pytest.raises(E.InputError, match="metric"):
        pk.find_singularity(CR, CR.home - 1, CR.home + 1, metric="no_such")


def test_find_singularity_at_the_fichter_pose_validated_by_a_dense_scan():
    # A box around the Fichter singularity (α = 90°, semi-regular 6-6): det changes sign
    # inside it (dense scan), so min |det| = 0; the search must get (near) zero.
    lo = np.array([-5, -5, -155, 1.3, -0.05, -0.05])
    hi = np.array([5, 5, -145, 1.8, 0.05, 0.05])
    dense = pk.scan(CR, pk.grid(CR, {n: np.linspace(a, b, 5) for n, a, b in
                                     zip(("x", "y", "z", "alpha", "beta", "gamma"), lo, hi)}),
                    metrics=["det"], reduce="min", progress=False)
    assert dense["det"].min < 0 < dense["det"].max
    scale = max(-dense["det"].min, dense["det"].max)
    for method in ("grid+local", "de"):
        r = pk.find_singularity(CR, lo, hi, metric="det", method=method, seed=1, n_grid=729, maxiter=600)
        assert np.all(r.pose >= lo) and np.all(r.pose <= hi)
        assert r.value < 1e-6 * scale, (method, r.value)
        assert abs(np.linalg.det(ref.cable_jacobian(CR.base, CR.platform, r.pose))) == pytest.approx(r.value,
                                                                                                    abs=1e-12)
        assert r.evaluations > 100
    s = pk.find_singularity(CR, lo, hi, metric="sigma_min", n_grid=729, maxiter=600)
    assert s.value < 1e-6


def test_find_singularity_without_a_singularity_matches_the_dense_minimum():
    # Tracking box: det J > 0 with its minimum 30.76 m³ at a corner (derivation notes §3).
    lo, hi = cs.fast_workspace_box("tracking")
    dense = pk.scan(CR, pk.grid(CR, {n: np.linspace(a, b, 4) for n, a, b in
                                     zip(("x", "y", "z", "alpha", "beta", "gamma"), lo, hi)}),
                    metrics=["det"], reduce="min", progress=False)
    r = pk.find_singularity(CR, lo, hi, metric="det", n_grid=729, maxiter=400)
    assert r.value <= dense["det"].min + 1e-9
    assert r.value == pytest.approx(30.76, abs=0.01)
    ref_v, _ = cs.workspace_minimum(lambda P: np.linalg.det(ref.cable_jacobian(CR.base, CR.platform, P)), lo, hi,
                                    n=256, n_refine=1)
    assert r.value <= ref_v + 1e-9


def test_plots_scan(tmp_path):
    import matplotlib

    matplotlib.use("Agg")
    from parakin.report.plots import scan as plots_scan

    t = np.linspace(0, 200, 21)
    res = pk.scan(CR, pk.fast_2001_trajectory(t), metrics=["det"], progress=False)
    fig, ax = plots_scan.plot_trajectory_metric(t, res["det"])
    np.testing.assert_array_equal(ax.lines[0].get_ydata(), res["det"])
    g = pk.grid(H4, x=np.linspace(-20, 20, 11), y=np.linspace(-20, 20, 9))
    r2 = pk.scan(H4, g, metrics=["det"], progress=False)
    fig2, ax2 = plots_scan.plot_slice(r2, "det")
    arr = ax2.collections[0].get_array()
    np.testing.assert_array_equal(np.ma.filled(arr, np.nan).reshape(9, 11), r2["det"].T)
    fig2.savefig(tmp_path / "s.png")
    with pytest.raises(ValueError):
        plots_scan.plot_slice(res, "det")


@pytest.mark.timeout(240)
def test_dask_local_cluster_gives_bitwise_identical_results():
    distributed = pytest.importorskip("distributed")
    g = pk.grid(CR, x=np.linspace(-60, 60, 41), alpha=np.linspace(-0.4, 0.4, 31), gamma=[0.0, 0.2])
    P = _wide_poses(3000, seed=11)
    local_full = pk.scan(CR, g, metrics=["det", "sigma_min"], chunk_size=500, progress=False)
    local_red = pk.scan(CR, P, metrics=["det", "cond"], reduce={"det": ("hist", np.linspace(-40, 40, 9)),
                                                               "cond": "max"}, chunk_size=400, progress=False)
    local_py = pk.scan(H4, H4.home + np.zeros((50, 4)), metrics=["det", ("z2", lambda p: p[:, 2] ** 2)],
                       chunk_size=20, progress=False)
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as lc, \
            distributed.Client(lc) as client:
        d_full = pk.scan(CR, g, metrics=["det", "sigma_min"], chunk_size=500, progress=False, client=client)
        d_red = pk.scan(CR, P, metrics=["det", "cond"], reduce={"det": ("hist", np.linspace(-40, 40, 9)),
                                                               "cond": "max"}, chunk_size=400, progress=False,
                        client=client)
        d_py = pk.scan(H4, H4.home + np.zeros((50, 4)), metrics=["det", ("z2", lambda p: p[:, 2] ** 2)],
                       chunk_size=20, progress=False, client=client)
    for m in ("det", "sigma_min"):
        assert d_full[m].tobytes() == local_full[m].tobytes()
    assert d_full.status.tobytes() == local_full.status.tobytes() and d_full.complete
    for m in ("det", "cond"):
        a, b = d_red[m], local_red[m]
        assert (a.min, a.argmin, a.max, a.argmax, a.mean, a.count) == (b.min, b.argmin, b.max, b.argmax, b.mean,
                                                                       b.count)
    np.testing.assert_array_equal(d_red["det"].hist, local_red["det"].hist)
    assert d_py["z2"].tobytes() == local_py["z2"].tobytes() and d_py["det"].tobytes() == local_py["det"].tobytes()
