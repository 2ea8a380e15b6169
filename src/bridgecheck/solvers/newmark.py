"""The one time-integration core of bridgecheck: Newmark's average-acceleration method.

Scheme (Newmark 1959; Bathe, *Finite Element Procedures*, §9.2.4): γ = 1/2, β = 1/4,
equilibrium enforced at t_{n+1}; unconditionally stable, second-order accurate, no numerical
damping, and it conserves the energy of an undamped linear time-invariant system exactly.

Coupled bridge–vehicle system (used by moving load, moving mass, sprung mass and VBI)
---------------------------------------------------------------------------------------
Bridge: generalised coordinates ``q`` with diagonal ``M_b, C_b, K_b``
(:class:`~bridgecheck.solvers.discretisation.BridgeBasis`). Axle ``a`` is at
``x_a(t) = x₀ + v·t − p_a``; the deck displacement under it is ``w_a = N(x_a)·q`` (``G`` = the
matrix of rows ``N(x_a)``, zero for an axle off the span: it rides on rigid ground).

Vehicle (static-equilibrium coordinates, so gravity and the static spring forces cancel and
the vehicle starts exactly at rest in its static state): "units" (a car for VBI, an axle for
the sprung-mass model) with internal DOFs ``u`` and ``n_w`` wheels each, wheels in close contact
(``z_w = w``). Per unit the 2×2-partitioned matrices of the suspension
``[[K_uu, K_uw], [K_wu, K_ww]]`` (and C alike), body masses ``M_uu`` and wheel masses ``M_w``.

Contact force (compression positive, static value P):
    ``F = P − M_w ẅ − (K_wu u + K_ww w + C_wu u̇ + C_ww ẇ)``
Bridge: ``M_b q̈ + C_b q̇ + K_b q = Gᵀ F``; units: ``M_uu ü + C_uu u̇ + K_uu u + C_uw ẇ + K_uw w = 0``.
Wheel kinematics: ``ẇ = G q̇``, ``ẅ = G q̈`` (paper's simplification, default) or, with
``convective=True``, the total derivatives ``ẇ = G q̇ + v G' q``, ``ẅ = G q̈ + 2v G' q̇ + v² G'' q``
(paper eq. (4)).

Step: the unit blocks of the Newmark effective matrix ``A = K_uu + a₀M_uu + a₁C_uu`` are constant
(factorised once), so each step condenses the vehicles onto the bridge coordinates (Schur
complement) — ``S = K̂_b + Gᵀ(E·G + v E₁·G' + v² M_w G'')`` with constant per-unit
``E = a₀M_w + a₁C_ww + K_ww − B_wA⁻¹B_u`` — solves the small n_b×n_b system and recovers ``u``.
This is the exact monolithic Newmark step of the coupled time-varying system (no iteration).
Many speeds are integrated at once (arrays shaped (n_speeds, ...), a common dt); a speed
leaves the batch when its passage has ended.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike, NDArray

from bridgecheck.errors import InputError, SolverError
from bridgecheck.solvers.discretisation import BridgeBasis

__all__ = [
    "BETA",
    "GAMMA",
    "MAX_TIME_STEP_S",
    "STEPS_PER_PERIOD",
    "Passage",
    "VehicleSystem",
    "auto_time_step",
    "integrate",
    "newmark_linear",
]

GAMMA = 0.5
BETA = 0.25
#: Hard ceiling of the automatic time step [s] (issue #3: ≤ 1 ms).
MAX_TIME_STEP_S = 1.0e-3
#: Steps per period of the highest frequency that must be resolved.
STEPS_PER_PERIOD = 20
#: A user time step must give at least this many steps per period of the fastest phenomenon
#: (highest acceleration frequency, axle passing frequency v/d_min) in a project file
#: (:func:`bridgecheck.model.project.load_project` refuses fewer); the Python API accepts fewer for
#: numerical studies and records a warning in ``Response.info["warnings"]`` (vehicle
#: frequencies included).
MIN_STEPS_PER_PERIOD = 10
#: Below this many steps per period (Nyquist: 2) the response aliases: refused everywhere.
NYQUIST_STEPS_PER_PERIOD = 2
#: Most time steps one passage may take (memory and time sanity limit).
MAX_STEPS = 5_000_000
#: Histories kept in memory by one batch at most (bytes); larger batches are split.
HISTORY_BUDGET_BYTES = 256 * 2**20


def auto_time_step(basis: BridgeBasis, vehicle_frequencies_hz: ArrayLike = ()) -> float:
    """Automatic time step: ``dt = min(1 ms, 1 / (20·f_max))``.

    ``f_max`` = the highest of (a) the bridge coordinates used for deck acceleration
    (f ≤ the EN 1990 A2.4.4.2.1 cut-off) and (b) the given vehicle frequencies. Bridge modes
    above the cut-off only contribute their (quasi-static) displacement, which the
    unconditionally stable average-acceleration rule reproduces without resolving their
    period; 20 steps per period give a period error (ωΔt)²/12 ≈ 0.8 % for the highest resolved
    frequency and ≈ 1e-4 for f1 of a typical bridge.
    """
    f = [basis.highest_acceleration_frequency_hz]
    vf = np.asarray(vehicle_frequencies_hz, dtype=float).ravel()
    if vf.size:
        f.append(float(vf.max()))
    return min(MAX_TIME_STEP_S, 1.0 / (STEPS_PER_PERIOD * max(f)))


def fastest_frequency_hz(
    acceleration_frequency_hz: float,
    speeds_m_s: ArrayLike,
    axle_positions_m: ArrayLike,
    vehicle_frequencies_hz: ArrayLike = (),
) -> tuple[float, str]:
    """The fastest phenomenon a time step must resolve: (frequency [Hz], what it is).

    Candidates: the highest bridge frequency kept for deck acceleration, the vehicles'
    frequencies and the axle passing frequency ``v_max / d_min`` (closest axles).
    """
    cands = [
        (float(acceleration_frequency_hz), "highest bridge frequency kept for deck acceleration")
    ]
    vf = np.asarray(vehicle_frequencies_hz, dtype=float).ravel()
    if vf.size:
        cands.append((float(vf.max()), "highest vehicle frequency"))
    p = np.asarray(axle_positions_m, dtype=float).ravel()
    sp = np.asarray(speeds_m_s, dtype=float).ravel()
    if p.size > 1 and sp.size:
        d_min = float(np.min(np.diff(np.sort(p))))
        if d_min > 0:
            cands.append(
                (
                    float(sp.max()) / d_min,
                    f"axle passing frequency v/d = {float(sp.max()):.4g} m/s / {d_min:.4g} m",
                )
            )
    return max(cands, key=lambda c: c[0])


def newmark_linear(
    M: ArrayLike,
    C: ArrayLike,
    K: ArrayLike,
    F: ArrayLike,
    dt: float,
    x0: ArrayLike | None = None,
    v0: ArrayLike | None = None,
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
    """Reference dense Newmark (γ=1/2, β=1/4) for ``M ẍ + C ẋ + K x = F(t)``.

    ``F`` has shape (n_t, n) at t = 0, dt, …; returns x, ẋ, ẍ of shape (n_t, n). Used by the
    tests (SDOF closed forms, FE nodal check); the solvers use :func:`integrate`.
    """
    M = np.atleast_2d(np.asarray(M, dtype=float))
    C = np.atleast_2d(np.asarray(C, dtype=float))
    K = np.atleast_2d(np.asarray(K, dtype=float))
    F = np.asarray(F, dtype=float)
    if F.ndim == 1:
        F = F[:, None]
    n_t, n = F.shape
    x = np.zeros((n_t, n))
    xd = np.zeros((n_t, n))
    xdd = np.zeros((n_t, n))
    if x0 is not None:
        x[0] = x0
    if v0 is not None:
        xd[0] = v0
    xdd[0] = np.linalg.solve(M, F[0] - C @ xd[0] - K @ x[0])
    a0, a1, a2 = 1 / (BETA * dt * dt), GAMMA / (BETA * dt), 1 / (BETA * dt)
    a3 = 1 / (2 * BETA) - 1
    Khat = K + a0 * M + a1 * C
    from scipy.linalg import lu_factor, lu_solve

    lu = lu_factor(Khat)
    for i in range(n_t - 1):
        r = F[i + 1] + M @ (a0 * x[i] + a2 * xd[i] + a3 * xdd[i]) + C @ (a1 * x[i] + xd[i])
        x[i + 1] = lu_solve(lu, r)
        xdd[i + 1] = a0 * (x[i + 1] - x[i]) - a2 * xd[i] - a3 * xdd[i]
        xd[i + 1] = xd[i] + dt * ((1 - GAMMA) * xdd[i] + GAMMA * xdd[i + 1])
    return x, xd, xdd


@dataclass(frozen=True, eq=False)
class VehicleSystem:
    """Linear vehicle model seen by the integration core (static-equilibrium coordinates).

    Axles are numbered unit-major: axle ``k·n_w + j`` is wheel ``j`` of unit ``k``.

    Attributes:
        axle_positions_m: (n_ax,) distance behind the first axle.
        static_loads_n: (n_ax,) static contact force P (gravity load of the axle).
        wheel_mass_kg: (n_ax,) mass rigidly following the deck (wheelset, unsprung mass,
            or the whole axle mass in the moving-mass model; zeros → moving load).
        n_w: wheels per unit.
        m_uu, c_uu, k_uu: (n_units, n_u, n_u) unit internal matrices (n_u may be 0).
        c_uw, k_uw: (n_units, n_u, n_w) coupling of unit DOFs and wheel displacements.
        c_ww, k_ww: (n_units, n_w, n_w) suspension seen by the wheels.
        body_dof: index in ``u`` of the DOF reported as "body acceleration" (None → none).
    """

    axle_positions_m: NDArray[np.float64]
    static_loads_n: NDArray[np.float64]
    wheel_mass_kg: NDArray[np.float64]
    n_w: int = 1
    m_uu: NDArray[np.float64] | None = None
    c_uu: NDArray[np.float64] | None = None
    k_uu: NDArray[np.float64] | None = None
    c_uw: NDArray[np.float64] | None = None
    k_uw: NDArray[np.float64] | None = None
    c_ww: NDArray[np.float64] | None = None
    k_ww: NDArray[np.float64] | None = None
    body_dof: int | None = None

    @property
    def n_axles(self) -> int:
        return int(self.axle_positions_m.shape[0])

    @property
    def n_units(self) -> int:
        return self.n_axles // self.n_w

    @property
    def n_u(self) -> int:
        return 0 if self.m_uu is None else int(self.m_uu.shape[1])

    def check(self) -> None:
        n_ax, nw = self.n_axles, self.n_w
        if n_ax % nw:
            raise SolverError(f"{n_ax} axles are not a whole number of {nw}-wheel units")
        nun, nu = self.n_units, self.n_u
        shapes = {
            "static_loads_n": (self.static_loads_n, (n_ax,)),
            "wheel_mass_kg": (self.wheel_mass_kg, (n_ax,)),
        }
        if nu:
            for name, sh in (
                ("m_uu", (nun, nu, nu)),
                ("c_uu", (nun, nu, nu)),
                ("k_uu", (nun, nu, nu)),
                ("c_uw", (nun, nu, nw)),
                ("k_uw", (nun, nu, nw)),
            ):
                shapes[name] = (getattr(self, name), sh)
        for name in ("c_ww", "k_ww"):
            if getattr(self, name) is not None:
                shapes[name] = (getattr(self, name), (nun, nw, nw))
        for name, (arr, sh) in shapes.items():
            if arr is None or np.shape(arr) != sh:
                raise SolverError(f"VehicleSystem.{name} has shape {np.shape(arr)}, expected {sh}")

    def static_frequencies_hz(self) -> NDArray[np.float64]:
        """Natural frequencies of the units with their wheels held fixed (rigid ground) [Hz]."""
        if not self.n_u:
            return np.zeros(0)
        from scipy.linalg import eigh

        out = []
        for k in range(self.n_units):
            w2 = eigh(self.k_uu[k], self.m_uu[k], eigvals_only=True)
            out.append(np.sqrt(np.clip(w2, 0, None)) / (2 * math.pi))
        return np.concatenate(out)


@dataclass(frozen=True, eq=False)
class Passage:
    """Raw result of one speed from :func:`integrate` (time origin: first axle at x = 0)."""

    speed_m_s: float
    time_s: NDArray[np.float64] | None
    displacement_m: NDArray[np.float64] | None
    velocity_m_s: NDArray[np.float64] | None
    acceleration_m_s2: NDArray[np.float64] | None
    max_displacement_m: float
    time_of_max_displacement_s: float
    max_acceleration_m_s2: float
    time_of_max_acceleration_s: float
    n_steps: int
    body_acceleration_m_s2: NDArray[np.float64] | None = None
    contact_force_n: NDArray[np.float64] | None = None
    max_body_acceleration_m_s2: NDArray[np.float64] | None = None
    min_contact_force_n: NDArray[np.float64] | None = None
    max_contact_force_n: NDArray[np.float64] | None = None
    states: dict[str, NDArray[np.float64]] = field(default_factory=dict)


def _tu(w: NDArray[np.float64], nun: int, nw: int) -> NDArray[np.float64]:
    """Per-axle (speed, axle) array → per-unit (unit, speed, wheel) view."""
    return w.reshape(w.shape[0], nun, nw).transpose(1, 0, 2)


def _fu(a: NDArray[np.float64]) -> NDArray[np.float64]:
    """Per-unit (unit, speed, wheel) array → per-axle (speed, axle)."""
    return a.transpose(1, 0, 2).reshape(a.shape[1], -1)


def _mv(a: NDArray[np.float64], b: NDArray[np.float64]) -> NDArray[np.float64]:
    """Batched matrix–vector product over the last axes: (…, i, j) @ (…, j) → (…, i)."""
    return np.matmul(a, b[..., None])[..., 0]


def integrate(
    basis: BridgeBasis,
    system: VehicleSystem,
    speeds_m_s: ArrayLike,
    dt: float,
    n_steps: ArrayLike,
    *,
    x_out_m: ArrayLike,
    x_mid_m: float | None = None,
    front_x0_m: float = 0.0,
    convective: bool = False,
    keep_histories: bool = True,
    keep_states: bool = False,
    q0: ArrayLike | None = None,
    qd0: ArrayLike | None = None,
) -> list[Passage]:
    """Integrate the coupled system for many speeds at once (see the module docstring).

    Args:
        basis: bridge discretisation.
        system: vehicle model (wheel masses zero and no units → moving load).
        speeds_m_s: (n_s,) speeds (≥ 0).
        dt: time step [s].
        n_steps: steps to take per speed (scalar or (n_s,)).
        x_out_m: points where histories are kept.
        x_mid_m: point of the maxima (default midspan).
        front_x0_m: position of the first axle at t = 0 (0 → on the left bearing; < 0 → the
            train starts on the approach).
        convective: keep the convective terms of the wheel kinematics.
        keep_histories: keep time histories (else maxima only).
        keep_states: also keep q, q̇, u, u̇ histories (tests: energy).
        q0, qd0: initial bridge coordinates / velocities (default rest); q0 ≠ 0 only with no
            axle on the span at t = 0.

    Returns one :class:`Passage` per speed, in the order given.
    """
    system.check()
    speeds = np.atleast_1d(np.asarray(speeds_m_s, dtype=float))
    ns_all = np.broadcast_to(np.asarray(n_steps, dtype=np.int64), speeds.shape).copy()
    if not (np.isfinite(dt) and dt > 0):
        raise InputError("settings.time_step_s", dt, "a finite number > 0 (seconds)")
    x_out = np.atleast_1d(np.asarray(x_out_m, dtype=float))
    n_hist = x_out.size * 3 + (system.n_units + system.n_axles)
    if keep_states:
        n_hist += 2 * basis.n + 2 * system.n_units * system.n_u
    # split into batches whose histories fit the memory budget
    out: list[Passage | None] = [None] * speeds.size
    order = np.argsort(-ns_all, kind="stable")
    chunks: list[NDArray[np.int64]] = []
    if keep_histories:
        cur: list[int] = []
        for i in order:
            trial = cur + [int(i)]
            if cur and (int(ns_all[trial[0]]) + 1) * len(trial) * n_hist * 8 > HISTORY_BUDGET_BYTES:
                chunks.append(np.array(cur))
                trial = [int(i)]
            cur = trial
        chunks.append(np.array(cur))
    else:
        chunks.append(order)
    for ch in chunks:
        res = _integrate_batch(
            basis,
            system,
            speeds[ch],
            dt,
            ns_all[ch],
            x_out,
            x_mid_m,
            front_x0_m,
            convective,
            keep_histories,
            keep_states,
            q0,
            qd0,
        )
        for i, r in zip(ch, res):
            out[int(i)] = r
    return out  # type: ignore[return-value]


def _integrate_batch(
    basis: BridgeBasis,
    sysm: VehicleSystem,
    v: NDArray[np.float64],
    dt: float,
    nsteps: NDArray[np.int64],
    x_out: NDArray[np.float64],
    x_mid: float | None,
    x0: float,
    conv: bool,
    keep_h: bool,
    keep_s: bool,
    q0: ArrayLike | None,
    qd0: ArrayLike | None,
) -> list[Passage]:
    # speeds sorted so that the active ones are always a prefix
    order = np.argsort(-nsteps, kind="stable")
    v = v[order]
    nsteps = nsteps[order]
    ns = v.size
    nb = basis.n
    p = sysm.axle_positions_m
    P = sysm.static_loads_n
    mw = sysm.wheel_mass_kg
    n_ax, nw, nun, nu = sysm.n_axles, sysm.n_w, sysm.n_units, sysm.n_u
    a0 = 1.0 / (BETA * dt * dt)
    a1 = GAMMA / (BETA * dt)
    a2 = 1.0 / (BETA * dt)
    mb, cb, kb = basis.mass, basis.damping, basis.stiffness
    S0 = kb + a0 * mb + a1 * cb
    S0mat = np.diag(S0)
    has_mass = bool(np.any(mw != 0.0))
    has_w_springs = sysm.k_ww is not None and bool(np.any(sysm.k_ww != 0) or np.any(sysm.c_ww != 0))
    lti = not has_mass and nu == 0 and not has_w_springs
    eye_w = np.eye(nw)
    mw_u = mw.reshape(nun, nw)
    cww = sysm.c_ww if sysm.c_ww is not None else np.zeros((nun, nw, nw))
    kww = sysm.k_ww if sysm.k_ww is not None else np.zeros((nun, nw, nw))
    cwwT = np.ascontiguousarray(np.swapaxes(cww, 1, 2))
    kwwT = np.ascontiguousarray(np.swapaxes(kww, 1, 2))
    E = a0 * mw_u[:, :, None] * eye_w + a1 * cww + kww
    E1 = 2 * a1 * mw_u[:, :, None] * eye_w + cww
    if nu:
        A = sysm.k_uu + a0 * sysm.m_uu + a1 * sysm.c_uu
        Ainv = np.linalg.inv(A)
        Bu = sysm.k_uw + a1 * sysm.c_uw  # (nun, nu, nw)
        Bw = np.swapaxes(Bu, 1, 2)  # (nun, nw, nu)
        cwu = np.swapaxes(sysm.c_uw, 1, 2)
        kwu = np.swapaxes(sysm.k_uw, 1, 2)
        AinvBu = Ainv @ Bu
        AinvCuw = Ainv @ sysm.c_uw
        E = E - Bw @ AinvBu
        E1 = E1 - Bw @ AinvCuw
        tr = lambda a: np.ascontiguousarray(np.swapaxes(a, 1, 2))  # noqa: E731
        muuT, cuuT, cuwT, AinvT = tr(sysm.m_uu), tr(sysm.c_uu), tr(sysm.c_uw), tr(Ainv)
        cwuT, kwuT, BwT = tr(cwu), tr(kwu), tr(Bw)
        AinvBuT, AinvCuwT = tr(AinvBu), tr(AinvCuw)
    # output rows
    phi_out = basis.shape(x_out)  # (nx, nb)
    phi_out_acc = phi_out * basis.accel_mask
    xm = 0.5 * basis.span_m if x_mid is None else float(x_mid)
    phi_mid = basis.shape(np.array(xm))  # (nb,)
    phi_mid_acc = phi_mid * basis.accel_mask
    nx = x_out.size
    nmax = int(nsteps.max()) if ns else 0
    # state
    q = np.zeros((ns, nb))
    qd = np.zeros((ns, nb))
    if q0 is not None:
        q[:] = np.asarray(q0, dtype=float)
    if qd0 is not None:
        qd[:] = np.asarray(qd0, dtype=float)
    x_start = x0 - p
    if q0 is not None and np.any((x_start >= 0) & (x_start <= basis.span_m)) and np.any(q != 0):
        raise SolverError("q0 ≠ 0 needs no axle on the span at t = 0")
    qdd = (-kb * q - cb * qd) / mb
    # vehicle state in layout (unit, speed, dof) so that per-unit products are BLAS matmuls
    u = np.zeros((nun, ns, nu))
    ud = np.zeros((nun, ns, nu))
    udd = np.zeros((nun, ns, nu))
    # records
    maxd = np.zeros(ns)
    tmaxd = np.zeros(ns)
    maxa = np.zeros(ns)
    tmaxa = np.zeros(ns)
    rec_veh = nu > 0 or has_mass
    if rec_veh:
        body_max = np.zeros((ns, nun)) if nu and sysm.body_dof is not None else None
        fmin = np.tile(P, (ns, 1))
        fmax = np.tile(P, (ns, 1))
    if keep_h:
        hd = np.zeros((nmax + 1, ns, nx))
        hv = np.zeros((nmax + 1, ns, nx))
        ha = np.zeros((nmax + 1, ns, nx))
        hd[0] = q @ phi_out.T
        hv[0] = qd @ phi_out.T
        ha[0] = qdd @ phi_out_acc.T
        if rec_veh:
            hb = np.zeros((nmax + 1, ns, nun)) if body_max is not None else None
            hf = np.zeros((nmax + 1, ns, n_ax))
            hf[0] = P
    if keep_s:
        sq = np.zeros((nmax + 1, ns, nb))
        sqd = np.zeros((nmax + 1, ns, nb))
        su = np.zeros((nmax + 1, ns, nun, nu))
        sud = np.zeros((nmax + 1, ns, nun, nu))
        sq[0], sqd[0] = q, qd
    d0 = q @ phi_mid
    maxd[:] = np.abs(d0)
    maxa[:] = np.abs(qdd @ phi_mid_acc)
    # number active at each step (prefix length)
    steps = np.arange(1, nmax + 1)
    n_active = np.searchsorted(-nsteps, -steps, side="right")
    for n in range(nmax):
        na = int(n_active[n])
        t = (n + 1) * dt
        vv = v[:na]
        qa, qda, qdda = q[:na], qd[:na], qdd[:na]
        x = vv[:, None] * t + x_start  # (na, n_ax)
        G = basis.shape(x)  # (na, n_ax, nb)
        qt = a0 * qa + a2 * qda + qdda
        qh = a1 * qa + qda
        if lti:
            Rq = mb * qt + cb * qh + np.matmul(P, G)
            qn = Rq / S0
        else:
            W = np.matmul(G, np.stack((qt, qh), axis=2))  # (na, n_ax, 2)
            wqt = W[..., 0]
            wqh = W[..., 1]
            rw = P + mw * wqt
            if has_w_springs:
                rw += _fu(_tu(wqh, nun, nw) @ cwwT)
            if conv:
                G1 = basis.shape(x, 1)
                G2 = basis.shape(x, 2)
                rw += 2.0 * vv[:, None] * mw * _mv(G1, qh)
            if nu:
                ua, uda, udda = u[:, :na], ud[:, :na], udd[:, :na]
                ut = a0 * ua + a2 * uda + udda
                uh = a1 * ua + uda
                Ru = ut @ muuT + uh @ cuuT + _tu(wqh, nun, nw) @ cuwT
                y = Ru @ AinvT
                rw += _fu(uh @ cwuT - y @ BwT)
            Rq = mb * qt + cb * qh + np.matmul(rw[:, None, :], G)[:, 0, :]
            EG = np.matmul(E, G.reshape(na, nun, nw, nb)).reshape(na, n_ax, nb)
            Gt = np.swapaxes(G, 1, 2)
            S = np.matmul(Gt, EG) + S0mat
            if conv:
                E1G1 = np.matmul(E1, G1.reshape(na, nun, nw, nb)).reshape(na, n_ax, nb)
                S += vv[:, None, None] * np.matmul(Gt, E1G1)
                S += (vv * vv)[:, None, None] * np.matmul(Gt, (mw[:, None] * G2))
            qn = np.linalg.solve(S, Rq[..., None])[..., 0]
            if nu:
                z = _tu(_mv(G, qn), nun, nw)
                un = y - z @ AinvBuT
                if conv:
                    un -= vv[None, :, None] * (_tu(_mv(G1, qn), nun, nw) @ AinvCuwT)
        qddn = a0 * (qn - qa) - a2 * qda - qdda
        qdn = qda + (0.5 * dt) * (qdda + qddn)
        q[:na], qd[:na], qdd[:na] = qn, qdn, qddn
        if nu:
            uddn = a0 * (un - ua) - a2 * uda - udda
            udn = uda + (0.5 * dt) * (udda + uddn)
            u[:, :na], ud[:, :na], udd[:, :na] = un, udn, uddn
        # records
        dm = np.abs(qn @ phi_mid)
        am = np.abs(qddn @ phi_mid_acc)
        up = dm > maxd[:na]
        maxd[:na] = np.where(up, dm, maxd[:na])
        tmaxd[:na] = np.where(up, t, tmaxd[:na])
        up = am > maxa[:na]
        maxa[:na] = np.where(up, am, maxa[:na])
        tmaxa[:na] = np.where(up, t, tmaxa[:na])
        if rec_veh:
            st = np.stack((qn, qdn, qddn), axis=2)
            Wn = np.matmul(G, st)  # (na, n_ax, 3): w, ẇ, ẅ (= G·)
            w_, wd_, wdd_ = Wn[..., 0], Wn[..., 1], Wn[..., 2]
            if conv:
                W1 = np.matmul(G1, st[..., :2])
                W2 = _mv(G2, qn)
                wd_ = wd_ + vv[:, None] * W1[..., 0]
                wdd_ = wdd_ + 2 * vv[:, None] * W1[..., 1] + (vv * vv)[:, None] * W2
            F = P - mw * wdd_
            if has_w_springs:
                fw = _tu(w_, nun, nw) @ kwwT + _tu(wd_, nun, nw) @ cwwT
                if nu:
                    fw += un @ kwuT + udn @ cwuT
                F -= _fu(fw)
            elif nu:
                F -= _fu(un @ kwuT + udn @ cwuT)
            np.minimum(fmin[:na], F, out=fmin[:na])
            np.maximum(fmax[:na], F, out=fmax[:na])
            if body_max is not None:
                ba = uddn[..., sysm.body_dof].T
                np.maximum(body_max[:na], np.abs(ba), out=body_max[:na])
        if keep_h:
            hd[n + 1, :na] = qn @ phi_out.T
            hv[n + 1, :na] = qdn @ phi_out.T
            ha[n + 1, :na] = qddn @ phi_out_acc.T
            if rec_veh:
                hf[n + 1, :na] = F
                if body_max is not None:
                    hb[n + 1, :na] = ba
        if keep_s:
            sq[n + 1, :na], sqd[n + 1, :na] = qn, qdn
            if nu:
                su[n + 1, :na], sud[n + 1, :na] = un.transpose(1, 0, 2), udn.transpose(1, 0, 2)
        if not np.all(np.isfinite(qn)):
            raise SolverError(f"integration diverged at t = {t:.4g} s (non-finite response)")
    res: list[Passage] = [None] * ns  # type: ignore[list-item]
    for i in range(ns):
        k = int(nsteps[i]) + 1
        t_off = (-x0 / v[i]) if (x0 != 0 and v[i] > 0) else 0.0
        tt = np.arange(k) * dt - t_off
        st: dict[str, NDArray[np.float64]] = {}
        if keep_s:
            st = {
                "q": sq[:k, i].copy(),
                "qd": sqd[:k, i].copy(),
                "u": su[:k, i].copy(),
                "ud": sud[:k, i].copy(),
            }
        res[i] = Passage(
            speed_m_s=float(v[i]),
            time_s=tt if keep_h else None,
            displacement_m=hd[:k, i].copy() if keep_h else None,
            velocity_m_s=hv[:k, i].copy() if keep_h else None,
            acceleration_m_s2=ha[:k, i].copy() if keep_h else None,
            max_displacement_m=float(maxd[i]),
            time_of_max_displacement_s=float(tmaxd[i] - t_off),
            max_acceleration_m_s2=float(maxa[i]),
            time_of_max_acceleration_s=float(tmaxa[i] - t_off),
            n_steps=k - 1,
            body_acceleration_m_s2=(
                hb[:k, i].copy() if keep_h and rec_veh and body_max is not None else None
            ),
            contact_force_n=hf[:k, i].copy() if keep_h and rec_veh else None,
            max_body_acceleration_m_s2=(
                body_max[i].copy() if rec_veh and body_max is not None else None
            ),
            min_contact_force_n=fmin[i].copy() if rec_veh else None,
            max_contact_force_n=fmax[i].copy() if rec_veh else None,
            states=st,
        )
    back = np.empty(ns, dtype=np.int64)
    back[order] = np.arange(ns)
    return [res[int(j)] for j in back]


# ------------------------------------------------------------------ solver plumbing
def check_speeds(speeds_m_s: ArrayLike) -> NDArray[np.float64]:
    """Validate speeds [m/s]: finite, > 0 and ≤ 200 m/s (720 km/h)."""
    try:
        s = np.atleast_1d(np.asarray(speeds_m_s, dtype=float))
    except (TypeError, ValueError):
        raise InputError(
            "speed_m_s", speeds_m_s, "a number or a sequence of numbers (m/s)"
        ) from None
    if s.ndim != 1 or s.size == 0:
        raise InputError("speed_m_s", speeds_m_s, "a number or a non-empty 1-D sequence (m/s)")
    bad = ~np.isfinite(s) | (s <= 0) | (s > 200.0)
    if np.any(bad):
        raise InputError(
            "speed_m_s",
            float(s[np.argmax(bad)]),
            "a finite speed in (0, 200] m/s",
            "is the value in km/h? use kmh_to_ms",
        )
    return s


def run_passages(
    model: str,
    bridge: object,
    train: object,
    system: VehicleSystem,
    speeds_m_s: ArrayLike,
    settings: object,
    *,
    vehicle_frequencies_hz: ArrayLike = (),
    per_car_body: bool = True,
    info: dict[str, object] | None = None,
    front_x0_m: float = 0.0,
) -> list[object]:
    """Settings → basis, time step and durations; integrate; wrap into :class:`Response`.

    Passage: from the first axle at x = 0 (or ``front_x0_m`` < 0 on the approach) until
    ``free_vibration_s`` (None → 2 periods of f1) after the last axle has left the span.
    """
    from bridgecheck.model import validate as vd
    from bridgecheck.solvers.base import Response, SolverSettings, VehicleResponse
    from bridgecheck.solvers.discretisation import make_basis

    st: SolverSettings = settings  # type: ignore[assignment]
    speeds = check_speeds(speeds_m_s)
    basis = make_basis(bridge, st)  # type: ignore[arg-type]
    if st.time_step_s is None:
        dt = auto_time_step(basis, vehicle_frequencies_hz)
        dt_rule = "auto: min(1 ms, 1/(20 f_max))"
    else:
        dt = vd.positive("settings.time_step_s", st.time_step_s, unit="s", maximum=0.1)
        dt_rule = "given"
    f_fast, what = fastest_frequency_hz(
        basis.highest_acceleration_frequency_hz,
        speeds,
        train.positions_m,  # type: ignore[attr-defined]
        vehicle_frequencies_hz,
    )
    warnings: list[str] = []
    if st.time_step_s is not None:
        # refusal: the bridge and the loading only (a stiff vehicle part, e.g. a vanishing
        # sprung mass in a limit study, is integrated stably by the average-acceleration rule)
        f_hard, what_hard = fastest_frequency_hz(
            basis.highest_acceleration_frequency_hz, speeds, train.positions_m
        )  # type: ignore[attr-defined]
        if dt > 1.0 / (NYQUIST_STEPS_PER_PERIOD * f_hard) * (1 + 1e-9):
            raise InputError(
                "settings.time_step_s",
                st.time_step_s,
                f"at most {1.0 / (MIN_STEPS_PER_PERIOD * f_hard):.4g} s "
                f"({MIN_STEPS_PER_PERIOD} steps per period of the {what_hard}, "
                f"{f_hard:.4g} Hz; under {NYQUIST_STEPS_PER_PERIOD} it aliases)",
                "leave time_step_s unset for the automatic step",
            )
        if dt > 1.0 / (MIN_STEPS_PER_PERIOD * f_fast) * (1 + 1e-9):
            warnings.append(
                f"time_step_s = {dt:g} s gives {1.0 / (dt * f_fast):.3g} steps per "
                f"period of the {what} ({f_fast:.4g} Hz), fewer than "
                f"{MIN_STEPS_PER_PERIOD}: under-resolved"
            )
    L = bridge.span_m  # type: ignore[attr-defined]
    f1 = bridge.first_frequency_hz  # type: ignore[attr-defined]
    free = (
        2.0 / f1
        if st.free_vibration_s is None
        else vd.non_negative("settings.free_vibration_s", st.free_vibration_s, unit="s")
    )
    dur = (L + train.length_m - front_x0_m) / speeds + free  # type: ignore[attr-defined]
    nsteps = np.ceil(dur / dt - 1e-9).astype(np.int64)
    if int(nsteps.max()) > MAX_STEPS:
        long_free = free > float(dur.max()) - free
        raise InputError(
            "settings.free_vibration_s" if long_free else "settings.time_step_s",
            free if long_free else dt,
            f"a passage of at most {MAX_STEPS} time steps (this one needs "
            f"{int(nsteps.max())}: {float(dur.max()):.4g} s at {dt:.3g} s)",
        )
    if st.output_x_m:
        x_out = np.array(
            [
                vd.in_range(f"settings.output_x_m[{i}]", x, 0.0, L, unit="m")
                for i, x in enumerate(st.output_x_m)
            ]
        )
    else:
        x_out = np.array([0.5 * L])
    static = bridge.max_static_deflection(train)[0]  # type: ignore[attr-defined]
    passages = integrate(
        basis,
        system,
        speeds,
        dt,
        nsteps,
        x_out_m=x_out,
        convective=bool(st.convective_terms),
        keep_histories=st.keep_histories,
        front_x0_m=front_x0_m,
    )
    for ps in passages:
        if not (math.isfinite(ps.max_displacement_m) and math.isfinite(ps.max_acceleration_m_s2)):
            raise SolverError(
                f"{model}: non-finite response at {ps.speed_m_s * 3.6:.6g} km/h "
                "(the integration diverged)"
            )
    base_info: dict[str, object] = {
        "time_step_s": dt,
        "time_step_rule": dt_rule,
        "fastest_frequency_hz": f_fast,
        "discretisation": basis.kind,
        "n_coordinates": basis.n,
        "acceleration_cutoff_hz": basis.cutoff_hz,
        "free_vibration_s": free,
        **basis.info,
    }
    if info:
        base_info.update(info)
    if warnings:
        base_info["warnings"] = tuple(warnings)
    out = []
    for ps in passages:
        inf = dict(base_info)
        inf["n_steps"] = ps.n_steps
        veh = None
        if ps.min_contact_force_n is not None:
            P = system.static_loads_n
            inf["min_contact_force_n"] = ps.min_contact_force_n
            inf["max_contact_force_n"] = ps.max_contact_force_n
            inf["max_wheel_unloading_ratio"] = float(np.max((P - ps.min_contact_force_n) / P))
            if ps.max_body_acceleration_m_s2 is not None:
                inf["max_body_acceleration_m_s2"] = ps.max_body_acceleration_m_s2
            if ps.contact_force_n is not None:
                body = ps.body_acceleration_m_s2
                if body is None:
                    body = np.zeros((ps.contact_force_n.shape[0], 0))
                veh = VehicleResponse(
                    body_acceleration_m_s2=body, contact_force_n=ps.contact_force_n
                )
        out.append(
            Response(
                model=model,
                train=train.name,
                speed_m_s=ps.speed_m_s,
                x_m=x_out,  # type: ignore[attr-defined]
                time_s=ps.time_s,
                displacement_m=ps.displacement_m,
                velocity_m_s=ps.velocity_m_s,
                acceleration_m_s2=ps.acceleration_m_s2,
                max_displacement_m=ps.max_displacement_m,
                time_of_max_displacement_s=ps.time_of_max_displacement_s,
                max_acceleration_m_s2=ps.max_acceleration_m_s2,
                time_of_max_acceleration_s=ps.time_of_max_acceleration_s,
                static_displacement_m=static,
                vehicle=veh,
                settings=st,
                info=inf,
            )
        )
    return out
