# Type stub of the native module parakin._core (Rust, pyo3). A test checks that every
# public name here exists in the extension and vice versa.
from typing import Optional

import numpy as np
import numpy.typing as npt

F64 = npt.NDArray[np.float64]
U8 = npt.NDArray[np.uint8]

__version__: str

def status_codes() -> list[tuple[int, str]]: ...

class CableModel:
    def __init__(
        self,
        base: F64,
        platform: F64,
        mass: float,
        com: F64,
        cable_mass: F64,
        f_min: F64,
        f_max: F64,
        ea: Optional[F64] = None,
        g: float = 9.80665,
    ) -> None: ...
    @staticmethod
    def fast_2001() -> "CableModel": ...
    @property
    def n_cables(self) -> int: ...
    @property
    def base(self) -> F64: ...
    @property
    def platform(self) -> F64: ...
    @property
    def mass(self) -> float: ...
    @property
    def com(self) -> F64: ...
    @property
    def cable_mass(self) -> F64: ...
    @property
    def ea(self) -> Optional[F64]: ...
    @property
    def f_min(self) -> F64: ...
    @property
    def f_max(self) -> F64: ...
    @property
    def g(self) -> float: ...

class H4Model:
    def __init__(
        self,
        rail_origins: F64,
        rail_dirs: F64,
        rod_lengths: F64,
        h: float,
        d: float,
        e1: F64,
        e2: F64,
        axis: F64,
        u: Optional[F64] = None,
    ) -> None: ...
    @staticmethod
    def chapter_example() -> "H4Model": ...
    @property
    def u(self) -> F64: ...
    @property
    def rail_origins(self) -> F64: ...
    @property
    def rail_dirs(self) -> F64: ...
    @property
    def rod_lengths(self) -> F64: ...
    @property
    def h(self) -> float: ...
    @property
    def d(self) -> float: ...
    @property
    def e1(self) -> F64: ...
    @property
    def e2(self) -> F64: ...
    @property
    def axis(self) -> F64: ...

# Batched calls: ``threads`` is an int in 0..=4*cores (0 = all cores; anything else is an
# InputError naming ``threads``). Ctrl-C stops a call within ~0.5 s: the exception (normally
# KeyboardInterrupt) carries ``partial`` (the full return value, unfinished rows with status
# 255 = NOT_EVALUATED and NaN/0 values) and ``rows_evaluated``. Outputs larger than the
# available memory raise MemoryError (naming the size) before anything is allocated.
def cable_ik(model: CableModel, poses: F64, threads: int = 0) -> tuple[F64, F64, F64, U8]: ...
def cable_lengths(model: CableModel, poses: F64, threads: int = 0) -> tuple[F64, U8]: ...
def cable_ik_jacobian(model: CableModel, poses: F64, threads: int = 0) -> tuple[F64, F64, U8]: ...
def cable_jacobian(model: CableModel, poses: F64, threads: int = 0) -> tuple[F64, U8]: ...
def h4_ik(model: H4Model, poses: F64, branch: F64, threads: int = 0) -> tuple[F64, U8]: ...
def h4_jacobian(model: H4Model, poses: F64, branch: F64, which: str, threads: int = 0) -> tuple[F64, U8]: ...

# Scalar fast path: one pose / q / polynomial (ndarray or sequence), no batch machinery;
# wrong length -> ShapeError, NaN/inf -> NonFiniteError; status returned as an int.
def cable_ik_one(model: CableModel, pose: F64) -> tuple[F64, F64, F64, int]: ...
def cable_lengths_one(model: CableModel, pose: F64) -> tuple[F64, int]: ...
def cable_jacobian_one(model: CableModel, pose: F64) -> tuple[F64, int]: ...
def cable_ik_jacobian_one(model: CableModel, pose: F64) -> tuple[F64, F64, int]: ...
def cable_det_j2_one(model: CableModel, pose: F64) -> tuple[float, float, float, int]: ...
def h4_ik_one(model: H4Model, pose: F64, branch: F64) -> tuple[F64, int]: ...
def h4_jacobian_one(model: H4Model, pose: F64, branch: F64, which: str) -> tuple[F64, int]: ...
def h4_fk_one(
    model: H4Model, q: F64
) -> tuple[F64, F64, npt.NDArray[np.int64], npt.NDArray[np.bool_], int, npt.NDArray[np.complex128], float, int]: ...
def poly_roots_one(coeffs: F64) -> tuple[npt.NDArray[np.complex128], U8, int, int]: ...

# --- area: fk ---
def poly_roots(coeffs: F64, threads: int = 0) -> tuple[F64, F64, U8, npt.NDArray[np.uint32], U8]: ...
# (poses, residuals, branches, near_singular (N, M) bool, count (N,) uint32, roots, theta0, status)
def h4_fk(model: H4Model, q: F64, threads: int = 0) -> tuple[np.ndarray, ...]: ...
def h4_fk_polynomial(model: H4Model, q: F64, theta0: Optional[float] = None, threads: int = 0) -> tuple[F64, F64, U8]: ...
def h4_fk_track(
    model: H4Model,
    q_traj: F64,
    pose0: F64,
    max_iter: int = 12,
    max_dtheta: float = 0.25,
    max_dx_rel: float = 0.1,
    singular_rcond: float = 1e-7,
) -> list[F64]: ...

# --- area: statics ---
def catenary_statics(
    model: CableModel,
    poses: F64,
    kind: str = "catenary",
    method: str = "newton",
    tol: float = 1e-12,
    max_iter: int = 100,
    warm_start: bool = False,
    threads: int = 0,
) -> dict[str, np.ndarray]: ...
def cable_curves(model: CableModel, pose: F64, n: int = 101, kind: str = "catenary", method: str = "newton") -> tuple[F64, int]: ...
def catenary_from_h(s: F64, h: F64, big_h: F64, q: F64, threads: int = 0) -> dict[str, np.ndarray]: ...
def catenary_from_length(s: F64, h: F64, length: F64, q: F64, threads: int = 0) -> dict[str, np.ndarray]: ...
def elastic_catenary(big_h: F64, v: F64, l0: F64, q: F64, ea: F64, threads: int = 0) -> tuple[F64, F64, F64, F64]: ...
def elastic_catenary_solve(s: float, h: float, l0: float, q: float, ea: float, tol: float = 1e-13, max_iter: int = 100) -> tuple[float, float, bool, int, float]: ...

# --- area: forces ---
def nnls_batch(a: F64, b: F64, maxiter: int | None = None, tol: float | None = None, threads: int = 0) -> tuple[F64, F64, U8]: ...
def bvls_batch(a: F64, b: F64, lo: F64, hi: F64, maxiter: int | None = None, tol: float | None = None, threads: int = 0) -> tuple[F64, F64, U8]: ...
def cable_feasibility(model: CableModel, poses: F64, wrench: F64 | None, f_min: F64, f_max: F64, rtol: float = 1e-9, cond_max: float = 1e10, threads: int = 0) -> dict[str, np.ndarray]: ...
def cable_force_feasibility(model: CableModel, poses: F64, wrench: F64 | None, f_min: F64, f_max: F64, rtol: float = 1e-9, cond_max: float = 1e10, threads: int = 0) -> tuple[F64, F64, F64, U8]: ...
def cable_capacity_margin(model: CableModel, poses: F64, w_lo: F64, w_hi: F64, f_min: F64, f_max: F64, weights: F64, threads: int = 0) -> tuple[F64, U8]: ...

# --- area: importers ---

# --- area: singularity ---
def h4_governing_lines(model: H4Model, poses: F64, branch: F64, u: F64, threads: int = 0) -> tuple[F64, U8]: ...
def h4_singularities(
    model: H4Model, poses: F64, branch: F64, u: F64, rank_rtol: float = 1e-8, meet_atol: float = 1e-8,
    classify: bool = True, threads: int = 0,
) -> tuple[F64, U8]: ...
def h4_lcaa(model: H4Model, poses: F64, branch: F64, u: F64, threads: int = 0) -> tuple[F64, U8]: ...
def cable_det_j2(model: CableModel, poses: F64, threads: int = 0) -> tuple[F64, U8]: ...

# --- area: scan ---
def scan_chunk(
    model: CableModel | H4Model,
    names: list[str],
    start: int,
    stop: int,
    poses: Optional[F64] = None,
    base: Optional[F64] = None,
    coords: list[int] = ...,
    axes: list[F64] = ...,
    branch: Optional[F64] = None,
    threads: int = 0,
) -> tuple[F64, U8]: ...
def scan_chunk_reduce(
    model: CableModel | H4Model,
    names: list[str],
    start: int,
    stop: int,
    poses: Optional[F64] = None,
    base: Optional[F64] = None,
    coords: list[int] = ...,
    axes: list[F64] = ...,
    branch: Optional[F64] = None,
    bins: list[Optional[F64]] = ...,
    threads: int = 0,
) -> dict: ...

# --- area: accuracy ---
def cable_accuracy_bound(
    model: CableModel, poses: F64, dl: F64, dp_platform: F64, dp_base: F64, threads: int = 0
) -> tuple[F64, F64, F64, U8]: ...
def cable_monte_carlo(
    model: CableModel,
    pose: F64,
    n: int,
    sigma_l: F64,
    sigma_platform: F64,
    sigma_base: F64,
    seed: int = 0,
    distribution: str = "normal",
    method: str = "linear",
    return_draws: bool = False,
    threads: int = 0,
) -> tuple[F64, U8, F64]: ...
def accuracy_cable_fk(
    model: CableModel, lengths: F64, pose0: F64, max_iter: int = 50, threads: int = 0
) -> tuple[F64, F64, U8]: ...
def h4_accuracy_bound(
    model: H4Model, poses: F64, branch: F64, dq: F64, dm: F64, dp: F64, threads: int = 0
) -> tuple[F64, F64, F64, F64, U8]: ...
def h4_monte_carlo(
    model: H4Model,
    pose: F64,
    branch: F64,
    n: int,
    sigma_q: F64,
    sigma_m: F64,
    sigma_p: F64,
    seed: int = 0,
    distribution: str = "normal",
    method: str = "fk",
    return_draws: bool = False,
    threads: int = 0,
) -> tuple[F64, U8, F64]: ...

# --- area: architecture ---
class H4LimitsModel:
    def __init__(
        self,
        q_min: F64,
        q_max: F64,
        cone_max: float,
        normal_a: F64,
        normal_b: F64,
        pair_spacing: F64,
        rod_diameter: float,
        nacelle_diameter: float,
        rail_diameter: float,
        central_bar_offset: float,
        checks: list[bool],
    ) -> None: ...

def h4_conditions(model: H4Model, poses: F64, branch: F64, q: Optional[F64] = None, threads: int = 0) -> tuple[F64, U8]: ...
def h4_check_limits(
    model: H4Model, limits: H4LimitsModel, poses: F64, branch: F64, q: Optional[F64] = None, threads: int = 0
) -> tuple[F64, U8]: ...
def h4_workspace_flags(
    model: H4Model, limits: H4LimitsModel, poses: F64, branch: F64, condition_tol: Optional[float] = None, threads: int = 0
) -> npt.NDArray[np.uint32]: ...
def segment_distance(p1: F64, q1: F64, p2: F64, q2: F64, threads: int = 0) -> F64: ...
