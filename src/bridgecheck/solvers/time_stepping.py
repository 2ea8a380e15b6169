"""The coupled bridge–vehicle integration: one Newmark step of the whole system, many speeds.

Used by moving load (time-stepped), moving mass, sprung mass and VBI.

Bridge: generalised coordinates ``q`` with diagonal ``M_b, C_b, K_b``
(:class:`~bridgecheck.solvers.basis.BridgeBasis`). Axle ``a`` is at ``x_a(t) = x₀ + v·t − p_a``;
the deck displacement under it is ``w_a = N(x_a)·q`` (``G`` = the matrix of rows ``N(x_a)``,
zero for an axle off the deck: it rides on rigid ground).

Vehicle (:class:`~bridgecheck.solvers.vehicle_system.VehicleSystem`): units with DOFs ``u`` and
wheels whose displacement ``z`` follows the contact condition (downward positive):

    z = w(x) − r(x),   ż = G q̇ − v r′,   z̈ = G q̈ − v² r″            (1)

with ``r`` the rail elevation (positive upward, :mod:`bridgecheck.solvers.track`; 0 on a
smooth track). With ``convective=True`` the total derivatives of w are kept (paper eq. (4)):
``ż += v G′ q``, ``z̈ += 2v G′ q̇ + v² G″ q``.

Equations of motion:

    contact force  F = P − M_w z̈ − (K_wu u + K_ww z + C_wu u̇ + C_ww ż)       (2)
    bridge         M_b q̈ + C_b q̇ + K_b q = Gᵀ F                              (3)
    units          M_uu ü + C_uu u̇ + K_uu u + C_uw ż + K_uw z = 0              (4)

One step (:func:`_newmark_step`): with the Newmark predictors ``q̃ = a₀q + a₂q̇ + q̈`` and
``q̂ = a₁q + q̇`` (so ``q̈_{n+1} = a₀q_{n+1} − q̃``, ``q̇_{n+1} = a₁q_{n+1} − q̂``) eq. (4) at
t_{n+1} gives ``A u_{n+1} = R_u − B_u G q_{n+1}`` with the constant ``A = K_uu + a₀M_uu + a₁C_uu``
and ``B_u = K_uw + a₁C_uw``. Substituting into (2)–(3) condenses the vehicles onto the bridge
(Schur complement):

    S q_{n+1} = M_b q̃ + C_b q̂ + Gᵀ r_w,   S = K̂_b + Gᵀ(E G + v E₁ G′ + v² M_w G″)   (5)

with ``K̂_b = K_b + a₀M_b + a₁C_b`` and the constant per-unit ``E = a₀M_w + a₁C_ww + K_ww −
B_w A⁻¹ B_u``, ``E₁ = 2a₁M_w + C_ww − B_w A⁻¹ C_uw`` (:func:`condense_units`). The small n×n
system is solved and ``u`` recovered: the exact monolithic Newmark step of the coupled
time-varying system (no iteration between subsystems).

Start: the bridge at rest; on a smooth track the units at rest in their static state; on a rail
profile each unit starts in the static state of its wheels' displacements ``z(0)``
(``K_uu u + K_uw z = 0``) moving with the quasi-static velocity ``u̇ = −K_uu⁻¹K_uw ż(0)`` and
``ü(0)`` from eq. (4): exact steady state on a constant or uniformly graded profile (a constant
profile gives the smooth-track response, a grade gives no start transient). Given start states
(:class:`UnitStart`, e.g. a plain-track run's state where the train reaches the deck) replace
the units' start, with every unit moving from it.

Many speeds are integrated at once (arrays shaped (n_speeds, …), a common Δt); speeds are sorted
by their number of steps so the active ones are always a prefix, and a speed leaves the batch
when its passage has ended.

Envelopes and bending moments (:class:`EnvelopeRequest`, numpy path only — the compiled kernel
does not form them): running maxima of |w|, |a| and of M, −M at the envelope points, and
bending-moment histories at the output points, in the mode-acceleration form

    M(x) = Σ_a F_a IL_M(x, x_a) − EI(x) Σ_n N_n''(x) (q_n − q_n^qs),   q^qs = K_b⁻¹ Gᵀ F

with the contact forces F of the step (the axle loads for moving loads), the exact static
influence line IL_M of the structure and the basis' second derivatives N'': the static part is
exact and the dynamic remainder converges fast in the number of coordinates.
"""

from __future__ import annotations

import functools
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike, NDArray

from bridgecheck.errors import InputError, SolverError
from bridgecheck.solvers.basis import BridgeBasis
from bridgecheck.solvers.envelopes import RawEnvelope
from bridgecheck.solvers.newmark import HISTORY_BUDGET_BYTES, NewmarkCoefficients
from bridgecheck.solvers.track import RailProfile
from bridgecheck.solvers.vehicle_system import VehicleSystem

__all__ = ["EnvelopeRequest", "Passage", "UnitStart", "integrate"]

Array = NDArray[np.float64]


@dataclass(frozen=True, eq=False)
class EnvelopeRequest:
    """What the numpy path measures besides today's outputs (module docstring).

    Attributes:
        x_m: (n_e,) points of the running maxima (:func:`~.envelopes.envelope_points`).
        influence_moment: ``(x (n_x,), load positions (n_a,)) ↦ IL_M (n_a, n_x)`` [N·m/N],
            sagging positive, zero for loads off the deck.
        ei_at: ``x ↦ EI(x)`` [N·m²] (at a support: the span on its right).
        moments_at_outputs: also keep bending-moment histories at the output points.
    """

    x_m: Array
    influence_moment: Callable[[Array, Array], Array]
    ei_at: Callable[[Array], Array]
    moments_at_outputs: bool = True


@dataclass(frozen=True, eq=False)
class UnitStart:
    """The units' state at the start of each speed's passage: u, u̇, ü, each
    (n_speeds, n_units, n_u) in the order of the speeds given to :func:`integrate`."""

    u: Array
    ud: Array
    udd: Array

    def arrays(self) -> tuple[Array, Array, Array]:
        return self.u, self.ud, self.udd

    def check(self, n_speeds: int, n_units: int, n_u: int) -> None:
        """One SolverError when the shapes do not fit or a value is not finite."""
        want = (n_speeds, n_units, n_u)
        for name, a in zip(("u", "ud", "udd"), self.arrays(), strict=True):
            if np.shape(a) != want or not np.all(np.isfinite(a)):
                raise SolverError(
                    f"unit start {name}: shape {np.shape(a)}, wanted {want} of finite values"
                )

    def take(self, rows: NDArray[np.int64]) -> UnitStart:
        """The states of the speeds ``rows`` (a batch)."""
        return UnitStart(u=self.u[rows], ud=self.ud[rows], udd=self.udd[rows])


@dataclass(frozen=True, eq=False)
class Passage:
    """Raw result of one speed from :func:`integrate` (time origin: first axle at x = 0)."""

    speed_m_s: float
    time_s: Array | None
    displacement_m: Array | None
    velocity_m_s: Array | None
    acceleration_m_s2: Array | None
    max_displacement_m: float
    time_of_max_displacement_s: float
    max_acceleration_m_s2: float
    time_of_max_acceleration_s: float
    n_steps: int
    body_acceleration_m_s2: Array | None = None
    contact_force_n: Array | None = None
    max_body_acceleration_m_s2: Array | None = None
    min_contact_force_n: Array | None = None
    max_contact_force_n: Array | None = None
    states: dict[str, Array] = field(default_factory=dict)
    body_pitch_acceleration_rad_s2: Array | None = None
    max_body_pitch_acceleration_rad_s2: Array | None = None
    bending_moment_nm: Array | None = None
    envelope: RawEnvelope | None = None


# ------------------------------------------------------------------------- array helpers
def _per_unit(w: Array, n_units: int, n_w: int) -> Array:
    """Per-axle (speed, axle) array → per-unit (unit, speed, wheel) view."""
    return w.reshape(w.shape[0], n_units, n_w).transpose(1, 0, 2)


def _per_axle(a: Array) -> Array:
    """Per-unit (unit, speed, wheel) array → per-axle (speed, axle)."""
    return a.transpose(1, 0, 2).reshape(a.shape[1], -1)


def _matvec(a: Array, b: Array) -> Array:
    """Batched matrix–vector product over the last axes: (…, i, j) @ (…, j) → (…, i)."""
    return np.matmul(a, b[..., None])[..., 0]


def _transposed(a: Array) -> Array:
    """Contiguous per-unit transposes (unit, i, j) → (unit, j, i), for row-vector products."""
    return np.ascontiguousarray(np.swapaxes(a, 1, 2))


# ------------------------------------------------------------------------- condensation
@dataclass(frozen=True, eq=False)
class CondensedUnits:
    """Constant per-unit blocks of the condensed Newmark step (module docstring, eq. (5)).

    Every ``…T`` array is the per-unit transpose used for row-vector products ``x @ Mᵀ``.
    The unit blocks are None when the units have no internal DOFs (moving load/mass).
    """

    E: Array  # (n_units, n_w, n_w)  a₀M_w + a₁C_ww + K_ww − B_w A⁻¹ B_u
    E1: Array  # (n_units, n_w, n_w)  2a₁M_w + C_ww − B_w A⁻¹ C_uw
    cwwT: Array
    kwwT: Array
    muuT: Array | None = None
    cuuT: Array | None = None
    cuwT: Array | None = None
    kuwT: Array | None = None
    AinvT: Array | None = None  # A⁻¹, A = K_uu + a₀M_uu + a₁C_uu
    cwuT: Array | None = None
    kwuT: Array | None = None
    BwT: Array | None = None  # B_w = (K_uw + a₁C_uw)ᵀ
    AinvBuT: Array | None = None
    AinvCuwT: Array | None = None


def condense_units(system: VehicleSystem, coef: NewmarkCoefficients) -> CondensedUnits:
    """The per-unit Schur-complement blocks E, E₁ and the matrices the step multiplies by."""
    nun, nw = system.n_units, system.n_w
    a0, a1 = coef.a0, coef.a1
    eye_w = np.eye(nw)
    mw_u = system.wheel_mass_kg.reshape(nun, nw)
    cww = system.c_ww if system.c_ww is not None else np.zeros((nun, nw, nw))
    kww = system.k_ww if system.k_ww is not None else np.zeros((nun, nw, nw))
    E: Array = a0 * mw_u[:, :, None] * eye_w + a1 * cww + kww
    E1 = 2 * a1 * mw_u[:, :, None] * eye_w + cww
    if not system.n_u:
        return CondensedUnits(E=E, E1=E1, cwwT=_transposed(cww), kwwT=_transposed(kww))
    assert system.m_uu is not None and system.c_uu is not None and system.k_uu is not None
    assert system.c_uw is not None and system.k_uw is not None
    A = system.k_uu + a0 * system.m_uu + a1 * system.c_uu
    Ainv = np.linalg.inv(A)
    Bu = system.k_uw + a1 * system.c_uw  # (nun, nu, nw)
    Bw = np.swapaxes(Bu, 1, 2)  # (nun, nw, nu)
    AinvBu = Ainv @ Bu
    AinvCuw = Ainv @ system.c_uw
    return CondensedUnits(
        E=E - Bw @ AinvBu,
        E1=E1 - Bw @ AinvCuw,
        cwwT=_transposed(cww),
        kwwT=_transposed(kww),
        muuT=_transposed(system.m_uu),
        cuuT=_transposed(system.c_uu),
        cuwT=_transposed(system.c_uw),
        kuwT=_transposed(system.k_uw),
        AinvT=_transposed(np.asarray(Ainv, dtype=float)),
        cwuT=_transposed(np.swapaxes(system.c_uw, 1, 2)),
        kwuT=_transposed(np.swapaxes(system.k_uw, 1, 2)),
        BwT=_transposed(Bw),
        AinvBuT=_transposed(AinvBu),
        AinvCuwT=_transposed(AinvCuw),
    )


# ------------------------------------------------------------------------- batch set-up
@dataclass(frozen=True, eq=False)
class BatchSetup:
    """Everything constant during the integration of one batch of speeds (sorted by steps)."""

    basis: BridgeBasis
    system: VehicleSystem
    coef: NewmarkCoefficients
    units: CondensedUnits
    speeds: Array  # (n_s,) sorted by decreasing number of steps
    n_steps: NDArray[np.int64]  # (n_s,)
    order: NDArray[np.int64]  # position in the caller's batch of each sorted speed
    x_start: Array  # (n_ax,) axle positions at t = 0
    front_x0_m: float
    k_hat: Array  # (n,) diagonal K̂_b = K_b + a₀M_b + a₁C_b
    phi_out: Array  # (n_x, n) output rows
    phi_out_acc: Array  # (n_x, n) output rows of the acceleration coordinates
    phi_mid: Array  # (n,) row at the maxima point
    phi_mid_acc: Array
    convective: bool
    keep_histories: bool
    keep_states: bool
    has_mass: bool
    has_wheel_springs: bool
    profile: RailProfile | None = None
    static_follow: Array | None = None  # (n_units, n_u, n_w) −K_uu⁻¹K_uw (profile only)
    envelope: EnvelopeRequest | None = None
    moment_x: Array | None = None  # envelope points, then output points (moments)
    moment_rows: Array | None = None  # (n_e + n_x, n) −EI(x) N''(x)
    phi_env: Array | None = None  # (n_e, n)
    phi_env_acc: Array | None = None

    @property
    def lti(self) -> bool:
        """No vehicle inertia or suspension on the deck: the bridge system is time-invariant."""
        return not self.has_mass and self.system.n_u == 0 and not self.has_wheel_springs

    @property
    def records_vehicle(self) -> bool:
        return self.system.n_u > 0 or self.has_mass

    @property
    def records_body(self) -> bool:
        return self.system.n_u > 0 and self.system.body_dof is not None

    @property
    def records_pitch(self) -> bool:
        return self.system.n_u > 0 and self.system.pitch_dof is not None


def _setup(
    basis: BridgeBasis,
    system: VehicleSystem,
    speeds: Array,
    dt: float,
    n_steps: NDArray[np.int64],
    x_out: Array,
    x_mid: float | None,
    front_x0_m: float,
    convective: bool,
    keep_histories: bool,
    keep_states: bool,
    profile: RailProfile | None,
    envelope: EnvelopeRequest | None = None,
) -> BatchSetup:
    coef = NewmarkCoefficients.for_step(dt)
    order = np.argsort(-n_steps, kind="stable")
    phi_out = basis.shape(x_out)
    xm = basis.reference_x_m if x_mid is None else float(x_mid)
    phi_mid = basis.shape(np.array(xm))
    env_rows: dict[str, Array | None] = {}
    if envelope is not None:
        mx = np.concatenate([envelope.x_m, x_out]) if envelope.moments_at_outputs else envelope.x_m
        phi_env = basis.shape(envelope.x_m)
        env_rows = {
            "moment_x": mx,
            "moment_rows": -envelope.ei_at(mx)[:, None] * basis.shape(mx, 2),
            "phi_env": phi_env,
            "phi_env_acc": phi_env * basis.accel_mask,
        }
    return BatchSetup(
        basis=basis,
        system=system,
        coef=coef,
        units=condense_units(system, coef),
        speeds=speeds[order],
        n_steps=n_steps[order],
        order=order,
        x_start=front_x0_m - system.axle_positions_m,
        front_x0_m=front_x0_m,
        k_hat=basis.stiffness + coef.a0 * basis.mass + coef.a1 * basis.damping,
        phi_out=phi_out,
        phi_out_acc=phi_out * basis.accel_mask,
        phi_mid=phi_mid,
        phi_mid_acc=phi_mid * basis.accel_mask,
        convective=convective,
        keep_histories=keep_histories,
        keep_states=keep_states,
        has_mass=bool(np.any(system.wheel_mass_kg != 0.0)),
        has_wheel_springs=system.has_wheel_springs,
        profile=profile,
        static_follow=system.static_follow_matrix() if profile is not None else None,
        envelope=envelope,
        **env_rows,
    )


# ------------------------------------------------------------------------- state
@dataclass
class BatchState:
    """Bridge state (speed, coordinate) and unit state (unit, speed, DOF) of the whole batch.

    The unit layout (unit, speed, DOF) makes the per-unit products BLAS matmuls.
    """

    q: Array
    qd: Array
    qdd: Array
    u: Array
    ud: Array
    udd: Array


def _initial_state(
    s: BatchSetup, q0: ArrayLike | None, qd0: ArrayLike | None, start: UnitStart | None = None
) -> BatchState:
    """Bridge at rest (or at q0, q̇0 with no axle on the deck), units in their static state
    (or in the states ``start`` gives, speeds in the caller's order)."""
    ns, nb = s.speeds.size, s.basis.n
    nun, nu = s.system.n_units, s.system.n_u
    q = np.zeros((ns, nb))
    qd = np.zeros((ns, nb))
    if q0 is not None:
        q[:] = np.asarray(q0, dtype=float)
    if qd0 is not None:
        qd[:] = np.asarray(qd0, dtype=float)
    on_deck = (s.x_start >= 0) & (s.x_start <= s.basis.length_m)
    if q0 is not None and np.any(on_deck) and np.any(q != 0):
        raise SolverError("q0 ≠ 0 needs no axle on the span at t = 0")
    b = s.basis
    qdd = (-b.stiffness * q - b.damping * qd) / b.mass
    zeros = np.zeros((nun, ns, nu))
    st = BatchState(q=q, qd=qd, qdd=qdd, u=zeros, ud=zeros.copy(), udd=zeros.copy())
    if s.profile is not None and nu:
        _start_on_profile(s, st)
    if start is not None:  # (speed, unit, DOF) → the layout (unit, speed, DOF), sorted
        st.u[:] = np.swapaxes(start.u[s.order], 0, 1)
        st.ud[:] = np.swapaxes(start.ud[s.order], 0, 1)
        st.udd[:] = np.swapaxes(start.udd[s.order], 0, 1)
    return st


def _start_on_profile(s: BatchSetup, st: BatchState) -> None:
    """Units in the static state of their wheels' displacements z(0), with the quasi-static
    velocity of ż(0) and ü(0) from eq. (4) (module docstring, "Start")."""
    sysm, nun, nw = s.system, s.system.n_units, s.system.n_w
    assert s.static_follow is not None and sysm.m_uu is not None and sysm.c_uu is not None
    assert sysm.k_uu is not None and sysm.c_uw is not None and sysm.k_uw is not None
    x0 = np.broadcast_to(s.x_start, (s.speeds.size, s.x_start.size))
    G0 = s.basis.shape(x0)
    track = _track_terms(s, s.speeds.size, x0)
    assert track is not None
    z0 = _matvec(G0, st.q) - track.r
    zd0 = _matvec(G0, st.qd) - track.v_r1
    follow_t = _transposed(s.static_follow)
    st.u[:] = _per_unit(z0, nun, nw) @ follow_t
    st.ud[:] = _per_unit(zd0, nun, nw) @ follow_t
    rhs = (
        st.ud @ _transposed(sysm.c_uu)
        + st.u @ _transposed(sysm.k_uu)
        + _per_unit(zd0, nun, nw) @ _transposed(sysm.c_uw)
        + _per_unit(z0, nun, nw) @ _transposed(sysm.k_uw)
    )
    st.udd[:] = -np.linalg.solve(sysm.m_uu[:, None], rhs[..., None])[..., 0]


# ------------------------------------------------------------------------- rail terms
@dataclass(frozen=True)
class TrackTerms:
    """Rail terms of eq. (1) at the axles of the active speeds, each (na, n_ax)."""

    r: Array  # r(x)
    v_r1: Array  # v r′(x)
    v2_r2: Array  # v² r″(x)


def _track_terms(s: BatchSetup, na: int, x: Array) -> TrackTerms | None:
    if s.profile is None:
        return None
    r, r1, r2 = (
        np.broadcast_to(np.asarray(a, dtype=float), x.shape) for a in s.profile.evaluate(x)
    )
    vv = s.speeds[:na, None]
    return TrackTerms(r=r, v_r1=vv * r1, v2_r2=vv * vv * r2)


# ------------------------------------------------------------------------- records
@dataclass(frozen=True)
class VehicleSample:
    """Vehicle outputs at one time of the active speeds (None where not recorded)."""

    force: Array | None = None  # (na, n_ax) contact forces, eq. (2)
    body: Array | None = None  # (na, n_units) body (centre) acceleration
    pitch: Array | None = None  # (na, n_units) body pitch acceleration


def _vehicle_sample(s: BatchSetup, na: int, r: StepResult) -> VehicleSample:
    if not s.records_vehicle:
        return VehicleSample()
    sysm = s.system
    body = pitch = None
    if r.udd is not None and sysm.body_dof is not None:
        body = r.udd[..., sysm.body_dof].T
    if r.udd is not None and sysm.pitch_dof is not None:
        pitch = r.udd[..., sysm.pitch_dof].T
    return VehicleSample(force=_contact_forces(s, na, r), body=body, pitch=pitch)


def _initial_vehicle(s: BatchSetup, st: BatchState, given: bool = False) -> VehicleSample:
    """Vehicle outputs at t = 0: the static state on a smooth track, else (on a profile, or
    from ``given`` start states) eq. (2) at the start state."""
    if not s.records_vehicle:
        return VehicleSample()
    ns, nun = s.speeds.size, s.system.n_units
    if s.profile is None and not given:
        zeros = np.zeros((ns, nun))
        return VehicleSample(
            force=np.tile(s.system.static_loads_n, (ns, 1)),
            body=zeros if s.records_body else None,
            pitch=zeros.copy() if s.records_pitch else None,
        )
    x0 = np.broadcast_to(s.x_start, (ns, s.x_start.size))
    has_u = s.system.n_u > 0
    r0 = StepResult(
        q=st.q,
        qd=st.qd,
        qdd=st.qdd,
        u=st.u if has_u else None,
        ud=st.ud if has_u else None,
        udd=st.udd if has_u else None,
        G=s.basis.shape(x0),
        G1=s.basis.shape(x0, 1) if s.convective else None,
        G2=s.basis.shape(x0, 2) if s.convective else None,
        track=_track_terms(s, ns, x0),
    )
    return _vehicle_sample(s, ns, r0)


@dataclass
class Extremes:
    """Running maxima of one batch (midspan response, vehicle extremes)."""

    max_d: Array
    t_max_d: Array
    max_a: Array
    t_max_a: Array
    body_max: Array | None
    f_min: Array | None
    f_max: Array | None
    pitch_max: Array | None = None
    env_w: Array | None = None  # (ns, n_e) running max |w| at the envelope points
    env_t_w: Array | None = None
    env_a: Array | None = None
    env_t_a: Array | None = None
    env_m_max: Array | None = None
    env_m_min: Array | None = None


def _moments(s: BatchSetup, na: int, t: float, q: Array, G: Array, force: Array) -> Array:
    """Bending moments (na, n_e [+ n_x]) at ``s.moment_x`` (module docstring: mode-acceleration
    form with the contact forces ``force`` (na, n_ax) of the step)."""
    assert s.envelope is not None and s.moment_x is not None and s.moment_rows is not None
    x = s.speeds[:na, None] * t + s.x_start
    static = np.zeros((na, s.moment_x.size))
    si, ai = np.nonzero((x >= 0.0) & (x <= s.basis.length_m))
    if si.size:
        il = s.envelope.influence_moment(s.moment_x, x[si, ai])
        starts = np.flatnonzero(np.r_[True, si[1:] != si[:-1]])
        static[si[starts]] = np.add.reduceat(il * force[si, ai][:, None], starts, axis=0)
    q_qs = np.einsum("sa,san->sn", force, G) / s.basis.stiffness
    return static + (q - q_qs) @ s.moment_rows.T


def _step_forces(s: BatchSetup, na: int, vs: VehicleSample) -> Array:
    """Contact forces of the step: the vehicles' (eq. (2)) or the axle loads."""
    if vs.force is not None:
        return vs.force
    return np.broadcast_to(s.system.static_loads_n, (na, s.system.n_axles))


def _initial_moments(s: BatchSetup, st: BatchState, v0: VehicleSample) -> Array | None:
    if s.envelope is None:
        return None
    ns = s.speeds.size
    G0 = s.basis.shape(np.broadcast_to(s.x_start, (ns, s.x_start.size)))
    return _moments(s, ns, 0.0, st.q, G0, _step_forces(s, ns, v0))


def _initial_envelope(s: BatchSetup, st: BatchState, m0: Array | None) -> dict[str, Array]:
    if s.envelope is None or s.phi_env is None or s.phi_env_acc is None or m0 is None:
        return {}
    ns, n_e = s.speeds.size, s.envelope.x_m.size
    return {
        "env_w": np.abs(st.q @ s.phi_env.T),
        "env_t_w": np.zeros((ns, n_e)),
        "env_a": np.abs(st.qdd @ s.phi_env_acc.T),
        "env_t_a": np.zeros((ns, n_e)),
        "env_m_max": m0[:, :n_e].copy(),
        "env_m_min": m0[:, :n_e].copy(),
    }


def _update_envelope(
    s: BatchSetup, ex: Extremes, na: int, t: float, r: StepResult, m: Array | None
) -> None:
    """Running maxima at the envelope points."""
    if m is None or s.phi_env is None or s.phi_env_acc is None or s.envelope is None:
        return
    assert ex.env_w is not None and ex.env_t_w is not None and ex.env_a is not None
    assert ex.env_t_a is not None and ex.env_m_max is not None and ex.env_m_min is not None
    n_e = s.envelope.x_m.size
    for val, best, when in (
        (np.abs(r.q @ s.phi_env.T), ex.env_w, ex.env_t_w),
        (np.abs(r.qdd @ s.phi_env_acc.T), ex.env_a, ex.env_t_a),
    ):
        up = val > best[:na]
        best[:na] = np.where(up, val, best[:na])
        when[:na] = np.where(up, t, when[:na])
    np.maximum(ex.env_m_max[:na], m[:, :n_e], out=ex.env_m_max[:na])
    np.minimum(ex.env_m_min[:na], m[:, :n_e], out=ex.env_m_min[:na])


def _initial_extremes(
    s: BatchSetup, st: BatchState, v0: VehicleSample, m0: Array | None = None
) -> Extremes:
    ns = s.speeds.size
    return Extremes(
        max_d=np.abs(st.q @ s.phi_mid),
        t_max_d=np.zeros(ns),
        max_a=np.abs(st.qdd @ s.phi_mid_acc),
        t_max_a=np.zeros(ns),
        body_max=np.abs(v0.body) if v0.body is not None else None,
        f_min=v0.force.copy() if v0.force is not None else None,
        f_max=v0.force.copy() if v0.force is not None else None,
        pitch_max=np.abs(v0.pitch) if v0.pitch is not None else None,
        **_initial_envelope(s, st, m0),
    )


@dataclass
class Histories:
    """Time histories of one batch, (step, speed, …); None where not kept."""

    d: Array | None = None
    v: Array | None = None
    a: Array | None = None
    body: Array | None = None
    force: Array | None = None
    pitch: Array | None = None
    q: Array | None = None
    qd: Array | None = None
    u: Array | None = None
    ud: Array | None = None
    m: Array | None = None  # bending moments at the output points


def _initial_histories(
    s: BatchSetup, st: BatchState, v0: VehicleSample, m0: Array | None = None
) -> Histories:
    ns, nb, nx = s.speeds.size, s.basis.n, s.phi_out.shape[0]
    nun, nu, n_ax = s.system.n_units, s.system.n_u, s.system.n_axles
    n_rows = (int(s.n_steps.max()) if ns else 0) + 1
    h = Histories()
    if s.keep_histories:
        h.d, h.v, h.a = (np.zeros((n_rows, ns, nx)) for _ in range(3))
        h.d[0] = st.q @ s.phi_out.T
        h.v[0] = st.qd @ s.phi_out.T
        h.a[0] = st.qdd @ s.phi_out_acc.T
        if m0 is not None and s.envelope is not None and s.envelope.moments_at_outputs:
            h.m = np.zeros((n_rows, ns, nx))
            h.m[0] = m0[:, s.envelope.x_m.size :]
        if s.records_vehicle:
            h.body = np.zeros((n_rows, ns, nun)) if s.records_body else None
            h.pitch = np.zeros((n_rows, ns, nun)) if s.records_pitch else None
            h.force = np.zeros((n_rows, ns, n_ax))
            h.force[0] = v0.force
            if h.body is not None:
                h.body[0] = v0.body
            if h.pitch is not None:
                h.pitch[0] = v0.pitch
    if s.keep_states:
        h.q, h.qd = np.zeros((n_rows, ns, nb)), np.zeros((n_rows, ns, nb))
        h.u, h.ud = np.zeros((n_rows, ns, nun, nu)), np.zeros((n_rows, ns, nun, nu))
        h.q[0], h.qd[0] = st.q, st.qd
        h.u[0], h.ud[0] = st.u.transpose(1, 0, 2), st.ud.transpose(1, 0, 2)
    return h


# ------------------------------------------------------------------------- one step
@dataclass
class StepResult:
    """State at t_{n+1} of the active speeds, and the shape rows it was computed with."""

    q: Array
    qd: Array
    qdd: Array
    u: Array | None
    ud: Array | None
    udd: Array | None
    G: Array  # (na, n_ax, n)
    G1: Array | None
    G2: Array | None
    track: TrackTerms | None = None


def _wheel_loads(
    s: BatchSetup,
    st: BatchState,
    na: int,
    G: Array,
    G1: Array | None,
    qt: Array,
    qh: Array,
    track: TrackTerms | None,
) -> tuple[Array, Array | None]:
    """Right-hand side ``r_w`` of eq. (5) per axle and ``y = A⁻¹R_u`` per unit.

    With the known parts of the wheel motion at t_{n+1}, ``z̃ = G q̃ + v² r″`` and
    ``ẑ = G q̂ + v r′`` (eq. (1): ``z̈ = a₀Gq − z̃``, ``ż = a₁Gq − ẑ``, ``z = Gq − r``):
    ``r_w = P + M_w z̃ + C_ww ẑ + K_ww r (+ 2v M_w G′ q̂) + C_wu û − B_w y`` with
    ``R_u = M_uu ũ + C_uu û + C_uw ẑ + K_uw r`` (the known part of eq. (4)).
    """
    sysm, cu = s.system, s.units
    nun, nw = sysm.n_units, sysm.n_w
    W = np.matmul(G, np.stack((qt, qh), axis=2))  # (na, n_ax, 2)
    wqt = W[..., 0]
    wqh = W[..., 1]
    if track is not None:
        wqt = wqt + track.v2_r2
        wqh = wqh + track.v_r1
    rw = sysm.static_loads_n + sysm.wheel_mass_kg * wqt
    if s.has_wheel_springs:
        rw += _per_axle(_per_unit(wqh, nun, nw) @ cu.cwwT)
        if track is not None:
            rw += _per_axle(_per_unit(track.r, nun, nw) @ cu.kwwT)
    if s.convective:
        assert G1 is not None
        rw += 2.0 * s.speeds[:na, None] * sysm.wheel_mass_kg * _matvec(G1, qh)
    if not sysm.n_u:
        return rw, None
    assert cu.muuT is not None and cu.cuuT is not None and cu.cuwT is not None
    assert cu.AinvT is not None and cu.cwuT is not None and cu.BwT is not None
    a0, a1, a2 = s.coef.a0, s.coef.a1, s.coef.a2
    ua, uda, udda = st.u[:, :na], st.ud[:, :na], st.udd[:, :na]
    ut = a0 * ua + a2 * uda + udda
    uh = a1 * ua + uda
    Ru = ut @ cu.muuT + uh @ cu.cuuT + _per_unit(wqh, nun, nw) @ cu.cuwT
    if track is not None:
        assert cu.kuwT is not None
        Ru += _per_unit(track.r, nun, nw) @ cu.kuwT
    y = Ru @ cu.AinvT
    rw += _per_axle(uh @ cu.cwuT - y @ cu.BwT)
    return rw, y


def _condensed_matrix(
    s: BatchSetup, na: int, G: Array, G1: Array | None, G2: Array | None
) -> Array:
    """``S = K̂_b + Gᵀ(E G + v E₁ G′ + v² M_w G″)`` of eq. (5), (na, n, n)."""
    sysm, cu = s.system, s.units
    nun, nw, nb, n_ax = sysm.n_units, sysm.n_w, s.basis.n, sysm.n_axles
    EG = np.matmul(cu.E, G.reshape(na, nun, nw, nb)).reshape(na, n_ax, nb)
    Gt = np.swapaxes(G, 1, 2)
    S = np.matmul(Gt, EG) + np.diag(s.k_hat)
    if s.convective:
        assert G1 is not None and G2 is not None
        vv = s.speeds[:na]
        E1G1 = np.matmul(cu.E1, G1.reshape(na, nun, nw, nb)).reshape(na, n_ax, nb)
        S += vv[:, None, None] * np.matmul(Gt, E1G1)
        S += (vv * vv)[:, None, None] * np.matmul(Gt, (sysm.wheel_mass_kg[:, None] * G2))
    return S


def _recover_units(
    s: BatchSetup, na: int, y: Array, G: Array, G1: Array | None, qn: Array
) -> Array:
    """``u_{n+1} = y − A⁻¹B_u G q_{n+1}`` (− v A⁻¹C_uw G′ q_{n+1} with convective terms)."""
    cu, nun, nw = s.units, s.system.n_units, s.system.n_w
    assert cu.AinvBuT is not None
    un = y - _per_unit(_matvec(G, qn), nun, nw) @ cu.AinvBuT
    if s.convective:
        assert G1 is not None and cu.AinvCuwT is not None
        un -= s.speeds[None, :na, None] * (_per_unit(_matvec(G1, qn), nun, nw) @ cu.AinvCuwT)
    return un


def _newmark_step(s: BatchSetup, st: BatchState, na: int, t: float) -> StepResult:
    """One monolithic Newmark step of the coupled system for the first ``na`` speeds."""
    a0, a1, a2, dt = s.coef.a0, s.coef.a1, s.coef.a2, s.coef.dt
    b = s.basis
    qa, qda, qdda = st.q[:na], st.qd[:na], st.qdd[:na]
    x = s.speeds[:na, None] * t + s.x_start  # (na, n_ax)
    G = b.shape(x)  # (na, n_ax, n)
    G1 = G2 = None
    qt = a0 * qa + a2 * qda + qdda
    qh = a1 * qa + qda
    un = udn = uddn = None
    track = None
    if s.lti:
        Rq = b.mass * qt + b.damping * qh + np.matmul(s.system.static_loads_n, G)
        qn = Rq / s.k_hat
    else:
        if s.convective:
            G1 = b.shape(x, 1)
            G2 = b.shape(x, 2)
        track = _track_terms(s, na, x)
        rw, y = _wheel_loads(s, st, na, G, G1, qt, qh, track)
        Rq = b.mass * qt + b.damping * qh + np.matmul(rw[:, None, :], G)[:, 0, :]
        S = _condensed_matrix(s, na, G, G1, G2)
        qn = np.linalg.solve(S, Rq[..., None])[..., 0]
        if y is not None:
            un = _recover_units(s, na, y, G, G1, qn)
    qddn = a0 * (qn - qa) - a2 * qda - qdda
    qdn = qda + (0.5 * dt) * (qdda + qddn)
    if un is not None:
        ua, uda, udda = st.u[:, :na], st.ud[:, :na], st.udd[:, :na]
        uddn = a0 * (un - ua) - a2 * uda - udda
        udn = uda + (0.5 * dt) * (udda + uddn)
    return StepResult(
        q=qn, qd=qdn, qdd=qddn, u=un, ud=udn, udd=uddn, G=G, G1=G1, G2=G2, track=track
    )


def _store_state(st: BatchState, r: StepResult, na: int) -> None:
    st.q[:na], st.qd[:na], st.qdd[:na] = r.q, r.qd, r.qdd
    if r.u is not None:
        st.u[:, :na], st.ud[:, :na], st.udd[:, :na] = r.u, r.ud, r.udd


def _contact_forces(s: BatchSetup, na: int, r: StepResult) -> Array:
    """Eq. (2): ``F = P − M_w z̈ − (K_ww z + C_ww ż + K_wu u + C_wu u̇)``, (na, n_ax)."""
    sysm, cu = s.system, s.units
    nun, nw = sysm.n_units, sysm.n_w
    st3 = np.stack((r.q, r.qd, r.qdd), axis=2)
    Wn = np.matmul(r.G, st3)  # (na, n_ax, 3): w, ẇ, ẅ (= G·)
    w_, wd_, wdd_ = Wn[..., 0], Wn[..., 1], Wn[..., 2]
    if s.convective:
        assert r.G1 is not None and r.G2 is not None
        vv = s.speeds[:na]
        W1 = np.matmul(r.G1, st3[..., :2])
        W2 = _matvec(r.G2, r.q)
        wd_ = wd_ + vv[:, None] * W1[..., 0]
        wdd_ = wdd_ + 2 * vv[:, None] * W1[..., 1] + (vv * vv)[:, None] * W2
    if r.track is not None:  # eq. (1): z = w − r, ż = ẇ − v r′, z̈ = ẅ − v² r″
        w_ = w_ - r.track.r
        wd_ = wd_ - r.track.v_r1
        wdd_ = wdd_ - r.track.v2_r2
    F = sysm.static_loads_n - sysm.wheel_mass_kg * wdd_
    if s.has_wheel_springs:
        fw = _per_unit(w_, nun, nw) @ cu.kwwT + _per_unit(wd_, nun, nw) @ cu.cwwT
        if r.u is not None:
            assert r.ud is not None and cu.kwuT is not None and cu.cwuT is not None
            fw += r.u @ cu.kwuT + r.ud @ cu.cwuT
        F -= _per_axle(fw)
    elif r.u is not None:
        assert r.ud is not None and cu.kwuT is not None and cu.cwuT is not None
        F -= _per_axle(r.u @ cu.kwuT + r.ud @ cu.cwuT)
    return F


def _update_extremes(
    s: BatchSetup, ex: Extremes, na: int, t: float, r: StepResult, vs: VehicleSample
) -> None:
    """Running maxima of |midspan displacement|, |acceleration|, body (pitch) acceleration and
    the contact-force range."""
    dm = np.abs(r.q @ s.phi_mid)
    am = np.abs(r.qdd @ s.phi_mid_acc)
    up = dm > ex.max_d[:na]
    ex.max_d[:na] = np.where(up, dm, ex.max_d[:na])
    ex.t_max_d[:na] = np.where(up, t, ex.t_max_d[:na])
    up = am > ex.max_a[:na]
    ex.max_a[:na] = np.where(up, am, ex.max_a[:na])
    ex.t_max_a[:na] = np.where(up, t, ex.t_max_a[:na])
    if vs.force is not None:
        assert ex.f_min is not None and ex.f_max is not None
        np.minimum(ex.f_min[:na], vs.force, out=ex.f_min[:na])
        np.maximum(ex.f_max[:na], vs.force, out=ex.f_max[:na])
    if vs.body is not None and ex.body_max is not None:
        np.maximum(ex.body_max[:na], np.abs(vs.body), out=ex.body_max[:na])
    if vs.pitch is not None and ex.pitch_max is not None:
        np.maximum(ex.pitch_max[:na], np.abs(vs.pitch), out=ex.pitch_max[:na])


def _record_histories(
    s: BatchSetup,
    h: Histories,
    n: int,
    na: int,
    r: StepResult,
    vs: VehicleSample,
    m: Array | None = None,
) -> None:
    """Row n+1 of the histories of the active speeds."""
    if s.keep_histories:
        assert h.d is not None and h.v is not None and h.a is not None
        h.d[n + 1, :na] = r.q @ s.phi_out.T
        h.v[n + 1, :na] = r.qd @ s.phi_out.T
        h.a[n + 1, :na] = r.qdd @ s.phi_out_acc.T
        if h.m is not None and m is not None and s.envelope is not None:
            h.m[n + 1, :na] = m[:, s.envelope.x_m.size :]
        if h.force is not None:
            h.force[n + 1, :na] = vs.force
        if h.body is not None:
            h.body[n + 1, :na] = vs.body
        if h.pitch is not None:
            h.pitch[n + 1, :na] = vs.pitch
    if s.keep_states:
        assert h.q is not None and h.qd is not None and h.u is not None and h.ud is not None
        h.q[n + 1, :na], h.qd[n + 1, :na] = r.q, r.qd
        if r.u is not None:
            assert r.ud is not None
            h.u[n + 1, :na], h.ud[n + 1, :na] = r.u.transpose(1, 0, 2), r.ud.transpose(1, 0, 2)


# ------------------------------------------------------------------------- packing
def _raw_envelope(ex: Extremes, i: int, t_off: float) -> RawEnvelope | None:
    """Speed i's envelope maxima (None when no envelope was asked for)."""
    if ex.env_w is None:
        return None
    assert ex.env_t_w is not None and ex.env_a is not None and ex.env_t_a is not None
    assert ex.env_m_max is not None and ex.env_m_min is not None
    return RawEnvelope(
        max_abs_displacement_m=ex.env_w[i].copy(),
        max_abs_acceleration_m_s2=ex.env_a[i].copy(),
        max_moment_nm=ex.env_m_max[i].copy(),
        min_moment_nm=ex.env_m_min[i].copy(),
        time_of_max_displacement_s=ex.env_t_w[i] - t_off,
        time_of_max_acceleration_s=ex.env_t_a[i] - t_off,
    )


def _column(a: Array | None, rows: int, speed: int) -> Array | None:
    """The first ``rows`` rows of one speed's history, or None: a copy, unless the batch is
    that one speed's whole history (then the array itself, which nothing else holds)."""
    if a is None:
        return None
    if a.shape[1] == 1 and rows == a.shape[0]:
        return a[:, 0]
    return a[:rows, speed].copy()


def _pack(s: BatchSetup, ex: Extremes, h: Histories) -> list[Passage]:
    """One :class:`Passage` per speed, back in the caller's order."""
    dt = s.coef.dt
    x0 = s.front_x0_m
    res: list[Passage] = []
    for i, speed in enumerate(s.speeds):
        k = int(s.n_steps[i]) + 1
        t_off = (-x0 / speed) if (x0 != 0 and speed > 0) else 0.0
        states: dict[str, Array] = {}
        if s.keep_states:
            assert h.q is not None and h.qd is not None and h.u is not None and h.ud is not None
            states = {
                "q": h.q[:k, i].copy(),
                "qd": h.qd[:k, i].copy(),
                "u": h.u[:k, i].copy(),
                "ud": h.ud[:k, i].copy(),
            }
        hist = functools.partial(_column, rows=k, speed=i)
        res.append(
            Passage(
                speed_m_s=float(speed),
                time_s=np.arange(k) * dt - t_off if s.keep_histories else None,
                displacement_m=hist(h.d),
                velocity_m_s=hist(h.v),
                acceleration_m_s2=hist(h.a),
                max_displacement_m=float(ex.max_d[i]),
                time_of_max_displacement_s=float(ex.t_max_d[i] - t_off),
                max_acceleration_m_s2=float(ex.max_a[i]),
                time_of_max_acceleration_s=float(ex.t_max_a[i] - t_off),
                n_steps=k - 1,
                body_acceleration_m_s2=hist(h.body),
                contact_force_n=hist(h.force),
                max_body_acceleration_m_s2=(
                    ex.body_max[i].copy() if ex.body_max is not None else None
                ),
                min_contact_force_n=ex.f_min[i].copy() if ex.f_min is not None else None,
                max_contact_force_n=ex.f_max[i].copy() if ex.f_max is not None else None,
                states=states,
                body_pitch_acceleration_rad_s2=hist(h.pitch),
                max_body_pitch_acceleration_rad_s2=(
                    ex.pitch_max[i].copy() if ex.pitch_max is not None else None
                ),
                bending_moment_nm=hist(h.m),
                envelope=_raw_envelope(ex, i, t_off),
            )
        )
    back = np.empty(s.speeds.size, dtype=np.int64)
    back[s.order] = np.arange(s.speeds.size)
    return [res[int(j)] for j in back]


# ------------------------------------------------------------------------- driver
def _integrate_batch(
    basis: BridgeBasis,
    system: VehicleSystem,
    speeds: Array,
    dt: float,
    n_steps: NDArray[np.int64],
    x_out: Array,
    x_mid: float | None,
    front_x0_m: float,
    convective: bool,
    keep_histories: bool,
    keep_states: bool,
    q0: ArrayLike | None,
    qd0: ArrayLike | None,
    profile: RailProfile | None = None,
    compiled: bool = False,
    envelope: EnvelopeRequest | None = None,
    start: UnitStart | None = None,
) -> list[Passage]:
    """Integrate one batch of speeds step by step (the steps are the functions above), or
    with the compiled kernel (:mod:`bridgecheck.solvers.kernel`, the same equations; never
    with an ``envelope``, which only the numpy path forms)."""
    s = _setup(
        basis,
        system,
        speeds,
        dt,
        n_steps,
        x_out,
        x_mid,
        front_x0_m,
        convective,
        keep_histories,
        keep_states,
        profile,
        envelope,
    )
    if compiled and envelope is None:
        from bridgecheck.solvers import kernel

        if q0 is not None:
            _initial_state(s, q0, qd0)  # the same check of q0 as the numpy path
        return _pack(s, *kernel.run_batch(s, q0, qd0, start))
    st = _initial_state(s, q0, qd0, start)
    v0 = _initial_vehicle(s, st, start is not None)
    m0 = _initial_moments(s, st, v0)
    ex = _initial_extremes(s, st, v0, m0)
    h = _initial_histories(s, st, v0, m0)
    n_max = int(s.n_steps.max()) if s.speeds.size else 0
    steps = np.arange(1, n_max + 1)
    n_active = np.searchsorted(-s.n_steps, -steps, side="right")  # active prefix per step
    for n in range(n_max):
        na = int(n_active[n])
        t = (n + 1) * dt
        r = _newmark_step(s, st, na, t)
        _store_state(st, r, na)
        vs = _vehicle_sample(s, na, r)
        m = _moments(s, na, t, r.q, r.G, _step_forces(s, na, vs)) if s.envelope else None
        _update_extremes(s, ex, na, t, r, vs)
        _update_envelope(s, ex, na, t, r, m)
        _record_histories(s, h, n, na, r, vs, m)
        if not np.all(np.isfinite(r.q)):
            raise SolverError(f"integration diverged at t = {t:.4g} s (non-finite response)")
    return _pack(s, ex, h)


def _history_batches(
    n_steps: NDArray[np.int64], n_series: int, keep_histories: bool
) -> list[NDArray[np.int64]]:
    """Split the speeds (longest first) into batches whose histories fit the memory budget."""
    order = np.argsort(-n_steps, kind="stable")
    if not keep_histories:
        return [order]
    chunks: list[NDArray[np.int64]] = []
    cur: list[int] = []
    for i in order:
        trial = cur + [int(i)]
        if cur and (int(n_steps[trial[0]]) + 1) * len(trial) * n_series * 8 > HISTORY_BUDGET_BYTES:
            chunks.append(np.array(cur))
            trial = [int(i)]
        cur = trial
    chunks.append(np.array(cur))
    return chunks


def _stored_series(
    basis: BridgeBasis,
    system: VehicleSystem,
    n_out: int,
    with_moments: bool,
    keep_histories: bool,
    keep_states: bool,
    with_track: bool,
) -> tuple[int, bool]:
    """Series stored per step and speed, and whether the memory budget applies
    (:func:`_history_batches`): the histories and states kept, and the r, r′, r″ of every axle
    that the compiled kernel takes on a rail profile (``with_track``)."""
    n_unit_series = 1 + (system.pitch_dof is not None)  # body (and pitch) per unit
    n_series = n_out * (3 + with_moments) + n_unit_series * system.n_units + system.n_axles
    if keep_states:
        n_series += 2 * basis.n + 2 * system.n_units * system.n_u
    if with_track:
        return (n_series if keep_histories else 0) + 3 * system.n_axles, True
    return n_series, keep_histories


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
    profile: RailProfile | None = None,
    compiled: bool | None = None,
    envelope: EnvelopeRequest | None = None,
    unit_start: UnitStart | None = None,
) -> list[Passage]:
    """Integrate the coupled system for many speeds at once (see the module docstring).

    Args:
        basis: bridge discretisation.
        system: vehicle model (wheel masses zero and no units → moving load).
        speeds_m_s: (n_s,) speeds (≥ 0).
        dt: time step [s].
        n_steps: steps to take per speed (scalar or (n_s,)).
        x_out_m: points where histories are kept.
        x_mid_m: point of the maxima (default: the middle of the first span).
        front_x0_m: position of the first axle at t = 0 (0 → on the entry support; < 0 → the
            train starts on the approach).
        convective: keep the convective terms of the wheel kinematics.
        keep_histories: keep time histories (else maxima only).
        keep_states: also keep q, q̇, u, u̇ histories (tests: energy).
        q0, qd0: initial bridge coordinates / velocities (default rest); q0 ≠ 0 only with no
            axle on the deck at t = 0.
        profile: rail profile felt by the wheels (None → smooth track); ignored when the
            system has neither wheel masses nor units (a moving load).
        compiled: use the compiled kernel (:mod:`bridgecheck.solvers.kernel`) instead of the
            numpy steps (same equations; agreement within the bounds of docs/validation.md);
            None → as ``SolverSettings.kernel = "auto"``.
        envelope: running maxima at envelope points and bending moments
            (:class:`EnvelopeRequest`); integrated on the numpy path whatever ``compiled``
            says (the compiled kernel does not form them).
        unit_start: the units' states at t = 0 per speed (:class:`UnitStart`; default: the
            static state, on a profile that of the wheels' start, module docstring).

    Returns one :class:`Passage` per speed, in the order given.
    """
    system.check()
    if compiled is None:
        from bridgecheck.solvers.kernel import use_compiled

        compiled = use_compiled("auto")
    speeds = np.atleast_1d(np.asarray(speeds_m_s, dtype=float))
    ns_all = np.broadcast_to(np.asarray(n_steps, dtype=np.int64), speeds.shape).copy()
    if not (np.isfinite(dt) and dt > 0):
        raise InputError("settings.time_step_s", dt, "a finite number > 0 (seconds)")
    x_out = np.atleast_1d(np.asarray(x_out_m, dtype=float))
    with_track = compiled and envelope is None and profile is not None
    n_series, budgeted = _stored_series(
        basis, system, x_out.size, envelope is not None, keep_histories, keep_states, with_track
    )
    if unit_start is not None:
        unit_start.check(speeds.size, system.n_units, system.n_u)
    out: list[Passage | None] = [None] * speeds.size
    for batch in _history_batches(ns_all, n_series, budgeted):
        res = _integrate_batch(
            basis,
            system,
            speeds[batch],
            dt,
            ns_all[batch],
            x_out,
            x_mid_m,
            front_x0_m,
            convective,
            keep_histories,
            keep_states,
            q0,
            qd0,
            profile,
            compiled and envelope is None,
            envelope,
            None if unit_start is None else unit_start.take(batch),
        )
        for i, r in zip(batch, res, strict=True):
            out[int(i)] = r
    return [p for p in out if p is not None]
