"""Per-actuator PID control (Su et al. 2001 §4, Eq. 46): gains, winch and laser models,
the winch loop alone, and Ziegler–Nichols / grid tuning.

Eq. (46): ``u_i = K_P (l_di − l_i) + K_I ∫(l_di − l_i) dt + K_D (l̇_di − l̇_i)``, one
independent controller per winch. The discrete loop (controller, winch model with its
saturations, measurement delay and noise) runs in Rust (``parakin._core``); see
``docs/derivations/accuracy_control.md`` §3 for the model and §3.5 for the tuning rules.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .. import _core
from .. import _validate as V
from .._display import result_display
from .profiles import sample_count
from ..errors import InputError

__all__ = [
    "PIDGains",
    "WinchModel",
    "LaserModel",
    "Tuning",
    "WinchLoopResult",
    "ZN_RULES",
    "FAST_WINCH",
    "FAST_LASER",
    "ultimate_point",
    "simulate_winch_loop",
    "tune_pid",
]


@dataclass
class WinchModel:
    """Winch (actuator) model.

    ``kind``: ``"velocity"`` — speed-controlled drum ``τ v̇ + v = K u``, ``l̇ = v``; or
    ``"position"`` — first-order plant ``τ l̇ + (l − l₀) = K u``. ``tau`` [s] lag,
    ``gain`` K (u → m/s or m), ``rate_limit`` [m/s], ``accel_limit`` [m/s²] (torque /
    inertia; the tension load on the motor is not modelled), ``u_limit`` (units of u).
    Exact zero-order-hold update while unsaturated; every clip is flagged.
    """

    kind: str = "velocity"
    tau: float = 0.2
    gain: float = 1.0
    rate_limit: float = math.inf
    accel_limit: float = math.inf
    u_limit: float = math.inf

    def __post_init__(self):
        V.choice(self.kind, "kind", ("velocity", "position"))
        self.tau = V.real(self.tau, "tau", 0.0)
        self.gain = V.real(self.gain, "gain", 0.0, open_lo=True)
        for k in ("rate_limit", "accel_limit", "u_limit"):
            setattr(self, k, V.real(getattr(self, k), k, 0.0, open_lo=True, finite=False))

    def step(self, l, v, u, dt, l0):
        """One sample: state ``(l, v)`` under the held input ``u`` → ``(l, v, rate_flag,
        accel_flag)`` (numpy, elementwise; the simulations run the same update in Rust)."""
        a = math.exp(-dt / self.tau) if self.tau > 0 else 0.0
        l, v, u = (np.asarray(x, dtype=float) for x in (l, v, u))
        if self.kind == "velocity":
            ku = self.gain * u
            v_new = a * v + (1 - a) * ku
            dl_exact = ku * dt + (v - ku) * self.tau * (1 - a)
        else:
            target = l0 + self.gain * u
            l_new = target + a * (l - target)
            dl_exact = l_new - l
            v_new = dl_exact / dt
        acc_flag = np.abs(v_new - v) > self.accel_limit * dt
        v_new = np.clip(v_new, v - self.accel_limit * dt, v + self.accel_limit * dt)
        rate_flag = np.abs(v_new) > self.rate_limit
        v_new = np.clip(v_new, -self.rate_limit, self.rate_limit)
        clipped = acc_flag | rate_flag
        if self.kind == "velocity":
            dl = np.where(clipped, 0.5 * (v + v_new) * dt, dl_exact)
        else:
            dl = np.where(clipped, v_new * dt, dl_exact)
        return l + dl, v_new, rate_flag, acc_flag


@dataclass
class LaserModel:
    """Laser positioning system: ``delay`` [s] (rounded to whole samples), Gaussian noise
    on the measured position (``sigma_position`` [m] per axis) and orientation
    (``sigma_angle`` [rad], rotation-vector components; H4: on θ), and the time constant
    ``rate_filter`` [s] of a first-order filter on the rate estimate (0 = none)."""

    sigma_position: float = 0.0
    sigma_angle: float = 0.0
    delay: float = 0.0
    rate_filter: float = 0.0

    def __post_init__(self):
        for k in ("sigma_position", "sigma_angle", "delay", "rate_filter"):
            setattr(self, k, V.real(getattr(self, k), k, 0.0))


@dataclass
class PIDGains:
    """``K_P``, ``K_I``, ``K_D``: scalars or one value per actuator."""

    kp: float | np.ndarray = 1.0
    ki: float | np.ndarray = 0.0
    kd: float | np.ndarray = 0.0


@result_display
@dataclass
class Tuning:
    """Result of :func:`tune_pid`: ``gains``, ``method`` ("zn-<rule>" or "grid"),
    ``ultimate_gain`` K_u, ``ultimate_period`` T_u [s], ``effective_delay`` L [s],
    ``cost`` (grid: RMS length error of the best gains), ``table`` (grid: rows
    ``[kp, ki, kd, cost]``)."""

    gains: PIDGains
    method: str
    ultimate_gain: float
    ultimate_period: float
    effective_delay: float
    cost: float | None = None
    table: np.ndarray | None = None


@result_display
@dataclass
class WinchLoopResult:
    """Output of :func:`simulate_winch_loop` (time along axis 0; ``(N,)`` arrays when a
    single channel was given as ``(N,)``)."""

    t: np.ndarray
    lengths_desired: np.ndarray
    lengths_actual: np.ndarray
    lengths_measured: np.ndarray
    length_error: np.ndarray
    rates_actual: np.ndarray
    u: np.ndarray
    u_unsaturated: np.ndarray
    saturated: dict
    saturation_events: dict


#: Ziegler-Nichols ultimate-cycle rules: (Kp/Ku, Ti/Tu, Td/Tu); Ti = inf → no integral.
ZN_RULES = {
    "P": (0.5, math.inf, 0.0),
    "PI": (0.45, 1 / 1.2, 0.0),
    "classic": (0.6, 0.5, 0.125),
    "no_overshoot": (0.2, 0.5, 1 / 3),
}

#: Illustrative FAST winch (not from the paper): speed-controlled drum, 0.2 s lag,
#: 0.5 m/s and 0.5 m/s² limits.
FAST_WINCH = WinchModel(kind="velocity", tau=0.2, gain=1.0, rate_limit=0.5, accel_limit=0.5)
#: Illustrative laser positioning system (not from the paper): 0.1 s delay, 2 mm and
#: 0.1 mrad (1 σ) noise, 0.2 s rate filter.
FAST_LASER = LaserModel(sigma_position=0.002, sigma_angle=1e-4, delay=0.1, rate_filter=0.2)


_WINCH_FIELDS = ("kind", "tau", "gain", "rate_limit", "accel_limit", "u_limit")


def _as_winch(winch) -> WinchModel:
    """``winch`` as a validated :class:`WinchModel` (None: the default; any object with the
    WinchModel attributes is accepted and checked like one)."""
    if winch is None:
        return WinchModel()
    if isinstance(winch, WinchModel):
        return WinchModel(*(getattr(winch, k) for k in _WINCH_FIELDS))  # re-validated (fields are mutable)
    try:
        fields = [getattr(winch, k) for k in _WINCH_FIELDS]
    except AttributeError:
        raise InputError(f"winch must be a WinchModel ({', '.join(_WINCH_FIELDS)}), got {type(winch).__name__}",
                         name="winch") from None
    return WinchModel(*fields)


def _as_laser(laser) -> LaserModel:
    """``laser`` as a validated :class:`LaserModel` (None: the ideal one)."""
    if laser is None:
        return LaserModel()
    keys = ("sigma_position", "sigma_angle", "delay", "rate_filter")
    try:
        return LaserModel(*(getattr(laser, k) for k in keys))
    except AttributeError:
        raise InputError(f"laser must be a LaserModel ({', '.join(keys)}), got {type(laser).__name__}",
                         name="laser") from None


def _winch_kwargs(winch) -> dict:
    """The winch fields as keyword arguments of the Rust loops (any object with the
    :class:`WinchModel` attributes is accepted)."""
    w = _as_winch(winch)
    return dict(winch_kind=w.kind, tau=w.tau, gain=w.gain, rate_limit=w.rate_limit, accel_limit=w.accel_limit,
                u_limit=w.u_limit)


def _gain_arrays(gains, m):
    """``(kp, ki, kd)`` as finite float arrays of shape (m,)."""
    try:
        out = [np.ascontiguousarray(np.broadcast_to(V.as_float_array(getattr(gains, k), k), (m,)))
               for k in ("kp", "ki", "kd")]
    except (AttributeError, TypeError, ValueError):  # InputError is a ValueError
        raise InputError(f"gains must be a PIDGains with scalars or ({m},) arrays") from None
    if not all(np.all(np.isfinite(g)) for g in out):
        raise InputError("gains must be finite")
    return out


def _bisect(f, lo, hi, iters=200):
    """Root of an increasing function on [lo, hi] by bisection."""
    for _ in range(iters):
        mid = 0.5 * (lo + hi)
        if mid == lo or mid == hi:
            break
        if f(mid) < 0:
            lo = mid
        else:
            hi = mid
    return 0.5 * (lo + hi)


def ultimate_point(winch, delay):
    """Ultimate gain and period (Ziegler–Nichols) of the linear winch with a pure delay
    ``delay`` [s] under proportional control: the frequency where the open-loop phase is −π.
    ``"velocity"``: ``G = K e^{−sL} / (s (τ s + 1))``, phase condition
    ``atan(ωτ) + ωL = π/2``, ``K_u = ω √(1 + ω²τ²) / K``; ``"position"``:
    ``G = K e^{−sL} / (τ s + 1)``, ``atan(ωτ) + ωL = π``, ``K_u = √(1 + ω²τ²) / K``.
    Returns ``(K_u, T_u = 2π/ω)``; ``(inf, nan)`` when L = 0 (the phase never reaches −π)."""
    winch = _as_winch(winch)
    L, tau, K = V.real(delay, "delay", 0.0), winch.tau, winch.gain
    target = math.pi / 2 if winch.kind == "velocity" else math.pi
    if L <= 0:
        return math.inf, math.nan
    w = _bisect(lambda w: math.atan(w * tau) + w * L - target, 0.0, target / L)
    mag = math.hypot(1.0, w * tau)  # √(1 + ω²τ²) without overflow
    with np.errstate(over="ignore"):
        ku = float(np.float64(w) * mag / K) if winch.kind == "velocity" else float(np.float64(mag) / K)
    tu = 2 * math.pi / w if w > 0 else math.inf
    if not (math.isfinite(ku) and math.isfinite(tu)):
        raise InputError(f"the ultimate point of this winch (tau = {tau:g} s, gain = {K:g}) with a delay of {L:g} s "
                         "is not representable", name="winch")
    return float(ku), float(tu)


def delay_samples(delay, dt, n) -> int:
    """A measurement delay [s] as a whole number of samples of ``dt``, at most the ``n``
    samples of the run (a longer delay sees only the initial value: the same run)."""
    d = V.real(delay, "delay", 0.0) / dt
    return int(round(min(d, n)))


def _events(flags):
    """Number of saturation episodes (rising edges, a flag at t = 0 counts) per channel."""
    f = np.asarray(flags, bool)
    return (np.sum(f[1:] & ~f[:-1], axis=0) + f[0]).astype(int)


def _winch_loop_arrays(dt, ld, rd, l_init, kp, ki, kd, winch, delay, rate_filter=0.0, feedforward=False,
                       match_delay=False, noise=None, seed=0, sigma=0.0):
    nd = delay_samples(delay, dt, ld.shape[0])
    return _core.simulate_winch_loop(
        float(dt), np.ascontiguousarray(ld, dtype=float), np.ascontiguousarray(rd, dtype=float),
        np.ascontiguousarray(l_init, dtype=float), kp, ki, kd, delay=nd, rate_filter=float(rate_filter),
        feedforward=bool(feedforward), match_delay=bool(match_delay),
        noise=None if noise is None else np.ascontiguousarray(noise, dtype=float), seed=int(seed),
        sigma=float(sigma), **_winch_kwargs(winch))


def simulate_winch_loop(t, lengths_desired, gains, winch=None, lengths_initial=None, rates_desired=None,
                        sigma_length=0.0, delay=0.0, rate_filter=0.0, feedforward=False, seed=0,
                        match_delay=False, *, noise=None) -> WinchLoopResult:
    """Independent per-winch loops with the lengths measured directly: Eq. (46) on the
    winch model alone (no cabin), in Rust. Used for step responses and tuning.

    ``t`` uniform (N,); ``lengths_desired`` (N,) or (N, m); ``rates_desired`` (default
    central differences, ``numpy.gradient``); ``lengths_initial`` (default the first
    desired value); measurement ``delay`` [s] (whole samples) and Gaussian noise
    ``sigma_length`` [m] drawn from ``seed`` (counter-based, per sample), or ``noise``
    (N, m) given as is; ``match_delay`` compares with the reference delayed by the same
    number of samples."""
    t = V.as_float_array(t, "t")
    if t.ndim != 1 or t.size < 2 or not np.all(np.isfinite(t)):
        raise InputError("t: need a finite 1-D array of at least 2 times")
    dt = float(t[1] - t[0])
    if not dt > 0 or not np.allclose(np.diff(t), dt, rtol=1e-9, atol=0.0):
        raise InputError("t must be uniformly increasing")
    ld = V.as_float_array(lengths_desired, "lengths_desired")
    squeeze = ld.ndim == 1
    try:
        ld = ld.reshape(len(t), -1)
    except ValueError:
        raise InputError(f"lengths_desired: expected {len(t)} rows, got shape {np.shape(lengths_desired)}") from None
    m = ld.shape[1]
    if not np.all(np.isfinite(ld)):
        raise InputError("lengths_desired: non-finite values", name="lengths_desired")
    winch = _as_winch(winch)
    try:
        rd = np.gradient(ld, t, axis=0) if rates_desired is None else \
            V.as_float_array(rates_desired, "rates_desired").reshape(ld.shape)
        l_init = ld[0] if lengths_initial is None else \
            np.broadcast_to(V.as_float_array(lengths_initial, "lengths_initial"), (m,))
        if noise is not None:
            noise = V.as_float_array(noise, "noise").reshape(ld.shape)
    except ValueError as exc:  # a shape that does not fit (InputError is a ValueError too)
        if isinstance(exc, InputError):
            raise
        raise InputError(f"rates_desired / lengths_initial / noise: shapes do not fit {ld.shape} ({exc})") from None
    if not (np.all(np.isfinite(rd)) and np.all(np.isfinite(l_init)) and (noise is None or np.all(np.isfinite(noise)))):
        raise InputError("rates_desired, lengths_initial and noise must be finite")
    delay = V.real(delay, "delay", 0.0)
    sigma_length = V.real(sigma_length, "sigma_length", 0.0)
    rate_filter = V.real(rate_filter, "rate_filter", 0.0)
    seed = V.integer(seed, "seed", 0, 2**64 - 1)
    feedforward = V.flag(feedforward, "feedforward")
    match_delay = V.flag(match_delay, "match_delay")
    kp, ki, kd = _gain_arrays(gains, m)
    o = _winch_loop_arrays(dt, ld, rd, l_init, kp, ki, kd, winch, delay, rate_filter, feedforward, match_delay,
                           noise, seed, sigma_length)
    sat = {"command": o["saturated_command"], "rate": o["saturated_rate"], "accel": o["saturated_accel"]}
    res = WinchLoopResult(t, ld, o["actual"], o["measured"], ld - o["actual"], o["velocity"], o["u"],
                          o["u_unsaturated"], sat, {k: _events(v) for k, v in sat.items()})
    if squeeze:
        for name in ("lengths_desired", "lengths_actual", "lengths_measured", "length_error", "rates_actual", "u",
                     "u_unsaturated"):
            setattr(res, name, getattr(res, name)[:, 0])
        res.saturated = {k: v[:, 0] for k, v in res.saturated.items()}
        res.saturation_events = {k: int(v[0]) for k, v in res.saturation_events.items()}
    return res


def _zn(ku, tu, rule):
    a, ti, td = ZN_RULES[rule]
    kp = a * ku
    return PIDGains(kp, 0.0 if not math.isfinite(ti) else kp / (ti * tu), kp * td * tu)


def tune_pid(winch=None, delay=None, dt=0.01, method="zn", rule="no_overshoot", *, laser=None, reference=None,
             t_end=None, grid=None) -> Tuning:
    """Tune K_P, K_I, K_D for one actuator loop.

    ``method="zn"``: Ziegler–Nichols ultimate-cycle ``rule`` (:data:`ZN_RULES`: "P", "PI",
    "classic", "no_overshoot") on the linear winch with the effective delay
    ``L = delay + dt/2`` (measurement delay plus zero-order hold). ``method="grid"``:
    simulate the winch loop (Rust, with the winch's saturations) on ``reference``
    (callable t → desired length deviation; default a 1 cm step at 1 s followed by a
    1 cm/s ramp from half time) for every gain triple of ``grid`` (dict of arrays
    kp/ki/kd; default 0.25–1.5× the ZN gains) — all triples in one call, one channel each —
    and keep the least RMS length error (unstable or non-finite runs cost inf).
    ``delay`` defaults to ``laser.delay`` (or 0). Zero delay has no finite ultimate gain:
    give a grid.
    """
    if delay is None:
        delay = 0.0 if laser is None else _as_laser(laser).delay
    if not isinstance(rule, str) or rule not in ZN_RULES:
        raise InputError(f"rule must be one of {sorted(ZN_RULES)}, got {rule!r}", name="rule")
    V.choice(method, "method", ("zn", "grid"))
    dt = V.real(dt, "dt", 0.0, open_lo=True)
    delay = V.real(delay, "delay", 0.0)
    winch = _as_winch(winch)
    L = delay + dt / 2.0
    ku, tu = ultimate_point(winch, L)
    if method == "zn":
        if not math.isfinite(ku):
            raise InputError("no finite ultimate gain (zero delay): Ziegler-Nichols is not applicable")
        return Tuning(_zn(ku, tu, rule), f"zn-{rule}", ku, tu, L)
    if method != "grid":
        raise InputError("method must be 'zn' or 'grid'")
    if grid is None:
        if not math.isfinite(ku):
            raise InputError("give an explicit grid when the ultimate gain is infinite")
        g0 = _zn(ku, tu, rule)
        grid = {"kp": g0.kp * np.array([0.25, 0.5, 1.0, 1.5]), "ki": g0.ki * np.array([0.0, 0.5, 1.0, 2.0]),
                "kd": g0.kd * np.array([0.0, 0.5, 1.0])}
    t_end = max(10.0, 20 * (tu if math.isfinite(tu) else 1.0)) if t_end is None else \
        V.real(t_end, "t_end", 0.0, open_lo=True)
    t = np.arange(sample_count(t_end, dt) + 1) * dt
    if t.size < 2:
        raise InputError(f"t_end = {t_end:g} s must cover at least one step dt = {dt:g} s", name="t_end")
    if reference is None:
        half = t_end / 2
        reference = lambda s: 0.01 * (s >= 1.0) + 0.01 * np.maximum(s - half, 0.0)  # noqa: E731
    try:
        ref = V.as_float_array(reference(t), "reference(t)").reshape(len(t))
    except ValueError as exc:
        raise InputError(f"reference(t) must give one finite value per time sample ({exc})", name="reference") from None
    if not np.all(np.isfinite(ref)):
        raise InputError("reference(t) must give finite values", name="reference")
    try:
        kps, kis, kds = (V.as_float_array(grid[k], k).ravel() for k in ("kp", "ki", "kd"))
    except (KeyError, TypeError, ValueError):
        raise InputError("grid must be a dict of arrays 'kp', 'ki', 'kd'") from None
    if not all(np.all(np.isfinite(a)) for a in (kps, kis, kds)):
        raise InputError("grid: gains must be finite", name="grid")
    KP, KI, KD = (a.ravel() for a in np.meshgrid(kps, kis, kds, indexing="ij"))
    G = KP.size
    if G == 0:
        raise InputError("empty gain grid")
    ld = np.ascontiguousarray(np.broadcast_to(ref[:, None], (len(t), G)))
    rd = np.ascontiguousarray(np.broadcast_to(np.gradient(ref, t)[:, None], (len(t), G)))
    o = _winch_loop_arrays(dt, ld, rd, np.zeros(G), np.ascontiguousarray(KP), np.ascontiguousarray(KI),
                           np.ascontiguousarray(KD), winch, delay)
    e = ld - o["actual"]
    with np.errstate(over="ignore", invalid="ignore"):
        stable = np.all(np.isfinite(e), axis=0) & (np.max(np.abs(e), axis=0) < 1e3)
        cost = np.where(stable, np.sqrt(np.mean(np.where(stable, e, 0.0) ** 2, axis=0)), np.inf)
    table = np.column_stack([KP, KI, KD, cost])
    best = table[int(np.argmin(table[:, 3]))]
    return Tuning(PIDGains(*best[:3]), "grid", ku, tu, L, float(best[3]), table)
