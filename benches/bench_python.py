"""Python-side benchmarks: parakin (Rust) against the numpy/scipy way, side by side in one run.

    python benches/bench_python.py [--n 100000] [--repeat 5] [--only kinematics]

Prints, per workload, the best-of-``repeat`` wall time of each implementation and the
ratio. Threads: "1 thread" runs parakin with ``threads=1``; "2 threads" with ``threads=2``.
numpy runs as it is configured (vectorised; BLAS threads do not matter for these kernels).
Other benchmark groups register themselves in ``BENCHES`` (see the bottom of the file).
"""

from __future__ import annotations

import argparse
import time

import numpy as np

import parakin as pk
from parakin.reference import kinematics as ref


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
        return cr.ik(P, threads=t), cr.jacobian(P, threads=t)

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

# --- area: forces ---

# --- area: importers ---

# --- area: singularity ---

# --- area: scan ---
def bench_scan(n, repeat):
    """FAST det / σ_min scan from poses: parakin vs vectorised numpy (IK + Jacobian +
    np.linalg.det / svd), and an H4 det J⁻¹ grid scan reduced to its minimum."""
    from parakin.reference import cable_singularity as cs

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

# --- area: architecture ---

BENCHES = {"kinematics": bench_kinematics}

# --- area: fk (BENCHES[...] = ...) ---

# --- area: statics (BENCHES[...] = ...) ---

# --- area: forces (BENCHES[...] = ...) ---

# --- area: importers (BENCHES[...] = ...) ---

# --- area: singularity (BENCHES[...] = ...) ---

# --- area: scan (BENCHES[...] = ...) ---
BENCHES["scan"] = bench_scan
BENCHES["scan_dask"] = bench_scan_dask

# --- area: accuracy (BENCHES[...] = ...) ---

# --- area: architecture (BENCHES[...] = ...) ---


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
