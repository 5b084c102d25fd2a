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
    ) -> None: ...
    @staticmethod
    def chapter_example() -> "H4Model": ...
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

def cable_ik(model: CableModel, poses: F64, threads: int = 0) -> tuple[F64, F64, F64, U8]: ...
def cable_jacobian(model: CableModel, poses: F64, threads: int = 0) -> tuple[F64, U8]: ...
def h4_ik(model: H4Model, poses: F64, branch: F64, threads: int = 0) -> tuple[F64, U8]: ...
def h4_jacobian(model: H4Model, poses: F64, branch: F64, which: str, threads: int = 0) -> tuple[F64, U8]: ...

# --- area: fk ---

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
def catenary_from_h(s: F64, h: F64, big_h: F64, q: F64) -> dict[str, np.ndarray]: ...
def catenary_from_length(s: F64, h: F64, length: F64, q: F64) -> dict[str, np.ndarray]: ...
def elastic_catenary(big_h: F64, v: F64, l0: F64, q: F64, ea: F64) -> tuple[F64, F64, F64, F64]: ...
def elastic_catenary_solve(s: float, h: float, l0: float, q: float, ea: float, tol: float = 1e-13, max_iter: int = 100) -> tuple[float, float, bool, int, float]: ...

# --- area: forces ---

# --- area: importers ---

# --- area: singularity ---

# --- area: scan ---

# --- area: accuracy ---

# --- area: architecture ---
