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
def bench_forces(n, repeat):
    """NNLS 6x6 / 6x8 batched vs a loop of scipy.optimize.nnls; capacity margin (m = 8) vs
    the vectorised numpy reference; FAST force feasibility vs the reference."""
    from scipy.optimize import nnls as scipy_nnls

    from parakin.reference import forces as rf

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

# --- area: accuracy ---

# --- area: architecture ---

BENCHES = {"kinematics": bench_kinematics}

# --- area: fk (BENCHES[...] = ...) ---

# --- area: statics (BENCHES[...] = ...) ---

# --- area: forces (BENCHES[...] = ...) ---
BENCHES["forces"] = bench_forces

# --- area: importers (BENCHES[...] = ...) ---

# --- area: singularity (BENCHES[...] = ...) ---

# --- area: scan (BENCHES[...] = ...) ---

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
