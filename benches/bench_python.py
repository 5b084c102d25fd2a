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
def bench_statics(n, repeat):
    """Catenary platform statics (m = 6, FAST) per pose: parakin (Rust Newton) against the
    reference numpy/scipy Newton solver (parakin.reference.catenary), same poses."""
    from parakin.reference import catenary as cref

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

# --- area: importers ---

# --- area: singularity ---

# --- area: scan ---

# --- area: accuracy ---

# --- area: architecture ---

BENCHES = {"kinematics": bench_kinematics}

# --- area: fk (BENCHES[...] = ...) ---

# --- area: statics (BENCHES[...] = ...) ---
BENCHES["statics"] = bench_statics

# --- area: forces (BENCHES[...] = ...) ---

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
