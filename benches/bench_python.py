"""Python-side benchmarks: parakin (Rust) against the numpy/scipy way, side by side in one run.

    python benches/bench_python.py [--n 100000] [--repeat 5] [--only kinematics]

Prints, per workload, the best-of-``repeat`` wall time of each implementation and the
ratio. The first two groups (``goals``, ``latency``) are the rows of the performance table
of the Rust-core issue with their goals and verdicts; the others are per-area details. Threads: "1 thread" runs parakin with ``threads=1``; "2 threads" with ``threads=2``.
numpy runs vectorised with one BLAS thread (set before numpy is imported, unless the
environment sets it): BLAS does not thread these batches of small matrices, and idle BLAS
workers spinning after a baseline would take the second core from parakin's 2-thread runs.
Other benchmark groups register themselves in ``BENCHES`` (see the bottom of the file).
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

# BLAS worker threads (numpy's and scipy's OpenBLAS) spin for a while after each call of a
# baseline and then compete with parakin's second thread on a 2-core machine: the
# baselines here are batches of small matrices that BLAS does not thread anyway
for _v in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_v, "1")

import numpy as np  # noqa: E402

import parakin as pk  # noqa: E402

# the numpy baselines are the test oracles (tests/reference), not shipped with the package
sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
from reference import kinematics as ref  # noqa: E402


def best(fn, repeat):
    ts = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        ts.append(time.perf_counter() - t0)
    return min(ts)


def report(name, t_ref, t_1, t_2, n):
    print(f"{name:<34} numpy {t_ref * 1e3:9.2f} ms | parakin 1 thread {t_1 * 1e3:8.2f} ms "
          f"({t_ref / t_1:6.1f}x) | 2 threads {t_2 * 1e3:8.2f} ms ({t_ref / t_2:6.1f}x, "
          f"{t_1 / t_2:4.2f}x over 1)   [N={n}]")


def bench_kinematics(n, repeat):
    rng = np.random.default_rng(0)
    cr = pk.CableRobot.fast_2001()
    P = rng.uniform([-50, -50, -200, -0.3, -0.3, -0.3], [50, 50, -100, 0.3, 0.3, 0.3], (n, 6))
    base, plat = cr.base, cr.platform

    def np_ik_jac():
        L, U, _ = ref.cable_ik(base, plat, P)
        return L, ref.cable_jacobian(base, plat, P)

    def pk_ik_jac(t):
        return cr.ik_jacobian(P, threads=t)

    np.testing.assert_allclose(np_ik_jac()[1], pk_ik_jac(1)[1], atol=1e-12)
    report("cable IK + Jacobian (FAST)", best(np_ik_jac, repeat), best(lambda: pk_ik_jac(1), repeat),
           best(lambda: pk_ik_jac(2), repeat), n)

    h4 = pk.H4.chapter_example()
    Q = rng.uniform([-10, -10, -60, -1], [10, 10, -20, 1], (n, 4))
    args = (h4.h, h4.d, h4.rail_origins, h4.rail_dirs, h4.rod_lengths)
    report("H4 IK (chapter)", best(lambda: ref.h4_ik(*args, Q), repeat), best(lambda: h4.ik(Q, threads=1), repeat),
           best(lambda: h4.ik(Q, threads=2), repeat), n)
    report("H4 inverse Jacobian (chapter)", best(lambda: ref.h4_inverse_jacobian(*args, Q), repeat),
           best(lambda: h4.inverse_jacobian(Q, threads=1), repeat),
           best(lambda: h4.inverse_jacobian(Q, threads=2), repeat), n)



# --- area: fk ---

# --- area: statics ---
def bench_statics(n, repeat):
    """Catenary platform statics (m = 6, FAST) per pose: parakin (Rust Newton) against the
    reference numpy/scipy Newton solver (reference.catenary), same poses."""
    from reference import catenary as cref

    cr = pk.CableRobot.fast_2001()
    base, plat, mass, q = cref.fast_2001_geometry()
    n_ref = min(n, 200)                      # the reference loops in Python: keep it short
    t = np.linspace(0.0, 200.0, n_ref)
    P = pk.fast_2001_trajectory(t)
    ref = cref.catenary_statics(base, plat, mass, q, P)
    np.testing.assert_allclose(cr.catenary_statics(P, threads=1).H, ref.H, rtol=1e-9)
    rep = max(1, min(repeat, 2))
    t_ref = best(lambda: cref.catenary_statics(base, plat, mass, q, P), rep)
    report("catenary statics, Newton (FAST traj.)", t_ref, best(lambda: cr.catenary_statics(P, threads=1), repeat),
           best(lambda: cr.catenary_statics(P, threads=2), repeat), n_ref)
    report("  ... warm-started (chunks of 256)", t_ref,
           best(lambda: cr.catenary_statics(P, threads=1, warm_start=True), repeat),
           best(lambda: cr.catenary_statics(P, threads=2, warm_start=True), repeat), n_ref)
    t_fp = best(lambda: cref.catenary_statics(base, plat, mass, q, P, method="fixed_point"), rep)
    report("catenary statics, paper fixed point", t_fp,
           best(lambda: cr.catenary_statics(P, method="paper", threads=1), repeat),
           best(lambda: cr.catenary_statics(P, method="paper", threads=2), repeat), n_ref)
    ea = 1e8
    cre = pk.CableRobot(base, plat, mass, cable_mass=6.28, ea=ea, home=cref.FAST_HOME_POSE)
    Pe = P[:: max(1, n_ref // 50)]
    t_e = best(lambda: cref.catenary_statics(base, plat, mass, q, Pe, EA=ea), rep)
    report("elastic catenary statics, Newton", t_e, best(lambda: cre.catenary_statics(Pe, threads=1), repeat),
           best(lambda: cre.catenary_statics(Pe, threads=2), repeat), len(Pe))
    # large batch: throughput of parakin alone
    Pn = pk.fast_2001_trajectory(np.linspace(0.0, 200.0, n))
    t1 = best(lambda: cr.catenary_statics(Pn, threads=1), repeat)
    t2 = best(lambda: cr.catenary_statics(Pn, threads=2), repeat)
    print(f"{'catenary statics, parakin only':<34} 1 thread {t1 * 1e3:8.2f} ms ({t1 / n * 1e6:.2f} us/pose) | "
          f"2 threads {t2 * 1e3:8.2f} ms ({t2 / n * 1e6:.2f} us/pose)   [N={n}]")


# --- area: forces ---
def bench_forces(n, repeat):
    """NNLS 6x6 / 6x8 batched vs a loop of scipy.optimize.nnls; capacity margin (m = 8) vs
    the vectorised numpy reference; FAST force feasibility vs the reference."""
    from scipy.optimize import nnls as scipy_nnls

    from reference import forces as rf

    rng = np.random.default_rng(0)
    k = min(n, 20_000)
    for cols in (6, 8):
        A = rng.normal(size=(k, 6, cols))
        b = rng.normal(size=(k, 6))

        def loop():
            return [scipy_nnls(A[i], b[i]) for i in range(k)]

        x, rn = pk.nnls(A, b, threads=1)
        ref_rn = np.array([r[1] for r in loop()])
        assert np.allclose(rn, ref_rn, rtol=1e-8, atol=1e-9)
        report(f"NNLS 6x{cols} (vs scipy loop)", best(loop, repeat), best(lambda: pk.nnls(A, b, threads=1), repeat),
               best(lambda: pk.nnls(A, b, threads=2), repeat), k)
    import itertools

    base, plat = [], []
    for sx, sy, sz in itertools.product((-1, 1), repeat=3):
        base.append([2.0 * sx, 2.0 * sy, 2.0 * sz])
        plat.append([-0.15 * sx, 0.10 * sy, 0.05 * sz] if sz > 0 else [0.15 * sx, -0.10 * sy, 0.05 * sz])
    cr = pk.CableRobot(base, plat, 5.0, f_min=10.0, f_max=1000.0)
    kc = min(n, 5_000)
    P = np.c_[rng.uniform(-0.4, 0.4, (kc, 3)), rng.uniform(-0.2, 0.2, (kc, 3))]
    wlo = np.array([-20.0, -20, -80, -2, -2, -2])
    whi = -wlo

    def ref_cm():
        return rf.capacity_margin(ref.cable_jacobian(cr.base, cr.platform, P), cr.f_min, cr.f_max, wlo, whi)

    assert np.allclose(cr.capacity_margin(P, wlo, whi, threads=1), ref_cm(), rtol=1e-8, atol=1e-7)
    report("capacity margin m=8 (vs numpy ref)", best(ref_cm, repeat),
           best(lambda: cr.capacity_margin(P, wlo, whi, threads=1), repeat),
           best(lambda: cr.capacity_margin(P, wlo, whi, threads=2), repeat), kc)
    fast = pk.CableRobot.fast_2001()
    kf = min(n, 2_000)
    FP = pk.fast_2001_trajectory(np.linspace(0, 200, kf))
    wg = rf.gravity_wrench(fast.mass)

    def ref_ff():
        return rf.force_feasibility(ref.cable_jacobian(fast.base, fast.platform, FP), wg)

    report("FAST force feasibility (vs ref)", best(ref_ff, repeat),
           best(lambda: fast.force_feasibility(FP, threads=1), repeat),
           best(lambda: fast.force_feasibility(FP, threads=2), repeat), kf)

# --- area: importers ---

# --- area: singularity ---

# --- area: scan ---
def bench_scan(n, repeat):
    """FAST det / σ_min scan from poses: parakin vs vectorised numpy (IK + Jacobian +
    np.linalg.det / svd), and an H4 det J⁻¹ grid scan reduced to its minimum."""
    from reference import cable_singularity as cs

    rng = np.random.default_rng(0)
    cr = pk.CableRobot.fast_2001()
    lo, hi = cs.fast_workspace_box("wide")
    P = rng.uniform(lo, hi, (n, 6))
    base, plat = cr.base, cr.platform

    def np_det():
        return np.linalg.det(ref.cable_jacobian(base, plat, P))

    def np_det_smin():
        J = ref.cable_jacobian(base, plat, P)
        return np.linalg.det(J), np.linalg.svd(J, compute_uv=False)[:, -1]

    def pk_scan(metrics, t):
        return pk.scan(cr, P, metrics=metrics, threads=t, progress=False, chunk_size=1 << 20)

    np.testing.assert_allclose(pk_scan(["det"], 1)["det"], np_det(), rtol=1e-9)
    report("FAST scan det", best(np_det, repeat), best(lambda: pk_scan(["det"], 1), repeat),
           best(lambda: pk_scan(["det"], 2), repeat), n)
    report("FAST scan det + sigma_min", best(np_det_smin, repeat),
           best(lambda: pk_scan(["det", "sigma_min"], 1), repeat),
           best(lambda: pk_scan(["det", "sigma_min"], 2), repeat), n)
    h4 = pk.H4.chapter_example()
    m = max(2, int(round(n ** (1 / 3))))
    g = pk.grid(h4, x=np.linspace(-30, 30, m), y=np.linspace(-30, 30, m), theta=np.linspace(-1, 1, m))
    args = (h4.h, h4.d, h4.rail_origins, h4.rail_dirs, h4.rod_lengths)

    def np_h4():
        return np.nanmin(np.linalg.det(ref.h4_inverse_jacobian(*args, g.poses())))

    def pk_h4(t):
        return pk.scan(h4, g, metrics=["det"], reduce="min", threads=t, progress=False)["det"].min

    assert abs(np_h4() - pk_h4(1)) <= 1e-9 * abs(np_h4())
    report("H4 det J^-1 grid scan, min", best(np_h4, repeat), best(lambda: pk_h4(1), repeat),
           best(lambda: pk_h4(2), repeat), g.size)


def bench_scan_dask(n, repeat):
    """A Dask LocalCluster scan (2 worker processes x 1 thread) against the local scan on
    2 threads, FAST det reduced to min over an n-pose lazy grid (run once with --n 10000000)."""
    from distributed import Client, LocalCluster

    cr = pk.CableRobot.fast_2001()
    m = max(2, int(round(n ** (1 / 3))))
    g = pk.grid(cr, x=np.linspace(-50, 50, m), y=np.linspace(-50, 50, m), alpha=np.linspace(-0.3, 0.3, m))
    cs = 1 << 18

    def local():
        return pk.scan(cr, g, metrics=["det"], reduce="min", threads=2, chunk_size=cs, progress=False)

    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as lc, \
            Client(lc) as client:
        def dask():
            return pk.scan(cr, g, metrics=["det"], reduce="min", threads=1, chunk_size=cs, progress=False,
                           client=client)

        a, b = local(), dask()
        assert a["det"].min == b["det"].min and a["det"].argmin == b["det"].argmin
        t_local = best(local, repeat)
        t_dask = best(dask, repeat)
    print(f"{'FAST det min, Dask vs local':<34} local 2 threads {t_local:8.3f} s | Dask 2x1 {t_dask:8.3f} s "
          f"({t_dask / t_local:4.2f}x the local time)   [N={g.size}]")


# --- area: accuracy ---


def bench_accuracy(n, repeat):
    """Monte Carlo (exact FK) in Rust vs the reference numpy batched Newton; bound over poses."""
    from reference import accuracy as ra
    from reference import trajectory as rt

    cr = pk.CableRobot.fast_2001()
    base, plat = cr.base, cr.platform
    home = rt.FAST_HOME
    ns = max(1000, n // 10)
    report("cable Monte Carlo, exact FK", best(lambda: ra.monte_carlo_accuracy(base, plat, home, n=ns, method="fk"), repeat),
           best(lambda: cr.monte_carlo_accuracy(home, n=ns, method="fk", threads=1), repeat),
           best(lambda: cr.monte_carlo_accuracy(home, n=ns, method="fk", threads=2), repeat), ns)
    report("cable Monte Carlo, linear", best(lambda: ra.monte_carlo_accuracy(base, plat, home, n=ns), repeat),
           best(lambda: cr.monte_carlo_accuracy(home, n=ns, threads=1), repeat),
           best(lambda: cr.monte_carlo_accuracy(home, n=ns, threads=2), repeat), ns)
    P = rt.fast_2001_trajectory(np.linspace(0, 200, n))
    np.testing.assert_allclose(cr.accuracy_bound(P[:100]).worst, ra.accuracy_bound(base, plat, P[:100]).worst, rtol=1e-9)
    report("Su bound (Eqs. 49-51) over poses", best(lambda: ra.accuracy_bound(base, plat, P), repeat),
           best(lambda: cr.accuracy_bound(P, threads=1), repeat), best(lambda: cr.accuracy_bound(P, threads=2), repeat), n)
    h4 = pk.H4.chapter_example()
    ex = ra.h4_chapter_example()
    hp = np.array([5.0, -5.0, -30.0, np.pi / 6])
    report("H4 Monte Carlo, exact FK", best(lambda: ra.h4_monte_carlo_accuracy(pose=hp, n=ns, sigma_q=0.01 / 3,
                                                                                sigma_M=0.01 / 3, sigma_P=0.01 / 3, **ex), repeat),
           best(lambda: h4.monte_carlo_accuracy(hp, n=ns, threads=1), repeat),
           best(lambda: h4.monte_carlo_accuracy(hp, n=ns, threads=2), repeat), ns)

# --- area: architecture ---
def bench_architecture(n, repeat):
    """H4 physical-limit checks (interference by closed-form segment distances) and the
    architecture conditions: parakin (Rust) against the pure-numpy reference."""
    from dataclasses import replace as _replace

    from reference import h4_architecture as HA

    n = max(1, n // 10)  # the reference check is heavy: 1e4 poses by default
    rng = np.random.default_rng(0)
    h4 = pk.H4.chapter_example()
    params = _replace(HA.chapter_params(), u=h4.u)
    lim = HA.H4Limits()
    P = rng.uniform([-30, -30, -80, -1.2], [30, 30, -10, 1.2], (n, 4))
    mine, theirs = h4.check_limits(P, threads=1), HA.check_limits(params, lim, P)
    assert np.array_equal(mine.reachable, theirs.reachable) and np.array_equal(mine.ok, theirs.ok)
    np.testing.assert_allclose(mine.rod_rod_min[mine.reachable], theirs.rod_rod_min[mine.reachable], rtol=1e-9)
    report("H4 check_limits (chapter)", best(lambda: HA.check_limits(params, lim, P), repeat),
           best(lambda: h4.check_limits(P, threads=1), repeat), best(lambda: h4.check_limits(P, threads=2), repeat), n)
    report("H4 architecture conditions", best(lambda: HA.architecture_conditions(params, P), repeat),
           best(lambda: h4.architecture_conditions(P, threads=1), repeat),
           best(lambda: h4.architecture_conditions(P, threads=2), repeat), n)
    xs = np.linspace(-40, 40, 17)
    zs = np.linspace(-90, 0, 19)
    th = np.radians([0.0, 30.0, 60.0])
    ng = xs.size ** 2 * zs.size * th.size
    report("H4 workspace grid (17x17x19x3)", best(lambda: HA.workspace_grid(params, lim, xs, xs, zs, th), repeat),
           best(lambda: h4.workspace(xs, xs, zs, th, threads=1), repeat),
           best(lambda: h4.workspace(xs, xs, zs, th, threads=2), repeat), ng)


# ---------------------------------------------------------------------------------------
# the performance goals, one row each, baseline and parakin side by side
# ---------------------------------------------------------------------------------------
GOAL_ROWS = []


def goal(name, t_base, t_1, t_2, n, *, ratio=None, per_item=None, absolute=None, base_name="numpy"):
    """Print one goal row: baseline, parakin on 1 and 2 threads (per-item times), the ratio
    and whether the goal (``ratio`` ≥ x over the baseline, ``per_item`` ≤ seconds per item,
    ``absolute`` ≤ seconds for the whole call) is met on 1 thread."""
    r1 = t_base / t_1 if t_base else float("nan")
    r2 = t_base / t_2 if t_base else float("nan")
    met = []
    if ratio is not None:
        met.append(r1 >= ratio)
    if per_item is not None:
        met.append(t_1 / n <= per_item)
    if absolute is not None:
        met.append(t_1 <= absolute)
    want = " & ".join(x for x in (f">= {ratio:g}x" if ratio else "", f"<= {per_item * 1e6:g} us/item" if per_item else "",
                                  f"<= {absolute:g} s" if absolute else "") if x)
    verdict = "met" if met and all(met) else "NOT met"
    base = f"{base_name} {t_base / n * 1e6:9.2f} us" if t_base else f"{'':>{len(base_name) + 13}}"
    print(f"{name:<40} {base} | 1 thr {t_1 / n * 1e6:8.3f} us ({r1:7.1f}x) | 2 thr {t_2 / n * 1e6:8.3f} us "
          f"({r2:7.1f}x, {t_1 / t_2:4.2f}x over 1) | goal {want}: {verdict}   [N={n}]")
    GOAL_ROWS.append((name, t_base, t_1, t_2, n, r1, r2, want, verdict))


def bench_goals(n, repeat):
    """Every row of the performance table of the Rust-core issue, in its order (per-item
    times; ratios on 1 thread decide the verdict). Baseline and parakin are both the best
    of ``repeat`` runs: a baseline timed once would flatter the ratio."""
    import itertools

    from scipy.optimize import linprog
    from scipy.optimize import nnls as scipy_nnls

    from reference import catenary as cref
    from reference import forces as rf
    from reference import h4_fk as rfk
    from reference import h4_lines as refh
    from reference import accuracy as ra

    rng = np.random.default_rng(0)
    cr = pk.CableRobot.fast_2001()
    base, plat = cr.base, cr.platform
    N = n
    P = rng.uniform([-50, -50, -200, -0.3, -0.3, -0.3], [50, 50, -100, 0.3, 0.3, 0.3], (N, 6))

    def np_ikj():
        L, U, _ = ref.cable_ik(base, plat, P)
        return L, ref.cable_jacobian(base, plat, P)

    goal("cable IK + Jacobian", best(np_ikj, repeat), best(lambda: cr.ik_jacobian(P, threads=1), repeat),
         best(lambda: cr.ik_jacobian(P, threads=2), repeat), N, ratio=30)

    def scan(metrics, t):
        return pk.scan(cr, P, metrics=metrics, threads=t, progress=False, chunk_size=1 << 20)

    goal("det scan from poses (IK + J + det)", best(lambda: np.linalg.det(ref.cable_jacobian(base, plat, P)), repeat),
         best(lambda: scan(["det"], 1), repeat), best(lambda: scan(["det"], 2), repeat), N, ratio=30)

    def np_det_smin():
        J = ref.cable_jacobian(base, plat, P)
        return np.linalg.det(J), np.linalg.svd(J, compute_uv=False)[:, -1]

    goal("det + sigma_min scan", best(np_det_smin, repeat), best(lambda: scan(["det", "sigma_min"], 1), repeat),
         best(lambda: scan(["det", "sigma_min"], 2), repeat), N, ratio=10)

    nr = min(N, 20000)
    C = rng.standard_normal((nr, 17))
    goal("pk.roots degree 16, batched", best(lambda: [np.roots(c) for c in C], repeat),
         best(lambda: pk.roots(C, threads=1), repeat), best(lambda: pk.roots(C, threads=2), repeat), nr, ratio=20,
         base_name="np.roots")

    h4 = pk.H4.chapter_example()
    nf = min(N, 2000)
    X = np.c_[rng.uniform(-10, 10, (nf, 2)), rng.uniform(-60, -20, nf), rng.uniform(-2, 2, nf)]
    Q = h4.ik(X)
    Q = Q[np.all(np.isfinite(Q), axis=1)]
    g = (h4.h, h4.d, h4.rail_origins, h4.rail_dirs, h4.rod_lengths)
    nref = 100
    t_ref = best(lambda: [rfk.fk(*g, q) for q in Q[:nref]], repeat) / nref * len(Q)
    goal("h4.fk all modes, batched", t_ref, best(lambda: h4.fk(Q, threads=1), repeat),
         best(lambda: h4.fk(Q, threads=2), repeat), len(Q), ratio=1000, per_item=5e-6)

    steps = min(N, 5000)
    t = np.linspace(0, 3, steps)
    XT = np.c_[6 * np.sin(t), 3 * np.sin(2 * t), -42 + 5 * np.sin(t), 1.5 * np.sin(t)]
    QT = h4.ik(XT)

    def ref_track(m):
        p = XT[0].copy()
        for q in QT[:m]:
            p, _ = rfk.polish(g[0], g[1], g[2], g[3], g[4], q, p)
        return p

    t_ref = best(lambda: ref_track(200), repeat) / 200 * steps
    t_pk = best(lambda: h4.fk_track(QT, XT[0]), repeat)
    goal("h4.fk_track per step", t_ref, t_pk, t_pk, steps, ratio=1000, per_item=0.5e-6)

    k = min(N, 20_000)
    for cols in (6, 8):
        A = rng.normal(size=(k, 6, cols))
        b = rng.normal(size=(k, 6))
        goal(f"NNLS 6x{cols} batched", best(lambda: [scipy_nnls(A[i], b[i]) for i in range(k)], repeat),
             best(lambda: pk.nnls(A, b, threads=1), repeat), best(lambda: pk.nnls(A, b, threads=2), repeat), k,
             ratio=20, base_name="scipy")

    b8, p8 = [], []
    for sx, sy, sz in itertools.product((-1, 1), repeat=3):
        b8.append([2.0 * sx, 2.0 * sy, 2.0 * sz])
        p8.append([-0.15 * sx, 0.10 * sy, 0.05 * sz] if sz > 0 else [0.15 * sx, -0.10 * sy, 0.05 * sz])
    c8 = pk.CableRobot(b8, p8, 5.0, f_min=10.0, f_max=1000.0)
    kc = min(N, 5_000)
    P8 = np.c_[rng.uniform(-0.4, 0.4, (kc, 3)), rng.uniform(-0.2, 0.2, (kc, 3))]
    wlo = np.array([-20.0, -20, -80, -2, -2, -2])
    J8 = ref.cable_jacobian(c8.base, c8.platform, P8)
    goal("capacity margin, m = 8", best(lambda: rf.capacity_margin(ref.cable_jacobian(c8.base, c8.platform, P8),
                                                                   c8.f_min, c8.f_max, wlo, -wlo), repeat),
         best(lambda: c8.capacity_margin(P8, wlo, -wlo, threads=1), repeat),
         best(lambda: c8.capacity_margin(P8, wlo, -wlo, threads=2), repeat), kc, ratio=50)
    # sag-aware capacity margin (catenary cables, load-dependent structure matrix) vs the
    # straight one on the same poses: goal within 10x (issue 13)
    c8s = pk.CableRobot(b8, p8, 5.0, cable_mass=0.1, f_min=10.0, f_max=1000.0)
    ks = min(N, 1_000)
    goal("sag capacity margin, m = 8 (vs straight)", best(lambda: c8s.capacity_margin(P8[:ks], wlo, -wlo, threads=1),
                                                          repeat),
         best(lambda: c8s.capacity_margin(P8[:ks], wlo, -wlo, cables="catenary", threads=1), repeat),
         best(lambda: c8s.capacity_margin(P8[:ks], wlo, -wlo, cables="catenary", threads=2), repeat), ks,
         ratio=0.1, base_name="straight")
    fast = pk.CableRobot.fast_2001()
    PF = fast.home + np.c_[rng.uniform(-30, 30, (ks, 3)), rng.uniform(-0.03, 0.03, (ks, 3))]
    mg = fast.weight
    fl, fh = np.array([-2e3, -2e3, -mg - 1e4, -1e4, -1e4, -1e4]), np.array([2e3, 2e3, -mg + 1e4, 1e4, 1e4, 1e4])
    goal("sag capacity margin, FAST (vs straight)", best(lambda: fast.capacity_margin(PF, fl, fh, (1e3, 3e5),
                                                                                       threads=1), repeat),
         best(lambda: fast.capacity_margin(PF, fl, fh, (1e3, 3e5), cables="catenary", threads=1), repeat),
         best(lambda: fast.capacity_margin(PF, fl, fh, (1e3, 3e5), cables="catenary", threads=2), repeat), ks,
         ratio=0.1, base_name="straight")

    QL = rng.uniform([-15, -15, -60, -3], [15, 15, 0, 3], (N, 4))
    QL = QL[h4.ik_full(QL).ok]
    JS = refh.h4_governing_lines(QL)
    goal("LCAA batched (J_S included in parakin)", best(lambda: refh.lcaa(JS), repeat),
         best(lambda: h4.lcaa(QL, threads=1), repeat), best(lambda: h4.lcaa(QL, threads=2), repeat), len(QL),
         ratio=25, per_item=120e-9)

    bq, pq, mass, qw = cref.fast_2001_geometry()
    nc = min(N, 200)
    PC = pk.fast_2001_trajectory(np.linspace(0.0, 200.0, nc))
    goal("catenary equilibrium m = 6, cold", best(lambda: cref.catenary_statics(bq, pq, mass, qw, PC), repeat),
         best(lambda: cr.catenary_statics(PC, threads=1), repeat), best(lambda: cr.catenary_statics(PC, threads=2), repeat),
         nc, ratio=150, per_item=3e-6)

    kt = min(N, 1000)
    PT = np.c_[rng.uniform(-0.3, 0.3, (kt, 3)), rng.uniform(-0.1, 0.1, (kt, 3))]
    JT = ref.cable_jacobian(c8.base, c8.platform, PT)
    W = np.tile([0.0, 0.0, -5.0 * 9.80665, 0.0, 0.0, 0.0], (kt, 1))
    mid = 0.5 * (c8.f_min + c8.f_max)

    def lp_loop():
        out = []
        for i in range(kt):
            # min sum f subject to J^T f = w, f_min <= f <= f_max (HiGHS)
            out.append(linprog(np.ones(8), A_eq=JT[i].T, b_eq=W[i], bounds=list(zip(c8.f_min, c8.f_max)),
                               method="highs").x)
        return out

    goal("tension distribution, m = 8", best(lp_loop, repeat),
         best(lambda: c8.tension_distribution(PT, W, threads=1), repeat),
         best(lambda: c8.tension_distribution(PT, W, threads=2), repeat), kt, ratio=50, base_name="linprog")
    del mid

    motion = pk.fast_2001_motion(200.0, 0.01)
    t_sim = best(lambda: pk.simulate_tracking(cr, motion, winch=pk.control.FAST_WINCH, laser=pk.control.FAST_LASER,
                                              seed=0), repeat)
    goal("simulate_tracking FAST 200 s @ 100 Hz", 0.0, t_sim, t_sim, 1, absolute=1.0)

    ns = max(1000, min(N, 20000) // 2)
    home = cr.home
    goal("Monte Carlo accuracy, exact FK", best(lambda: ra.monte_carlo_accuracy(base, plat, home, n=ns, method="fk"), repeat),
         best(lambda: cr.monte_carlo_accuracy(home, n=ns, method="fk", threads=1), repeat),
         best(lambda: cr.monte_carlo_accuracy(home, n=ns, method="fk", threads=2), repeat), ns, ratio=30)


def bench_latency(n, repeat):
    """Single calls (one pose / polynomial) end to end from Python, against the goals."""
    cr = pk.CableRobot.fast_2001()
    h4 = pk.H4.chapter_example()
    pose = cr.home.copy()
    hp = np.array([5.0, -5.0, -30.0, np.pi / 6])
    q = h4.ik(hp)
    c = np.random.default_rng(1).standard_normal(17)
    m = 2000
    for name, fn, lim in (("cr.ik(pose)", lambda: cr.ik(pose), 3e-6), ("cr.jacobian(pose)", lambda: cr.jacobian(pose), 3e-6),
                          ("h4.ik(pose)", lambda: h4.ik(hp), 3e-6), ("h4.fk(q)", lambda: h4.fk(q), 10e-6),
                          ("pk.roots(c), degree 16", lambda: pk.roots(c), 10e-6)):
        def loop(fn=fn):
            for _ in range(m):
                fn()

        t = best(loop, repeat) / m
        print(f"{'single call ' + name:<40} {t * 1e6:8.2f} us | goal <= {lim * 1e6:g} us: "
              f"{'met' if t <= lim else 'NOT met'}")


BENCHES = {"goals": bench_goals, "latency": bench_latency, "kinematics": bench_kinematics}

# --- area: fk (BENCHES[...] = ...) ---
def bench_fk(n, repeat):
    """pk.roots (degree 16) vs numpy.roots; h4.fk vs the pure-numpy reference; fk_track
    per step vs the reference Newton (reference.h4_fk.polish from the previous pose)."""
    import mpmath

    from reference import h4_fk as rfk

    rng = np.random.default_rng(0)
    nr = min(n, 20000)
    C = rng.standard_normal((nr, 17))
    t_np = best(lambda: [np.roots(c) for c in C], 1)
    report("roots deg 16 (per-poly loop)", t_np, best(lambda: pk.roots(C, threads=1), repeat),
           best(lambda: pk.roots(C, threads=2), repeat), nr)
    # only the real roots: numpy.roots then the real ones (|Im| ≤ 1e-9 (1 + |z|)) vs pk.real_roots

    def np_real(c):
        z = np.roots(c)
        return np.sort(z[np.abs(z.imag) <= 1e-9 * (1 + np.abs(z))].real)

    report("real roots deg 16 (per-poly loop)", best(lambda: [np_real(c) for c in C], 1),
           best(lambda: pk.real_roots(C, threads=1), repeat), best(lambda: pk.real_roots(C, threads=2), repeat), nr)
    ex = pk.real_roots(C, threads=1).exact
    print(f"{'  real roots: count proved':<34} {np.mean(ex) * 100:.1f} % of the rows")
    t_np1 = best(lambda: [np.roots(c) for c in C[:2000]], repeat) / 2000
    t_pk1 = best(lambda: [pk.roots(c) for c in C[:2000]], repeat) / 2000
    print(f"{'  one call each (Python overhead)':<34} numpy {t_np1 * 1e6:7.1f} us | parakin {t_pk1 * 1e6:7.1f} us "
          f"({t_np1 / t_pk1:5.1f}x)")
    # accuracy vs mpmath on 30 polynomials
    e_pk = e_np = 0.0
    for c in C[:30]:
        with mpmath.workdps(50):
            ex = np.array([complex(z) for z in mpmath.polyroots([mpmath.mpf(float(v)) for v in c], maxsteps=300, extraprec=300)])
        for got, which in ((pk.roots(c), "pk"), (np.roots(c), "np")):
            err = max(np.min(np.abs(ex - g)) / max(abs(g), 1e-300) for g in got)
            if which == "pk":
                e_pk = max(e_pk, err)
            else:
                e_np = max(e_np, err)
    print(f"{'  max rel root error vs mpmath':<34} numpy {e_np:.2e} | parakin {e_pk:.2e}   [30 polys]")

    h4 = pk.H4.chapter_example()
    nf = min(n, 2000)
    P = np.c_[rng.uniform(-10, 10, (nf, 2)), rng.uniform(-60, -20, nf), rng.uniform(-2, 2, nf)]
    Q = h4.ik(P)
    Q = Q[np.all(np.isfinite(Q), axis=1)]
    g = (h4.h, h4.d, h4.rail_origins, h4.rail_dirs, h4.rod_lengths)
    nref = 100
    t_ref = best(lambda: [rfk.fk(*g, q) for q in Q[:nref]], 1) / nref * len(Q)
    report("H4 fk all modes (ref: 100, scaled)", t_ref, best(lambda: h4.fk(Q, threads=1), repeat),
           best(lambda: h4.fk(Q, threads=2), repeat), len(Q))

    steps = min(n, 5000)
    t = np.linspace(0, 3, steps)
    X = np.c_[6 * np.sin(t), 3 * np.sin(2 * t), -42 + 5 * np.sin(t), 1.5 * np.sin(t)]
    QT = h4.ik(X)

    def ref_track(m):
        p = X[0].copy()
        for q in QT[:m]:
            p, _ = rfk.polish(g[0], g[1], g[2], g[3], g[4], q, p)
        return p

    t_ref = best(lambda: ref_track(200), 1) / 200 * steps
    t_pk = best(lambda: h4.fk_track(QT, X[0]), repeat)
    report("H4 fk_track per step (ref: 200, scaled)", t_ref, t_pk, t_pk, steps)
    print(f"{'  per step':<34} reference Newton {t_ref / steps * 1e6:8.1f} us | parakin {t_pk / steps * 1e6:6.3f} us")


BENCHES["fk"] = bench_fk

# --- area: statics (BENCHES[...] = ...) ---
BENCHES["statics"] = bench_statics

# --- area: forces (BENCHES[...] = ...) ---
BENCHES["forces"] = bench_forces

# --- area: importers (BENCHES[...] = ...) ---

# --- area: singularity (BENCHES[...] = ...) ---
def bench_singularity(n, repeat):
    """H4 LCAA (Eqs. 58-60) and singularity measures vs the numpy reference; cable det J2."""
    from reference import cable_singularity as refc
    from reference import h4_lines as refh

    rng = np.random.default_rng(5)
    h4 = pk.H4.chapter_example()
    Q = rng.uniform([-15, -15, -60, -3], [15, 15, 0, 3], (n, 4))
    Q = Q[h4.ik_full(Q).ok]
    r = h4.lcaa(Q, threads=1)
    rl = refh.h4_lcaa(Q)
    np.testing.assert_allclose(r.pitch, rl.pitch, atol=1e-6)
    report("H4 LCAA (chapter, reachable)", best(lambda: refh.h4_lcaa(Q), repeat),
           best(lambda: h4.lcaa(Q, threads=1), repeat), best(lambda: h4.lcaa(Q, threads=2), repeat), len(Q))

    def ref_sing():
        J = refh.h4_governing_lines(Q)
        return np.linalg.det(J), refh.h4_constraint_residual(Q), refh.h4_parallel_factor(Q), \
            refh.h4_architecture_residual(Q), np.linalg.svd(J[:, :, :4], compute_uv=False)

    report("H4 singularity measures", best(ref_sing, repeat), best(lambda: h4.singularities(Q, threads=1), repeat),
           best(lambda: h4.singularities(Q, threads=2), repeat), len(Q))
    cr = pk.CableRobot.fast_2001()
    lo, hi = refc.fast_workspace_box("wide")
    P = rng.uniform(lo, hi, (n, 6))
    base, plat = cr.base, cr.platform

    def np_det_j2():
        return np.prod(ref.cable_ik(base, plat, P)[0], axis=1) * np.linalg.det(ref.cable_jacobian(base, plat, P))

    np.testing.assert_allclose(cr.det_j2(P, threads=1), np_det_j2(), rtol=1e-8)
    report("cable det J2 = prod(l) det J", best(np_det_j2, repeat), best(lambda: cr.det_j2(P, threads=1), repeat),
           best(lambda: cr.det_j2(P, threads=2), repeat), n)
    report("cable det J2, Eq. (39) ten terms", best(lambda: refc.det_j2_eq39(base, plat, P), repeat),
           best(lambda: cr.det_j2(P, threads=1), repeat), best(lambda: cr.det_j2(P, threads=2), repeat), n)


BENCHES["singularity"] = bench_singularity

# --- area: scan (BENCHES[...] = ...) ---
BENCHES["scan"] = bench_scan
BENCHES["scan_dask"] = bench_scan_dask

# --- area: accuracy (BENCHES[...] = ...) ---
BENCHES["accuracy"] = bench_accuracy

# --- area: architecture (BENCHES[...] = ...) ---
BENCHES["architecture"] = bench_architecture


def bench_certify(n, repeat):
    """pk.certify of Su et al.'s tracking box (t in [0, 200 s], "nonsingular" and
    "force_feasible"; the mpmath interval oracle as the baseline, run once), and a heavier
    box around FAST home (±5 m, ±0.1 rad) with a budget of min(n, 20000) boxes."""
    from reference import certify_intervals as ci

    cr = pk.CableRobot.fast_2001()
    P = pk.fast_2001_trajectory(np.linspace(0.0, 200.0, 401))
    lo, hi = P.min(0), P.max(0)
    props = ["nonsingular", "force_feasible"]

    def run(t, a=lo, b=hi, **kw):
        r = pk.certify(cr, a, b, props, threads=t, **kw)
        return r

    r = run(1)
    assert all(v == "proved" for v in r.verdict.values()), r.summary()
    t_ref = best(lambda: ci.certify_tracking_box.__wrapped__(), 1)
    t1, t2 = best(lambda: run(1), repeat), best(lambda: run(2), repeat)
    print(f"{'certify FAST tracking box':<34} mpmath oracle {t_ref * 1e3:9.2f} ms | parakin 1 thread {t1 * 1e3:8.2f} ms "
          f"({t_ref / t1:6.1f}x) | 2 threads {t2 * 1e3:8.2f} ms ({t1 / t2:4.2f}x over 1)   [{r.n_boxes} boxes]")
    home = np.array([0.0, 0.0, -150.0, 0.0, 0.0, 0.0])
    h = np.array([5.0, 5.0, 5.0, 0.1, 0.1, 0.1])
    mb = int(min(n, 20_000))
    t1 = best(lambda: run(1, home - h, home + h, max_boxes=mb), repeat)
    t2 = best(lambda: run(2, home - h, home + h, max_boxes=mb), repeat)
    r = run(2, home - h, home + h, max_boxes=mb)
    print(f"{'certify FAST home ±5 m ±0.1 rad':<34} parakin 1 thread {t1 * 1e3:8.2f} ms | 2 threads "
          f"{t2 * 1e3:8.2f} ms ({t1 / t2:4.2f}x)   [{r.n_boxes} boxes; "
          + ", ".join(f"{p} {100 * r.fraction[p]['proved']:.3g} % proved" for p in props) + "]")


# --- area: certify (BENCHES[...] = ...) ---
BENCHES["certify"] = bench_certify


# --- area: sag FK ---
def bench_sag_fk(n, repeat):
    """Forward kinematics with sagging cables per pose (goal <= 20 us): FAST poses along the
    trajectory, cold start from home (``cr.fk``) and warm-started tracking (``cr.fk_track``),
    against the numpy/scipy oracle (reference.sag_fk, least squares from next to the pose)."""
    from reference import sag_fk as rsag

    cr = pk.CableRobot.fast_2001()
    nn = max(2, min(n, 20_000))
    P = pk.fast_2001_trajectory(np.linspace(0.0, 200.0, nn))
    L0 = cr.catenary_statics(P).unstretched
    rr = rsag.robot_dict(cr.base, cr.platform, cr.mass, cr.com, cr.cable_mass, cr.g)
    n_ref = min(nn, 10)
    t_ref = best(lambda: [rsag.fk(rr, L0[k], P[k] + 1e-3) for k in range(n_ref)], 1) * nn / n_ref
    report("sag FK (catenary), cold start", t_ref, best(lambda: cr.fk(L0, model="catenary", threads=1), repeat),
           best(lambda: cr.fk(L0, model="catenary", threads=2), repeat), nn)
    t1 = best(lambda: cr.fk_track(L0, P[0], model="catenary", threads=1), repeat)
    print(f"{'sag FK (catenary), tracking':<34} 1 thread {t1 * 1e3:8.2f} ms ({t1 / nn * 1e6:.2f} us/pose)   [N={nn}]")


BENCHES["sag_fk"] = bench_sag_fk


# --- area: thread scaling ---
def bench_scaling(n, repeat):
    """Two-thread scaling of the det scan (the goal's "2 threads >= 1.7x over 1"), measured
    on its own: rounds of interleaved 1- and 2-thread calls (best of ``repeat`` each), so a
    moment when the second core is busy elsewhere shows as one bad round instead of
    deciding the figure; prints every round's ratio and their median."""
    cr = pk.CableRobot.fast_2001()
    rng = np.random.default_rng(0)
    P = rng.uniform([-50, -50, -200, -0.3, -0.3, -0.3], [50, 50, -100, 0.3, 0.3, 0.3], (n, 6))

    def scan(t):
        return pk.scan(cr, P, metrics=["det"], threads=t, progress=False, chunk_size=1 << 20)

    ratios = []
    for k in range(5):
        t1 = best(lambda: scan(1), repeat)
        t2 = best(lambda: scan(2), repeat)
        ratios.append(t1 / t2)
        print(f"{'det scan, round ' + str(k + 1):<34} 1 thread {t1 / n * 1e9:6.1f} ns/pose | 2 threads "
              f"{t2 / n * 1e9:6.1f} ns/pose | {t1 / t2:4.2f}x over 1   [N={n}]")
    med = float(np.median(ratios))
    print(f"{'det scan, median of the rounds':<34} {med:4.2f}x over 1 (range {min(ratios):4.2f}-{max(ratios):4.2f}) | "
          f"goal >= 1.7x: {'met' if med >= 1.7 else 'NOT met'}")


BENCHES["scaling"] = bench_scaling


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--n", type=int, default=100_000)
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--only", default=None, help=f"one of {sorted(BENCHES)}")
    a = ap.parse_args()
    for name, fn in BENCHES.items():
        if a.only and name != a.only:
            continue
        print(f"== {name}")
        fn(a.n, a.repeat)


if __name__ == "__main__":
    main()
