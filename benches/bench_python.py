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

# --- area: accuracy ---

# --- area: architecture ---

BENCHES = {"kinematics": bench_kinematics}

# --- area: fk (BENCHES[...] = ...) ---

# --- area: statics (BENCHES[...] = ...) ---

# --- area: forces (BENCHES[...] = ...) ---

# --- area: importers (BENCHES[...] = ...) ---

# --- area: singularity (BENCHES[...] = ...) ---
def bench_singularity(n, repeat):
    """H4 LCAA (Eqs. 58-60) and singularity measures vs the numpy reference; cable det J2."""
    from parakin.reference import cable_singularity as refc
    from parakin.reference import h4_lines as refh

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
