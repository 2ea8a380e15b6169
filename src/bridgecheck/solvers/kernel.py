"""The compiled time-stepping kernel (numba): the same Newmark step as the numpy path.

:mod:`bridgecheck.solvers.time_stepping` is the reference: readable, vectorised over speeds.
This module integrates the same equations (that module's eq. (1)–(5)) speed by speed in
compiled loops, with the work the numpy path spends on zeros left out:

- only axles on the deck get shape rows and couple to the bridge (``G`` rows of the others
  are zero), so ``S = K̂_b + Gᵀ E G`` is assembled from the units with a wheel on the deck;
- a unit that is at rest with its wheels on rigid smooth ground stays exactly at rest (its
  step gives u = 0 exactly and F = P): units are integrated from the step their first wheel
  reaches the deck (from the start on a rail profile);
- ``S`` is symmetric positive definite without convective terms: Cholesky (LU otherwise);
- with no unit coupled the bridge step is the diagonal one;
- units on smooth rigid ground step by ``u_{n+1} = Pu u + Pud u̇ + Pudd ü`` (the same
  ``A⁻¹(M ũ + C û)`` with the products formed once) and their contact force is
  ``P − (K_wu u + C_wu u̇)``;
- modal rows: sin θ, cos θ of each axle are advanced by the constant step rotation and
  re-evaluated when the axle enters the deck and every :data:`RESEED` steps (drift ≤ 2·16·ε);
- the speeds are shared between threads (a ``ThreadPoolExecutor``; the compiled loop runs
  without the GIL; one thread when the BLAS threads are pinned to 1, as in the process-pool
  workers).

Every basis kind (modal, FE uniform/non-uniform/nodal, segments, rigid), convective terms, the
rail profile (r, r′, r″ evaluated by the profile in Python for every step and axle — the
same values the numpy path uses, so no interpolation error), histories and states are
supported. Agreement with the numpy path is tested (paper case, every feature, hypothesis
cases; ``tests/solvers/test_kernel.py``): displacements 5e-12 and contact forces 1e-12 of their
peak (round-off that walks with the number of steps); velocities and accelerations are formed
as ``a₁(x_{n+1} − x_n) − ẋ_n`` and ``a₀(x_{n+1} − x_n) − a₂ẋ_n − ẍ_n`` and carry the round-off
of x amplified by ≈ 1/(ωΔt) and 1/(ωΔt)²: 1e-10 and 5e-10 (docs/validation.md, section 7).

Layout: :func:`_run_speed` integrates one speed and reads as the step of the numpy path, block
by block; each block is a small helper (shape rows, unit predictors, wheel loads, the condensed
matrix, unit recovery, Newmark update, contact forces, maxima, histories) that numba inlines
into the loop (see "arguments" below for why some loops are written out). :func:`run_batch`
packs the arguments and shares the speeds between threads.

``cache=True``: the compiled code is written next to this file (or numba's user cache) on the
first call (≈ 40–60 s of JIT on the shared 2-core machine) and loaded by later processes
(≈ 0.3 s); :func:`warm_up` does that once. All compiled functions live in this one file on
purpose: numba checks a cached function against its own source file only, so an inlined
helper edited in another module would leave a stale cache behind.
"""

from __future__ import annotations

import math
import os
from collections.abc import Callable
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, Literal, TypeVar, cast

import numpy as np
from numpy.typing import NDArray

from bridgecheck.errors import InputError

if TYPE_CHECKING:
    from bridgecheck.solvers.basis import BridgeBasis
    from bridgecheck.solvers.time_stepping import BatchSetup, Extremes, Histories, UnitStart

__all__ = [
    "KERNEL_ENV",
    "compiled_available",
    "kernel_threads",
    "run_batch",
    "use_compiled",
    "warm_up",
]

#: Environment variable that selects the numpy path for ``SolverSettings.kernel = "auto"``.
KERNEL_ENV = "BRIDGECHECK_KERNEL"

try:  # numba is a dependency; the numpy path stays usable without it
    import numba

    _HAVE_NUMBA = True
except ImportError:  # pragma: no cover - exercised only in installs without numba
    _HAVE_NUMBA = False

#: Modal rows: sin/cos of the axle angle are advanced by the step rotation and evaluated
#: exactly every RESEED steps (and when the axle enters the deck).
RESEED = 16

# basis kinds (codes passed to the kernel)
RIGID, MODAL, FE_UNIFORM, FE_SEARCH, SEGMENTS = 0, 1, 2, 3, 4


def compiled_available() -> bool:
    """True when numba is importable."""
    return _HAVE_NUMBA


def use_compiled(kernel: str) -> bool:
    """Whether ``SolverSettings.kernel`` selects the compiled kernel (module docstring)."""
    if kernel == "numpy":
        return False
    if kernel == "compiled":
        if not _HAVE_NUMBA:
            raise InputError(
                "settings.kernel", kernel, "'numpy' or 'auto' (numba is not installed)"
            )
        return True
    if kernel != "auto":
        raise InputError("settings.kernel", kernel, "one of 'auto', 'compiled', 'numpy'")
    return _HAVE_NUMBA and environment_choice() != "numpy"


#: Values of :data:`KERNEL_ENV` (any case, surrounding spaces ignored; unset or empty = auto).
ENV_CHOICES: tuple[str, ...] = ("auto", "compiled", "numpy")


def environment_choice() -> str:
    """The path :data:`KERNEL_ENV` asks ``kernel="auto"`` for: ``"auto"`` when it is unset or
    empty; a value outside :data:`ENV_CHOICES` is refused (InputError naming the variable), and
    ``"compiled"`` without numba too — never silently taken for the default."""
    raw = os.environ.get(KERNEL_ENV, "")
    value = raw.strip().lower() or "auto"
    if value not in ENV_CHOICES:
        raise InputError(
            f"environment variable {KERNEL_ENV}", raw, "one of " + ", ".join(ENV_CHOICES)
        )
    if value == "compiled" and not _HAVE_NUMBA:
        raise InputError(
            f"environment variable {KERNEL_ENV}", raw, "'numpy' or 'auto' (numba is not installed)"
        )
    return value


def kernel_threads(n_speeds: int) -> int:
    """Threads for one batch: one per core (``NUMBA_NUM_THREADS`` caps it), or 1 when the
    environment pins BLAS/OpenMP threads (process-pool workers already use every core)."""
    if not _HAVE_NUMBA or os.environ.get("OMP_NUM_THREADS", "") == "1":
        return 1
    return max(1, min(int(numba.get_num_threads()), n_speeds))


_F = TypeVar("_F", bound=Callable[..., Any])


def _njit(
    *, inline: Literal["never", "always"] = "never", nogil: bool = False
) -> Callable[[_F], _F]:
    """numba.njit(cache=True, …) when numba is installed, else the plain function."""
    if not _HAVE_NUMBA:  # pragma: no cover

        def plain(f: _F) -> _F:
            return f

        return plain
    return cast(Callable[[_F], _F], numba.njit(cache=True, inline=inline, nogil=nogil))


# --------------------------------------------------------------------------- shape rows
@_njit(inline="always")
def _hermite(xi: float, h: float, d: int) -> tuple[float, float, float, float]:
    xi2 = xi * xi
    if d == 0:
        return (
            1 - 3 * xi2 + 2 * xi2 * xi,
            h * (xi - 2 * xi2 + xi2 * xi),
            3 * xi2 - 2 * xi2 * xi,
            h * (xi2 * xi - xi2),
        )
    if d == 1:
        return (
            (-6 * xi + 6 * xi2) / h,
            1 - 4 * xi + 3 * xi2,
            (6 * xi - 6 * xi2) / h,
            3 * xi2 - 2 * xi,
        )
    return ((-6 + 12 * xi) / h**2, (-4 + 6 * xi) / h, (6 - 12 * xi) / h**2, (6 * xi - 2) / h)


@_njit(inline="always")
def _sine_rows(
    s1: float, c1: float, d: int, out: NDArray[np.float64], r: int, wave: NDArray[np.float64]
) -> None:
    """Row r of ``out``: sin(nθ) (or its derivatives) from sin θ, cos θ by the Chebyshev
    recurrence (no array views in the hot loop: a view costs two atomic reference counts)."""
    nb = out.shape[1]
    prev = 0.0 if d != 1 else 1.0
    cur = s1 if d != 1 else c1
    two_c = 2.0 * c1
    for i in range(nb):
        out[r, i] = cur
        prev, cur = cur, two_c * cur - prev
    if d == 1:
        for i in range(nb):
            out[r, i] *= wave[i]
    elif d == 2:
        for i in range(nb):
            out[r, i] *= -(wave[i] * wave[i])


@_njit()
def _shape_row(geom: tuple[Any, ...], x: float, d: int, out: NDArray[np.float64], r: int) -> None:
    """N(x) (d = 0), N′(x) (1) or N″(x) (2) into row r of ``out``; the caller checks x is on
    the deck.

    Same arithmetic as :meth:`bridgecheck.solvers.basis.BridgeBasis.shape`. ``geom``: kind
    code, span, length, sine wavenumbers, element length, nodes, nodal rows (w, θ), nodal load
    model, segment edges, pointers, coordinates and terms.
    """
    kind, span, length, wave, element, nodes, phi_w, phi_t, nodal = geom[:9]
    edges, seg_ptr, seg_coord, seg_terms = geom[9:]
    nb = out.shape[1]
    if kind == MODAL:
        th = x * (math.pi / span)
        _sine_rows(math.sin(th), math.cos(th), d, out, r, wave)
        return
    if FE_UNIFORM <= kind <= FE_SEARCH:
        n_el = phi_w.shape[0] - 1
        if kind == FE_UNIFORM:
            h = element
            s = min(max(x, 0.0), length) / h
            e = min(math.floor(s), n_el - 1)
            xi = s - e
        else:
            xc = min(max(x, nodes[0]), nodes[-1])
            e = min(max(int(np.searchsorted(nodes, xc, side="right")) - 1, 0), n_el - 1)
            h = nodes[e + 1] - nodes[e]
            xi = (xc - nodes[e]) / h
        if nodal:
            for i in range(nb):
                out[r, i] = (1.0 - xi) * phi_w[e, i] + xi * phi_w[e + 1, i]
            return
        h1, h2, h3, h4 = _hermite(xi, h, d)
        for i in range(nb):
            out[r, i] = (
                h1 * phi_w[e, i] + h2 * phi_t[e, i] + h3 * phi_w[e + 1, i] + h4 * phi_t[e + 1, i]
            )
        return
    if kind == SEGMENTS:
        for i in range(nb):
            out[r, i] = 0.0
        n_seg = edges.size - 1
        seg = min(max(int(np.searchsorted(edges, x, side="right")) - 1, 0), n_seg - 1)
        ell = edges[seg + 1] - edges[seg]
        xi = x - edges[seg]
        for k in range(seg_ptr[seg], seg_ptr[seg + 1]):
            beta = seg_terms[k, 0]
            a = seg_terms[k, 1]
            b = seg_terms[k, 2]
            c = seg_terms[k, 3]
            dd = seg_terms[k, 4]
            sn = math.sin(beta * xi)
            cs = math.cos(beta * xi)
            el = math.exp(-beta * xi)
            er = math.exp(-beta * (ell - xi))
            if d == 0:
                val = a * sn + b * cs + c * el + dd * er
            elif d == 1:
                val = beta * (a * cs - b * sn - c * el + dd * er)
            else:
                val = beta * beta * (-a * sn - b * cs + c * el + dd * er)
            out[r, seg_coord[k]] = val
        return


# --------------------------------------------------------------------------- small algebra
@_njit()
def _cholesky_solve(
    S: NDArray[np.float64], b: NDArray[np.float64], out: NDArray[np.float64]
) -> bool:
    """Solve S x = b for symmetric positive definite S (lower Cholesky in place)."""
    n = b.size
    for j in range(n):
        s = S[j, j]
        for k in range(j):
            s -= S[j, k] * S[j, k]
        if not s > 0.0:
            return False
        ljj = math.sqrt(s)
        inv = 1.0 / ljj
        S[j, j] = inv  # the diagonal keeps 1/L_jj (multiplications instead of divisions)
        for i in range(j + 1, n):
            s = S[i, j]
            for k in range(j):
                s -= S[i, k] * S[j, k]
            S[i, j] = s * inv
    for i in range(n):
        s = b[i]
        for k in range(i):
            s -= S[i, k] * out[k]
        out[i] = s * S[i, i]
    for i in range(n - 1, -1, -1):
        s = out[i]
        for k in range(i + 1, n):
            s -= S[k, i] * out[k]
        out[i] = s * S[i, i]
    return True


@_njit()
def _lu_solve(S: NDArray[np.float64], b: NDArray[np.float64], out: NDArray[np.float64]) -> bool:
    """Solve S x = b by LU with partial pivoting (in place; general S)."""
    n = b.size
    for i in range(n):
        out[i] = b[i]
    for j in range(n):
        p = j
        big = abs(S[j, j])
        for i in range(j + 1, n):
            if abs(S[i, j]) > big:
                big = abs(S[i, j])
                p = i
        if big == 0.0:
            return False
        if p != j:
            for k in range(n):
                S[j, k], S[p, k] = S[p, k], S[j, k]
            out[j], out[p] = out[p], out[j]
        for i in range(j + 1, n):
            f = S[i, j] / S[j, j]
            if f != 0.0:
                for k in range(j + 1, n):
                    S[i, k] -= f * S[j, k]
                out[i] -= f * out[j]
    for i in range(n - 1, -1, -1):
        s = out[i]
        for k in range(i + 1, n):
            s -= S[i, k] * out[k]
        out[i] = s / S[i, i]
    return True


@_njit(inline="always")
def _dot(a: NDArray[np.float64], b: NDArray[np.float64]) -> float:
    s = 0.0
    for i in range(a.size):
        s += a[i] * b[i]
    return s


@_njit(inline="always")
def _rdot(A: NDArray[np.float64], r: int, b: NDArray[np.float64]) -> float:
    """Row r of A times b (no view)."""
    s = 0.0
    for i in range(b.size):
        s += A[r, i] * b[i]
    return s


# --------------------------------------------------------------------------- arguments
# run_batch passes the kernel's arrays in tuples, unpacked once per speed by _run_speed:
#   run      x_start (n_ax,), dt, a0, a1, a2             axle offsets, Newmark coefficients
#   geom     kind, span, length, wave, element, nodes, phi_w, phi_t, nodal, edges, seg_ptr,
#            seg_coord, seg_terms                         the basis (_shape_row, _geometry)
#   deck     mb, cb, kb, k_hat, phi_out, phi_out_acc, phi_mid, phi_mid_acc
#   vehicle  P, mw, nun, nw, nu, body_dof, pitch_dof     axle loads, wheel masses, sizes
#   units    E, E1, cww, kww, muu, cuu, kuu, cuw, kuw, Ainv, Bw, AinvBu, AinvCuw, cwu, kwu,
#            minv, follow, Pu, Pud, Pudd                  per-unit blocks (_matrices)
#   flags    conv, lti, springs, rec_veh, keep_h, keep_s, has_track
#   maxima   maxd, tmaxd, maxa, tmaxa, fmin, fmax, bmax, pmax, fail   (written per speed)
#   hist     hd, hv, ha, hf, hb, hp, hq, hqd, hu, hud                (written per speed, row)
# Inside the step loop every helper is inlined (inline="always": the loop compiles to one
# function, as fast as the single loop it replaced) and takes its arrays one by one. Each
# array argument of an inlined helper is an assignment that numba reference-counts; most of
# these are pruned again, but not all: tuples of arrays unpacked inside the loop, helpers
# around a call of a compiled (non-inlined) function and helpers called once per unit in a
# branch of the unit loop kept atomic reference counts (measured: 1.15–1.7× the time of the
# loop). Hence the helpers that loop over the units themselves (_ground_units_step,
# _ground_contacts) and the calls of _shape_row and the solvers written out in _run_speed.
Array = NDArray[np.float64]
IntArray = NDArray[np.int64]
BoolArray = NDArray[np.bool_]


# --------------------------------------------------------------------------- start (t = 0)
@_njit(inline="always")
def _bridge_start_acceleration(mb: Array, cb: Array, kb: Array, q: Array, qd: Array) -> Array:
    """q̈(0) = −(K_b q + C_b q̇)/M_b: free vibration from (q0, q̇0), no axle on the deck."""
    qdd = np.empty(mb.size)
    for m in range(mb.size):
        qdd[m] = (-kb[m] * q[m] - cb[m] * qd[m]) / mb[m]
    return qdd


@_njit(inline="always")
def _start_rows(
    x_start: Array, geom: tuple[Any, ...], conv: bool, on: BoolArray, G: Array, G1: Array, G2: Array
) -> None:
    """On/off-deck flags and shape rows of the axles at t = 0."""
    length = geom[2]
    for a in range(x_start.size):
        x = x_start[a]
        on[a] = (x >= 0.0) and (x <= length)
        if on[a]:
            _shape_row(geom, x, 0, G, a)
            if conv:
                _shape_row(geom, x, 1, G1, a)
                _shape_row(geom, x, 2, G2, a)


@_njit(inline="always")
def _start_wheels(
    k: int,
    nw: int,
    v: float,
    track: Array,
    i: int,
    row: int,
    G: Array,
    on: BoolArray,
    q: Array,
    qd: Array,
    z: Array,
    z1: Array,
) -> None:
    """z(0) = G q − r, ż(0) = G q̇ − v r′ of the wheels of unit k (eq. (1); ``track``: r, r′,
    r″ of every axle at each row; row 0 here)."""
    for j in range(nw):
        a = k * nw + j
        gq = _rdot(G, a, q) if on[a] else 0.0
        gqd = _rdot(G, a, qd) if on[a] else 0.0
        z[j] = gq - track[i, row, a, 0]
        z1[j] = gqd - v * track[i, row, a, 1]


@_njit(inline="always")
def _start_unit(
    k: int,
    follow: Array,
    cuu: Array,
    kuu: Array,
    cuw: Array,
    kuw: Array,
    minv: Array,
    z: Array,
    z1: Array,
    Ru: Array,
    u: Array,
    ud: Array,
    udd: Array,
) -> None:
    """Unit k at t = 0 on the rail profile (time_stepping docstring, "Start"): u = F z,
    u̇ = F ż with F = −K_uu⁻¹K_uw (``follow``) and ü(0) from eq. (4)."""
    nu, nw = u.shape[1], z.size
    for p in range(nu):
        s0 = 0.0
        s1 = 0.0
        for j in range(nw):
            s0 += follow[k, p, j] * z[j]
            s1 += follow[k, p, j] * z1[j]
        u[k, p] = s0
        ud[k, p] = s1
    for p in range(nu):
        s = 0.0
        for m in range(nu):
            s += cuu[k, p, m] * ud[k, m]
        for m in range(nu):
            s += kuu[k, p, m] * u[k, m]
        for j in range(nw):
            s += cuw[k, p, j] * z1[j]
        for j in range(nw):
            s += kuw[k, p, j] * z[j]
        Ru[p] = s
    for p in range(nu):
        s = 0.0
        for m in range(nu):
            s += minv[k, p, m] * Ru[m]
        udd[k, p] = -s


# --------------------------------------------------------------------------- one step
@_njit(inline="always")
def _rotate_axle_angle(
    a: int,
    n: int,
    x: float,
    was_on: bool,
    span: float,
    s_step: float,
    c_step: float,
    sin_a: Array,
    cos_a: Array,
) -> None:
    """sin θ, cos θ of θ = πx/L of axle a: advanced by the constant step rotation, evaluated
    exactly when the axle enters the deck and every RESEED steps (drift ≤ 2·RESEED·ε)."""
    if was_on and n % RESEED != 0:
        s_new = sin_a[a] * c_step + cos_a[a] * s_step
        cos_a[a] = cos_a[a] * c_step - sin_a[a] * s_step
        sin_a[a] = s_new
    else:
        th = x * (math.pi / span)
        sin_a[a] = math.sin(th)
        cos_a[a] = math.cos(th)


@_njit(inline="always")
def _advance_modal_axles(
    n: int,
    t: float,
    v: float,
    x_start: Array,
    length: float,
    span: float,
    wave: Array,
    derivatives: bool,
    s_step: float,
    c_step: float,
    sin_a: Array,
    cos_a: Array,
    on: BoolArray,
    G: Array,
    G1: Array,
    G2: Array,
) -> None:
    """Modal basis: axle positions x = v t + x₀ at t_{n+1}, which axles are on the deck and
    their rows sin(nπx/L) of G (and of G′, G″ with ``derivatives``; eq. (1): w = G q)."""
    for a in range(x_start.size):
        x = v * t + x_start[a]
        was_on = on[a]
        on[a] = (x >= 0.0) and (x <= length)
        if on[a]:
            _rotate_axle_angle(a, n, x, was_on, span, s_step, c_step, sin_a, cos_a)
            _sine_rows(sin_a[a], cos_a[a], 0, G, a, wave)
            if derivatives:
                _sine_rows(sin_a[a], cos_a[a], 1, G1, a, wave)
                _sine_rows(sin_a[a], cos_a[a], 2, G2, a, wave)


@_njit(inline="always")
def _mark_units(
    on: BoolArray, nw: int, nu: int, has_track: bool, moving: BoolArray, coupled: BoolArray
) -> bool:
    """Units with a wheel on the deck (coupled; they start moving); returns whether any is.
    A bare wheel (no unit DOFs) off the deck on smooth ground stops: its F = P exactly."""
    any_coupled = False
    for k in range(coupled.size):
        c = False
        for j in range(nw):
            if on[k * nw + j]:
                c = True
        coupled[k] = c
        if c:
            moving[k] = True
            any_coupled = True
        elif nu == 0 and not has_track:
            moving[k] = False
    return any_coupled


@_njit(inline="always")
def _bridge_predictors(
    a0: float,
    a1: float,
    a2: float,
    mb: Array,
    cb: Array,
    q: Array,
    qd: Array,
    qdd: Array,
    qt: Array,
    qh: Array,
    Rq: Array,
) -> None:
    """q̃ = a₀q + a₂q̇ + q̈, q̂ = a₁q + q̇ and the right-hand side M_b q̃ + C_b q̂ of eq. (5)."""
    for m in range(q.size):
        qt[m] = a0 * q[m] + a2 * qd[m] + qdd[m]
        qh[m] = a1 * q[m] + qd[m]
        Rq[m] = mb[m] * qt[m] + cb[m] * qh[m]


@_njit(inline="always")
def _moving_load_step(
    on: BoolArray, P: Array, G: Array, k_hat: Array, Rq: Array, qn: Array
) -> None:
    """Loads only (no wheel mass, no unit): Gᵀ P into the right-hand side and the diagonal
    solve q_{n+1} = R / K̂_b of eq. (5)."""
    for a in range(P.size):
        if on[a]:
            for m in range(Rq.size):
                Rq[m] += P[a] * G[a, m]
    for m in range(Rq.size):
        qn[m] = Rq[m] / k_hat[m]


@_njit(inline="always")
def _reset_condensed(S: Array, k_hat: Array) -> None:
    """S = K̂_b (diagonal), before the coupled units add their terms."""
    nb = k_hat.size
    for p in range(nb):
        for m in range(nb):
            S[p, m] = 0.0
        S[p, p] = k_hat[p]


@_njit(inline="always")
def _ground_units_step(
    moving: BoolArray,
    coupled: BoolArray,
    has_track: bool,
    Pu: Array,
    Pud: Array,
    Pudd: Array,
    u: Array,
    ud: Array,
    udd: Array,
    un: Array,
) -> None:
    """Units in motion off the deck on rigid smooth ground (z = 0): u_{n+1} = A⁻¹(M ũ + C û)
    = Pu u + Pud u̇ + Pudd ü (the products formed once, :func:`_ground_step`)."""
    nu = u.shape[1]
    for k in range(moving.size):
        if not moving[k] or coupled[k] or has_track:
            continue
        for p in range(nu):
            s = 0.0
            for m in range(nu):
                s += Pu[k, p, m] * u[k, m] + Pud[k, p, m] * ud[k, m]
            for m in range(nu):
                s += Pudd[k, p, m] * udd[k, m]
            un[k, p] = s


@_njit(inline="always")
def _wheel_predictors(
    k: int,
    nw: int,
    v: float,
    on: BoolArray,
    G: Array,
    qt: Array,
    qh: Array,
    has_track: bool,
    track: Array,
    i: int,
    row: int,
    wqt: Array,
    wqh: Array,
) -> None:
    """Known parts of the wheel motion of unit k (eq. (1)): z̃ = G q̃ + v² r″, ẑ = G q̂ + v r′,
    so that z̈ = a₀G q_{n+1} − z̃ and ż = a₁G q_{n+1} − ẑ (numpy: ``_wheel_loads``; ``track``:
    r, r′, r″ of speed i, every row and axle)."""
    for j in range(nw):
        a = k * nw + j
        if on[a]:
            wqt[j] = _rdot(G, a, qt)
            wqh[j] = _rdot(G, a, qh)
        else:
            wqt[j] = 0.0
            wqh[j] = 0.0
        if has_track:
            wqt[j] = wqt[j] + v * v * track[i, row, a, 2]
            wqh[j] = wqh[j] + v * track[i, row, a, 1]


@_njit(inline="always")
def _unit_predictors(
    k: int,
    a0: float,
    a1: float,
    a2: float,
    u: Array,
    ud: Array,
    udd: Array,
    ut: Array,
    uh: Array,
) -> None:
    """ũ = a₀u + a₂u̇ + ü and û = a₁u + u̇ of unit k."""
    for p in range(u.shape[1]):
        ut[p] = a0 * u[k, p] + a2 * ud[k, p] + udd[k, p]
        uh[k, p] = a1 * u[k, p] + ud[k, p]


@_njit(inline="always")
def _unit_known_part(
    k: int,
    nw: int,
    muu: Array,
    cuu: Array,
    cuw: Array,
    kuw: Array,
    Ainv: Array,
    has_track: bool,
    track: Array,
    i: int,
    row: int,
    ut: Array,
    uh: Array,
    wqh: Array,
    Ru: Array,
    y: Array,
) -> None:
    """The known part of eq. (4) for unit k, R_u = M_uu ũ + C_uu û + C_uw ẑ + K_uw r, and
    y = A⁻¹R_u (numpy: ``_wheel_loads``)."""
    nu = y.shape[1]
    for p in range(nu):
        s = 0.0
        for m in range(nu):
            s += muu[k, p, m] * ut[m]
        s2 = 0.0
        for m in range(nu):
            s2 += cuu[k, p, m] * uh[k, m]
        s3 = 0.0
        for j in range(nw):
            s3 += cuw[k, p, j] * wqh[j]
        Ru[p] = s + s2 + s3
        if has_track:
            s4 = 0.0
            for j in range(nw):
                s4 += kuw[k, p, j] * track[i, row, k * nw + j, 0]
            Ru[p] += s4
    for p in range(nu):
        s = 0.0
        for m in range(nu):
            s += Ainv[k, p, m] * Ru[m]
        y[k, p] = s


@_njit(inline="always")
def _wheels_on_deck(k: int, nw: int, on: BoolArray, idx: IntArray) -> int:
    """The wheels j of unit k on the deck into idx[:n]; returns n (only their rows of G are
    non-zero)."""
    n_on = 0
    for j in range(nw):
        if on[k * nw + j]:
            idx[n_on] = j
            n_on += 1
    return n_on


@_njit(inline="always")
def _wheel_rhs(
    k: int,
    nw: int,
    idx: IntArray,
    n_on: int,
    v: float,
    mw: Array,
    springs: bool,
    cww: Array,
    kww: Array,
    has_track: bool,
    track: Array,
    i: int,
    row: int,
    conv: bool,
    G1: Array,
    qh: Array,
    cwu: Array,
    Bw: Array,
    uh: Array,
    y: Array,
    wqt: Array,
    wqh: Array,
    P: Array,
    rw: Array,
) -> None:
    """r_w of eq. (5) for the wheels of unit k on the deck: P + M_w z̃ + C_ww ẑ + K_ww r
    (+ 2v M_w G′ q̂ with convective terms) + C_wu û − B_w y (numpy: ``_wheel_loads``)."""
    nu = y.shape[1]
    for jj in range(n_on):
        j = idx[jj]
        a = k * nw + j
        r = P[a] + mw[a] * wqt[j]
        if springs:
            s = 0.0
            for jl in range(nw):
                s += cww[k, j, jl] * wqh[jl]
            r += s
            if has_track:
                s = 0.0
                for jl in range(nw):
                    s += kww[k, j, jl] * track[i, row, k * nw + jl, 0]
                r += s
        if conv:
            r += 2.0 * v * mw[a] * _rdot(G1, a, qh)
        if nu > 0:
            s = 0.0
            for m in range(nu):
                s += cwu[k, j, m] * uh[k, m]
            s2 = 0.0
            for m in range(nu):
                s2 += Bw[k, j, m] * y[k, m]
            r += s - s2
        rw[j] = r


@_njit(inline="always")
def _add_unit_to_bridge(
    k: int,
    nw: int,
    idx: IntArray,
    n_on: int,
    E: Array,
    G: Array,
    rw: Array,
    conv: bool,
    hrow: Array,
    Rq: Array,
    S: Array,
) -> None:
    """Gᵀ r_w into the right-hand side and Gᵀ E G into S for unit k (eq. (5); numpy:
    ``_wheel_loads``, ``_condensed_matrix``). Without convective terms S is symmetric and
    only its lower half is formed (the Cholesky solve reads no more)."""
    nb = Rq.size
    for jj in range(n_on):
        j = idx[jj]
        a = k * nw + j
        for m in range(nb):
            Rq[m] += rw[j] * G[a, m]
        for m in range(nb):
            s = 0.0
            for ll in range(n_on):
                b_ = k * nw + idx[ll]
                s += E[k, j, idx[ll]] * G[b_, m]
            hrow[jj, m] = s
        for p in range(nb):
            g = G[a, p]
            for m in range(nb if conv else p + 1):
                S[p, m] += g * hrow[jj, m]


@_njit(inline="always")
def _add_convective_terms(
    k: int,
    nw: int,
    v: float,
    on: BoolArray,
    E1: Array,
    mw: Array,
    G: Array,
    G1: Array,
    G2: Array,
    hrow: Array,
    S: Array,
) -> None:
    """Convective part of S for unit k (eq. (5)): Gᵀ(v E₁ G′ + v² M_w G″)."""
    nb = S.shape[0]
    for j in range(nw):
        a = k * nw + j
        if not on[a]:
            continue
        for m in range(nb):
            s = 0.0
            for jl in range(nw):
                if on[k * nw + jl]:
                    s += E1[k, j, jl] * G1[k * nw + jl, m]
            hrow[j, m] = s
        for p in range(nb):
            g = G[a, p]
            for m in range(nb):
                S[p, m] += v * (g * hrow[j, m]) + (v * v) * (g * (mw[a] * G2[a, m]))


@_njit(inline="always")
def _diagonal_solve(Rq: Array, k_hat: Array, qn: Array) -> None:
    """q_{n+1} = R / K̂_b: eq. (5) with no unit on the deck (S = K̂_b is diagonal)."""
    for m in range(qn.size):
        qn[m] = Rq[m] / k_hat[m]


@_njit(inline="always")
def _recover_unit(
    k: int,
    nw: int,
    v: float,
    on: BoolArray,
    conv: bool,
    G: Array,
    G1: Array,
    qn: Array,
    AinvBu: Array,
    AinvCuw: Array,
    y: Array,
    z: Array,
    z1: Array,
    un: Array,
) -> None:
    """u_{n+1} = y − A⁻¹B_u G q_{n+1} (− v A⁻¹C_uw G′ q_{n+1} with convective terms) of unit
    k (numpy: ``_recover_units``)."""
    for j in range(nw):
        a = k * nw + j
        z[j] = _rdot(G, a, qn) if on[a] else 0.0
        if conv:
            z1[j] = _rdot(G1, a, qn) if on[a] else 0.0
    for p in range(y.shape[1]):
        s = 0.0
        for j in range(nw):
            s += AinvBu[k, p, j] * z[j]
        val = y[k, p] - s
        if conv:
            s = 0.0
            for j in range(nw):
                s += AinvCuw[k, p, j] * z1[j]
            val -= v * s
        un[k, p] = val


@_njit(inline="always")
def _newmark_update(
    dt: float,
    a0: float,
    a2: float,
    q: Array,
    qd: Array,
    qdd: Array,
    qn: Array,
    qdn: Array,
    qddn: Array,
) -> None:
    """q̈_{n+1} = a₀(q_{n+1} − q_n) − a₂q̇_n − q̈_n, q̇_{n+1} = q̇_n + Δt/2 (q̈_n + q̈_{n+1}), then
    the state (q, q̇, q̈) ← step n+1."""
    for m in range(q.size):
        qddn[m] = a0 * (qn[m] - q[m]) - a2 * qd[m] - qdd[m]
        qdn[m] = qd[m] + (0.5 * dt) * (qdd[m] + qddn[m])
    for m in range(q.size):
        q[m] = qn[m]
        qd[m] = qdn[m]
        qdd[m] = qddn[m]


@_njit(inline="always")
def _newmark_update_units(
    dt: float,
    a0: float,
    a2: float,
    moving: BoolArray,
    u: Array,
    ud: Array,
    udd: Array,
    un: Array,
) -> None:
    """The same Newmark update for the units in motion (from u_{n+1} = ``un``)."""
    for k in range(moving.size):
        if not moving[k]:
            continue
        for p in range(u.shape[1]):
            uddn = a0 * (un[k, p] - u[k, p]) - a2 * ud[k, p] - udd[k, p]
            udn = ud[k, p] + (0.5 * dt) * (udd[k, p] + uddn)
            u[k, p] = un[k, p]
            ud[k, p] = udn
            udd[k, p] = uddn


@_njit(inline="always")
def _all_finite(q: Array) -> bool:
    """No NaN or infinity in q (a diverged integration)."""
    ok = True
    for m in range(q.size):
        ok = ok and math.isfinite(q[m])
    return ok


# --------------------------------------------------------------------------- contact forces
@_njit(inline="always")
def _ground_contacts(
    moving: BoolArray,
    coupled: BoolArray,
    has_track: bool,
    nw: int,
    P: Array,
    kwu: Array,
    cwu: Array,
    u: Array,
    ud: Array,
    F: Array,
) -> None:
    """Eq. (2) for the units in motion on smooth rigid ground (z = ż = z̈ = 0):
    F = P − (K_wu u + C_wu u̇)."""
    nu = u.shape[1]
    for k in range(moving.size):
        if not moving[k] or coupled[k] or has_track:
            continue
        for j in range(nw):
            fw = 0.0
            if nu > 0:
                s3 = 0.0
                for m in range(nu):
                    s3 += kwu[k, j, m] * u[k, m]
                s4 = 0.0
                for m in range(nu):
                    s4 += cwu[k, j, m] * ud[k, m]
                fw = s3 + s4
            F[k * nw + j] = P[k * nw + j] - fw


@_njit(inline="always")
def _wheel_motion(
    k: int,
    nw: int,
    v: float,
    on: BoolArray,
    conv: bool,
    G: Array,
    G1: Array,
    G2: Array,
    q: Array,
    qd: Array,
    qdd: Array,
    has_track: bool,
    track: Array,
    i: int,
    row: int,
    P: Array,
    mw: Array,
    w: Array,
    wd: Array,
    F: Array,
) -> None:
    """z, ż of the wheels of unit k (eq. (1), convective terms included when asked) into w, wd
    and the inertia part P − M_w z̈ of eq. (2) into F."""
    for j in range(nw):
        a = k * nw + j
        wj = 0.0
        wdj = 0.0
        wddj = 0.0
        if on[a]:
            wj = _rdot(G, a, q)
            wdj = _rdot(G, a, qd)
            wddj = _rdot(G, a, qdd)
            if conv:
                wdj = wdj + v * _rdot(G1, a, q)
                wddj = wddj + 2 * v * _rdot(G1, a, qd) + (v * v) * _rdot(G2, a, q)
        if has_track:
            wj = wj - track[i, row, a, 0]
            wdj = wdj - v * track[i, row, a, 1]
            wddj = wddj - v * v * track[i, row, a, 2]
        w[j] = wj
        wd[j] = wdj
        F[a] = P[a] - mw[a] * wddj


@_njit(inline="always")
def _suspension_forces(
    k: int,
    nw: int,
    springs: bool,
    kww: Array,
    cww: Array,
    kwu: Array,
    cwu: Array,
    w: Array,
    wd: Array,
    u: Array,
    ud: Array,
    F: Array,
) -> None:
    """The spring and damper part of eq. (2) for unit k: F −= K_ww z + C_ww ż + K_wu u + C_wu u̇."""
    nu = u.shape[1]
    for j in range(nw):
        fw = 0.0
        if springs:
            s1 = 0.0
            for jl in range(nw):
                s1 += kww[k, j, jl] * w[jl]
            s2 = 0.0
            for jl in range(nw):
                s2 += cww[k, j, jl] * wd[jl]
            fw = s1 + s2
        if nu > 0:
            s3 = 0.0
            for m in range(nu):
                s3 += kwu[k, j, m] * u[k, m]
            s4 = 0.0
            for m in range(nu):
                s4 += cwu[k, j, m] * ud[k, m]
            fw += s3 + s4
        F[k * nw + j] -= fw


@_njit(inline="always")
def _contact_forces(
    v: float,
    nw: int,
    moving: BoolArray,
    coupled: BoolArray,
    on: BoolArray,
    conv: bool,
    springs: bool,
    has_track: bool,
    track: Array,
    i: int,
    row: int,
    G: Array,
    G1: Array,
    G2: Array,
    q: Array,
    qd: Array,
    qdd: Array,
    u: Array,
    ud: Array,
    P: Array,
    mw: Array,
    kww: Array,
    cww: Array,
    kwu: Array,
    cwu: Array,
    w: Array,
    wd: Array,
    F: Array,
) -> None:
    """Contact forces F of eq. (2): P for the units at rest, the ground's or the deck's
    reaction for the units in motion."""
    for a in range(P.size):
        F[a] = P[a]
    _ground_contacts(moving, coupled, has_track, nw, P, kwu, cwu, u, ud, F)
    for k in range(moving.size):
        if not moving[k] or (not coupled[k] and not has_track):
            continue
        _wheel_motion(
            k, nw, v, on, conv, G, G1, G2, q, qd, qdd, has_track, track, i, row, P, mw, w, wd, F
        )
        _suspension_forces(k, nw, springs, kww, cww, kwu, cwu, w, wd, u, ud, F)


# --------------------------------------------------------------------------- records
@_njit(inline="always")
def _update_deck_maxima(
    i: int,
    t: float,
    q: Array,
    qdd: Array,
    phi_mid: Array,
    phi_mid_acc: Array,
    maxd: Array,
    tmaxd: Array,
    maxa: Array,
    tmaxa: Array,
) -> None:
    """Running maxima of |w| and |ẅ| at the point of the maxima and their times."""
    dm = abs(_dot(q, phi_mid))
    am = abs(_dot(qdd, phi_mid_acc))
    if dm > maxd[i]:
        maxd[i] = dm
        tmaxd[i] = t
    if am > maxa[i]:
        maxa[i] = am
        tmaxa[i] = t


@_njit(inline="always")
def _update_vehicle_maxima(
    i: int,
    F: Array,
    udd: Array,
    body_dof: int,
    pitch_dof: int,
    fmin: Array,
    fmax: Array,
    bmax: Array,
    pmax: Array,
) -> None:
    """Running min / max of the contact forces and max |ü| of the unit body and pitch DOFs."""
    for a in range(F.size):
        if F[a] < fmin[i, a]:
            fmin[i, a] = F[a]
        if F[a] > fmax[i, a]:
            fmax[i, a] = F[a]
    for k in range(udd.shape[0]):
        if body_dof >= 0 and abs(udd[k, body_dof]) > bmax[i, k]:
            bmax[i, k] = abs(udd[k, body_dof])
        if pitch_dof >= 0 and abs(udd[k, pitch_dof]) > pmax[i, k]:
            pmax[i, k] = abs(udd[k, pitch_dof])


@_njit(inline="always")
def _first_vehicle_maxima(
    i: int,
    F: Array,
    udd: Array,
    body_dof: int,
    pitch_dof: int,
    fmin: Array,
    fmax: Array,
    bmax: Array,
    pmax: Array,
) -> None:
    """The running extremes of the vehicle outputs started from t = 0."""
    for a in range(F.size):
        fmin[i, a] = F[a]
        fmax[i, a] = F[a]
    for k in range(udd.shape[0]):
        if body_dof >= 0:
            bmax[i, k] = abs(udd[k, body_dof])
        if pitch_dof >= 0:
            pmax[i, k] = abs(udd[k, pitch_dof])


@_njit(inline="always")
def _record_deck(
    i: int,
    row: int,
    phi_out: Array,
    phi_out_acc: Array,
    q: Array,
    qd: Array,
    qdd: Array,
    hd: Array,
    hv: Array,
    ha: Array,
) -> None:
    """Deck w, ẇ, ẅ at the output points (row ``row`` of the histories)."""
    for xk in range(phi_out.shape[0]):
        hd[i, row, xk] = _rdot(phi_out, xk, q)
        hv[i, row, xk] = _rdot(phi_out, xk, qd)
        ha[i, row, xk] = _rdot(phi_out_acc, xk, qdd)


@_njit(inline="always")
def _record_vehicle(
    i: int,
    row: int,
    F: Array,
    udd: Array,
    body_dof: int,
    pitch_dof: int,
    hf: Array,
    hb: Array,
    hp: Array,
) -> None:
    """Contact forces and unit body / pitch accelerations (row ``row`` of the histories)."""
    for a in range(F.size):
        hf[i, row, a] = F[a]
    for k in range(udd.shape[0]):
        if body_dof >= 0:
            hb[i, row, k] = udd[k, body_dof]
        if pitch_dof >= 0:
            hp[i, row, k] = udd[k, pitch_dof]


@_njit(inline="always")
def _record_states(
    i: int,
    row: int,
    q: Array,
    qd: Array,
    u: Array,
    ud: Array,
    hq: Array,
    hqd: Array,
    hu: Array,
    hud: Array,
) -> None:
    """The states q, q̇, u, u̇ (row ``row`` of the histories)."""
    for m in range(q.size):
        hq[i, row, m] = q[m]
        hqd[i, row, m] = qd[m]
    for k in range(u.shape[0]):
        for p in range(u.shape[1]):
            hu[i, row, k, p] = u[k, p]
            hud[i, row, k, p] = ud[k, p]


# --------------------------------------------------------------------------- one speed
@_njit(inline="always")
def _unit_arrays(nun: int, nu: int) -> tuple[Array, Array, Array, Array, Array, Array]:
    """u, u̇, ü (the state of the units), u_{n+1}, û and y = A⁻¹R_u, each (nun, nu)."""
    return (
        np.zeros((nun, nu)),
        np.zeros((nun, nu)),
        np.zeros((nun, nu)),
        np.zeros((nun, nu)),
        np.zeros((nun, nu)),
        np.zeros((nun, nu)),
    )


@_njit(inline="always")
def _bridge_arrays(nb: int) -> tuple[Array, Array, Array, Array, Array, Array, Array]:
    """q̃, q̂, the right-hand side of eq. (5), q_{n+1}, q̇_{n+1}, q̈_{n+1} (nb,) and S (nb, nb)."""
    return (
        np.zeros(nb),
        np.zeros(nb),
        np.zeros(nb),
        np.zeros(nb),
        np.zeros(nb),
        np.zeros(nb),
        np.zeros((nb, nb)),
    )


@_njit(inline="always")
def _wheel_arrays(nw: int, nb: int) -> tuple[Array, Array, Array, Array, Array, Array, IntArray]:
    """z̃, ẑ, r_w, z, ż of one unit's wheels (nw,), the (E G) rows (nw, nb), wheel indices."""
    return (
        np.zeros(nw),
        np.zeros(nw),
        np.zeros(nw),
        np.zeros(nw),
        np.zeros(nw),
        np.zeros((nw, nb)),
        np.zeros(nw, dtype=np.int64),
    )


@_njit(inline="always")
def _step_rotation(v: float, dt: float, kind: int, span: float) -> tuple[float, float]:
    """sin, cos of the angle πvΔt/L an axle turns by in one step (modal rows), else (0, 1)."""
    if kind == MODAL:
        return math.sin(v * dt * (math.pi / span)), math.cos(v * dt * (math.pi / span))
    return 0.0, 1.0


@_njit()
def _start(
    i: int,
    v: float,
    run: tuple[Any, ...],
    geom: tuple[Any, ...],
    deck: tuple[Any, ...],
    vehicle: tuple[Any, ...],
    units: tuple[Any, ...],
    flags: tuple[Any, ...],
    track: Array,
    maxima: tuple[Any, ...],
    hist: tuple[Any, ...],
    bridge: tuple[Array, Array, Array],
    cars: tuple[Array, Array, Array],
    rows: tuple[Array, Array, Array, BoolArray],
    status: tuple[BoolArray, BoolArray],
    scratch: tuple[Array, Array, Array, Array],
    init: tuple[Array, Array, Array],
) -> None:
    """Speed i at t = 0 (the arguments of :func:`_run_speed` and its state and scratch
    arrays): on a rail profile every unit starts moving in the static state of its wheels;
    with start states (``init``: u, u̇, ü per speed and unit, non-empty) every unit starts
    moving in its given state instead; the maxima start from the values at t = 0 and row 0 of
    the histories is written.
    Compiled on its own, not inlined: it runs once per speed, and keeps the step loop's
    function smaller for the compiler."""
    # fmt: off
    x_start = run[0]
    phi_out, phi_out_acc, phi_mid, phi_mid_acc = deck[4:]
    P, mw, nun, nw, nu, body_dof, pitch_dof = vehicle
    cww, kww, _, cuu, kuu, cuw, kuw = units[2:9]
    cwu, kwu, minv, follow = units[13:17]
    conv, _, springs, rec_veh, keep_h, keep_s, has_track = flags
    maxd, tmaxd, maxa, tmaxa, fmin, fmax, bmax, pmax = maxima[:8]
    hd, hv, ha, hf, hb, hp, hq, hqd, hu, hud = hist
    q, qd, qdd = bridge
    u, ud, udd = cars
    G, G1, G2, on = rows
    moving, coupled = status
    z, z1, Ru, F = scratch
    given = init[0].shape[0] > 0
    if has_track or given:
        _start_rows(x_start, geom, conv, on, G, G1, G2)
    if has_track:  # on a rail profile every unit moves from the start
        for k in range(nun):
            moving[k] = True
            if nu > 0:
                _start_wheels(k, nw, v, track, i, 0, G, on, q, qd, z, z1)
                _start_unit(k, follow, cuu, kuu, cuw, kuw, minv, z, z1, Ru, u, ud, udd)
    if given:  # the start states given (e.g. of a plain-track run at this point)
        _given_units(i, init[0], init[1], init[2], moving, u, ud, udd)
    if rec_veh:
        if has_track or given:
            _contact_forces(v, nw, moving, coupled, on, conv, springs, has_track, track, i, 0,
                            G, G1, G2, q, qd, qdd, u, ud, P, mw, kww, cww, kwu, cwu, z, z1, F)
        else:
            F[:] = P
        _first_vehicle_maxima(i, F, udd, body_dof, pitch_dof, fmin, fmax, bmax, pmax)
    maxd[i], maxa[i] = abs(_dot(q, phi_mid)), abs(_dot(qdd, phi_mid_acc))
    tmaxd[i], tmaxa[i] = 0.0, 0.0
    if keep_h:
        _record_deck(i, 0, phi_out, phi_out_acc, q, qd, qdd, hd, hv, ha)
        if rec_veh:
            _record_vehicle(i, 0, F, udd, body_dof, pitch_dof, hf, hb, hp)
    if keep_s:
        _record_states(i, 0, q, qd, u, ud, hq, hqd, hu, hud)
    # fmt: on


@_njit(inline="always")
def _given_units(
    i: int,
    u0: Array,
    ud0: Array,
    udd0: Array,
    moving: BoolArray,
    u: Array,
    ud: Array,
    udd: Array,
) -> None:
    """Every unit moving from the start states of speed i (u0, u̇0, ü0: (speed, unit, DOF))."""
    for k in range(u.shape[0]):
        moving[k] = True
        for p in range(u.shape[1]):
            u[k, p] = u0[i, k, p]
            ud[k, p] = ud0[i, k, p]
            udd[k, p] = udd0[i, k, p]


@_njit()
def _run_speed(
    i: int,
    v: float,
    N: int,
    run: tuple[Any, ...],
    geom: tuple[Any, ...],
    deck: tuple[Any, ...],
    vehicle: tuple[Any, ...],
    units: tuple[Any, ...],
    flags: tuple[Any, ...],
    track: Array,
    q0: Array,
    qd0: Array,
    init: tuple[Array, Array, Array],
    maxima: tuple[Any, ...],
    hist: tuple[Any, ...],
) -> None:
    """Speed i (v, N steps): the start at t = 0, then N steps of time_stepping's
    ``_newmark_step`` (eq. (1)–(5)) with their records (the arguments: see above). A failure
    (singular S, non-finite q) writes its step into ``fail`` and stops the speed."""
    # fmt: off
    # (the formatter would put each argument of the long helper calls on its own line)
    x_start, dt, a0, a1, a2 = run
    mb, cb, kb, k_hat, phi_out, phi_out_acc, phi_mid, phi_mid_acc = deck
    P, mw, nun, nw, nu, body_dof, pitch_dof = vehicle
    E, E1, cww, kww, muu, cuu, _, cuw, kuw, Ainv = units[:10]
    Bw, AinvBu, AinvCuw, cwu, kwu, _, _, Pu, Pud, Pudd = units[10:]
    conv, lti, springs, rec_veh, keep_h, keep_s, has_track = flags
    maxd, tmaxd, maxa, tmaxa, fmin, fmax, bmax, pmax, fail = maxima
    hd, hv, ha, hf, hb, hp, hq, hqd, hu, hud = hist
    nb, n_ax = mb.size, P.size
    kind, span, length, wave = geom[0], geom[1], geom[2], geom[3]
    q, qd = q0.copy(), qd0.copy()
    qdd = _bridge_start_acceleration(mb, cb, kb, q, qd)
    u, ud, udd, un, uh, y = _unit_arrays(nun, nu)
    qt, qh, Rq, qn, qdn, qddn, S = _bridge_arrays(nb)
    wqt, wqh, rw, z, z1, hrow, idx = _wheel_arrays(nw, nb)
    ut, Ru = np.zeros(nu), np.zeros(nu)
    G, G1, G2 = np.zeros((n_ax, nb)), np.zeros((n_ax, nb)), np.zeros((n_ax, nb))
    on, sin_a, cos_a = np.zeros(n_ax, dtype=np.bool_), np.zeros(n_ax), np.ones(n_ax)
    moving, coupled = np.zeros(nun, dtype=np.bool_), np.zeros(nun, dtype=np.bool_)
    F = np.empty(n_ax)
    # ---------------------------------------------------------------- start (t = 0)
    _start(i, v, run, geom, deck, vehicle, units, flags, track, maxima, hist,
           (q, qd, qdd), (u, ud, udd), (G, G1, G2, on), (moving, coupled), (z, z1, Ru, F), init)
    # ---------------------------------------------------------------- steps
    s_step, c_step = _step_rotation(v, dt, kind, span)
    rows_d = conv and not lti  # shape-row derivatives: convective terms of a vehicle
    for n in range(N):
        t = (n + 1) * dt
        row = n + 1
        # axles on the deck and their shape rows (eq. (1); numpy: basis.shape)
        if kind == MODAL:
            _advance_modal_axles(n, t, v, x_start, length, span, wave, rows_d, s_step, c_step,
                                 sin_a, cos_a, on, G, G1, G2)
        else:  # written out: an inlined helper around a compiled call (_shape_row) keeps
            # the reference counts of its array arguments in the loop
            for a in range(n_ax):
                x = v * t + x_start[a]
                on[a] = (x >= 0.0) and (x <= length)
                if on[a]:
                    _shape_row(geom, x, 0, G, a)
                    if rows_d:
                        _shape_row(geom, x, 1, G1, a)
                        _shape_row(geom, x, 2, G2, a)
        any_coupled = _mark_units(on, nw, nu, has_track, moving, coupled)
        _bridge_predictors(a0, a1, a2, mb, cb, q, qd, qdd, qt, qh, Rq)
        if lti:
            _moving_load_step(on, P, G, k_hat, Rq, qn)
        else:
            if any_coupled:
                _reset_condensed(S, k_hat)
            _ground_units_step(moving, coupled, has_track, Pu, Pud, Pudd, u, ud, udd, un)
            for k in range(nun):  # the units' part of eq. (5)
                if not moving[k] or (not coupled[k] and not has_track and nu > 0):
                    continue  # at rest, or on the ground (_ground_units_step)
                _wheel_predictors(k, nw, v, on, G, qt, qh, has_track, track, i, row, wqt, wqh)
                if nu > 0:
                    _unit_predictors(k, a0, a1, a2, u, ud, udd, ut, uh)
                    _unit_known_part(k, nw, muu, cuu, cuw, kuw, Ainv, has_track, track, i, row,
                                     ut, uh, wqh, Ru, y)
                if not coupled[k]:
                    continue
                n_on = _wheels_on_deck(k, nw, on, idx)
                _wheel_rhs(k, nw, idx, n_on, v, mw, springs, cww, kww, has_track, track, i, row,
                           conv, G1, qh, cwu, Bw, uh, y, wqt, wqh, P, rw)
                _add_unit_to_bridge(k, nw, idx, n_on, E, G, rw, conv, hrow, Rq, S)
                if conv:
                    _add_convective_terms(k, nw, v, on, E1, mw, G, G1, G2, hrow, S)
            # eq. (5): Cholesky (S symmetric positive definite), LU with convective terms,
            # diagonal with no unit coupled (written out: see the shape rows above)
            if any_coupled:
                ok = _lu_solve(S, Rq, qn) if conv else _cholesky_solve(S, Rq, qn)
                if not ok:
                    fail[i] = n
                    return
            else:
                _diagonal_solve(Rq, k_hat, qn)
            for k in range(nun):
                if moving[k] and nu > 0 and (coupled[k] or has_track):
                    _recover_unit(k, nw, v, on, conv, G, G1, qn, AinvBu, AinvCuw, y, z, z1, un)
        _newmark_update(dt, a0, a2, q, qd, qdd, qn, qdn, qddn)
        if nu > 0:
            _newmark_update_units(dt, a0, a2, moving, u, ud, udd, un)
        # records (numpy: _contact_forces, _update_extremes, _record_histories)
        _update_deck_maxima(i, t, q, qdd, phi_mid, phi_mid_acc, maxd, tmaxd, maxa, tmaxa)
        if rec_veh:
            _contact_forces(v, nw, moving, coupled, on, conv, springs, has_track, track, i, row,
                            G, G1, G2, q, qd, qdd, u, ud, P, mw, kww, cww, kwu, cwu, z, z1, F)
            _update_vehicle_maxima(i, F, udd, body_dof, pitch_dof, fmin, fmax, bmax, pmax)
        if keep_h:
            _record_deck(i, row, phi_out, phi_out_acc, q, qd, qdd, hd, hv, ha)
            if rec_veh:
                _record_vehicle(i, row, F, udd, body_dof, pitch_dof, hf, hb, hp)
        if keep_s:
            _record_states(i, row, q, qd, u, ud, hq, hqd, hu, hud)
        if not _all_finite(q):
            fail[i] = n
            return
    # fmt: on


@_njit(nogil=True)
def _run_speeds(worker: int, n_workers: int, speeds: Array, n_steps: IntArray, *rest: Any) -> None:
    """The speeds ``worker``, ``worker + n_workers``, … of the batch (sorted by their number of
    steps, so the strided split balances the work); ``rest``: the arguments of
    :func:`_run_speed` after the speed and its number of steps. Runs without the GIL, so the
    workers of a thread pool integrate their speeds at the same time."""
    for i in range(worker, speeds.size, n_workers):
        _run_speed(i, speeds[i], n_steps[i], *rest)


# --------------------------------------------------------------------------- driver
def _f(a: object, ndim: int) -> NDArray[np.float64]:
    """A C-contiguous float64 array with ``ndim`` dimensions (an empty one for None)."""
    if a is None:
        return np.zeros((0,) * ndim)
    return np.ascontiguousarray(np.asarray(a, dtype=np.float64))


@dataclass(frozen=True, eq=False)
class _TrackMemo:
    """The rail values of the last :func:`_track_values` call and what they were made for."""

    profile: object
    speeds: NDArray[np.float64]
    x_start: NDArray[np.float64]
    dt: float
    n_steps: NDArray[np.int64]
    values: NDArray[np.float64]

    def rows_for(self, s: BatchSetup, n_rows: int) -> NDArray[np.float64] | None:
        """The values ``s`` needs when they are these or a block of their rows: the same
        profile (object), speeds and step, and a start ``x_start + v·k·Δt`` on this grid (the
        bridge part of a passage whose plain-track twin ran first, k ≥ 0 rows later). The
        rows are the values at this run's positions, which the later start reproduces to
        round-off (≈ 1e-13 m)."""
        if self.profile is not s.profile or self.dt != s.coef.dt:
            return None
        if self.speeds.shape != s.speeds.shape or not np.array_equal(self.speeds, s.speeds):
            return None
        if np.array_equal(self.x_start, s.x_start) and np.array_equal(self.n_steps, s.n_steps):
            return self.values if self.values.shape[1] == n_rows else None
        if s.speeds.size != 1 or s.speeds[0] <= 0:
            return None
        shift = (s.x_start - self.x_start) / (float(s.speeds[0]) * self.dt)
        k = round(float(shift[0])) if shift.size else -1
        on_grid = k >= 0 and np.all(np.abs(shift - k) < 1e-6)
        if not on_grid or k + n_rows > self.values.shape[1]:
            return None
        return np.ascontiguousarray(self.values[:, k : k + n_rows])


#: The last rail values of :func:`_track_values`. The plain-track run of an irregular-track
#: passage and the bridge run (:mod:`bridgecheck.solvers.track_pair`) go over the same rail
#: at the same speed and step: the bridge run's values are the plain-track run's (a block of
#: its rows), not evaluated again (≈ 7 ms a passage).
_TRACK_MEMO: list[_TrackMemo] = []


def _track_values(s: BatchSetup, n_rows: int) -> NDArray[np.float64]:
    """(n_s, n_rows, n_ax, 3): r, r′, r″ at every axle at t = row·Δt (the numpy path's x);
    the previous call's array, or a block of its rows, when the profile (the same object),
    speeds and step are the same and the start is on its grid (:class:`_TrackMemo`; the
    kernel only reads it)."""
    assert s.profile is not None
    for memo in tuple(_TRACK_MEMO):
        rows = memo.rows_for(s, n_rows)
        if rows is not None:
            return rows
    values = _evaluate_track(s, n_rows)
    _TRACK_MEMO[:] = [
        _TrackMemo(
            s.profile, s.speeds.copy(), s.x_start.copy(), s.coef.dt, s.n_steps.copy(), values
        )
    ]
    return values


def _evaluate_track(s: BatchSetup, n_rows: int) -> NDArray[np.float64]:
    assert s.profile is not None
    ns, n_ax = s.speeds.size, s.x_start.size
    out = np.zeros((ns, n_rows, n_ax, 3))
    t = np.arange(1, n_rows) * s.coef.dt
    for i, v in enumerate(s.speeds):
        rows = int(s.n_steps[i]) + 1
        x = np.empty((rows, n_ax))
        x[0] = s.x_start
        x[1:] = v * t[: rows - 1, None] + s.x_start
        r, r1, r2 = (
            np.broadcast_to(np.asarray(a, dtype=float), x.shape) for a in s.profile.evaluate(x)
        )
        out[i, :rows, :, 0] = r
        out[i, :rows, :, 1] = r1
        out[i, :rows, :, 2] = r2
    return out


def _i(a: object) -> NDArray[np.int64]:
    return np.ascontiguousarray(np.asarray(a, dtype=np.int64))


def _geometry(b: BridgeBasis) -> tuple[object, ...]:
    """The basis arguments of the kernel: kind code, span, length, sine wavenumbers, FE mesh
    and nodal mode rows, load model, segment arrays."""
    if b.kind == "modal":
        kind, wave = MODAL, np.asarray(b.mode_numbers, dtype=float) * (math.pi / b.span_m)
    elif b.kind == "fe":
        kind, wave = (FE_UNIFORM if b.element_m > 0 else FE_SEARCH), np.zeros(0)
    else:
        kind, wave = (SEGMENTS if b.kind == "segments" else RIGID), np.zeros(0)
    empty2 = np.zeros((0, 0))
    return (
        kind,
        float(b.span_m),
        float(b.length_m),
        _f(wave, 1),
        float(b.element_m),
        _f(b.node_x_m, 1),
        _f(b.phi_w, 2) if b.phi_w is not None else empty2,
        _f(b.phi_t, 2) if b.phi_t is not None else empty2,
        b.load_model == "nodal",
        _f(b.edges_m, 1),
        _i(b.seg_ptr),
        _i(b.seg_coord),
        _f(b.seg_terms, 2),
    )


def _ground_step(
    muu: NDArray[np.float64], cuu: NDArray[np.float64], Ainv: NDArray[np.float64], coef: object
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
    """Matrices of the unit step on rigid smooth ground (z = 0):
    u_{n+1} = A⁻¹(M(a₀u + a₂u̇ + ü) + C(a₁u + u̇)) = Pu u + Pud u̇ + Pudd ü."""
    a0, a1, a2 = coef.a0, coef.a1, coef.a2  # type: ignore[attr-defined]
    AM, AC = Ainv @ muu, Ainv @ cuu
    return (
        np.ascontiguousarray(a0 * AM + a1 * AC),
        np.ascontiguousarray(a2 * AM + AC),
        np.ascontiguousarray(AM),
    )


def _matrices(s: BatchSetup) -> tuple[NDArray[np.float64], ...]:
    """Per-unit matrices for the kernel, the condensed blocks undone from their …T form."""
    sysm, cu = s.system, s.units
    nun, nw, nu = sysm.n_units, sysm.n_w, sysm.n_u

    def sw(a: NDArray[np.float64] | None) -> NDArray[np.float64] | None:
        return None if a is None else np.swapaxes(a, 1, 2)

    cww = sysm.c_ww if sysm.c_ww is not None else np.zeros((nun, nw, nw))
    kww = sysm.k_ww if sysm.k_ww is not None else np.zeros((nun, nw, nw))
    if nu:
        assert sysm.m_uu is not None
        unit = [
            sysm.m_uu,
            sysm.c_uu,
            sysm.k_uu,
            sysm.c_uw,
            sysm.k_uw,
            sw(cu.AinvT),
            sw(cu.BwT),
            sw(cu.AinvBuT),
            sw(cu.AinvCuwT),
            sw(cu.cwuT),
            sw(cu.kwuT),
            np.linalg.inv(sysm.m_uu),
        ]
    else:
        uu, uw, wu = np.zeros((nun, 0, 0)), np.zeros((nun, 0, nw)), np.zeros((nun, nw, 0))
        unit = [uu, uu, uu, uw, uw, uu, wu, uw, uw, wu, wu, uu]
    muu, cuu, kuu, cuw, kuw, Ainv, Bw, AinvBu, AinvCuw, cwu, kwu, minv = (_f(m, 3) for m in unit)
    follow = _f(s.static_follow, 3) if s.static_follow is not None else np.zeros((nun, nu, nw))
    return (
        _f(cu.E, 3),
        _f(cu.E1, 3),
        _f(cww, 3),
        _f(kww, 3),
        muu,
        cuu,
        kuu,
        cuw,
        kuw,
        Ainv,
        Bw,
        AinvBu,
        AinvCuw,
        cwu,
        kwu,
        minv,
        follow,
        *_ground_step(muu, cuu, Ainv, s.coef),
    )


def _outputs(s: BatchSetup, n_rows: int) -> dict[str, NDArray[np.float64]]:
    """The kernel's output arrays (histories only where kept; 1-sized placeholders elsewhere)."""
    ns, nb, nx = s.speeds.size, s.basis.n, s.phi_out.shape[0]
    n_ax, nun, nu = s.system.n_axles, s.system.n_units, s.system.n_u
    shape_h = (ns, n_rows) if s.keep_histories else (1, 1)
    shape_s = (ns, n_rows) if s.keep_states else (1, 1)
    one = (1, 1, 1)
    return {
        "maxd": np.zeros(ns),
        "tmaxd": np.zeros(ns),
        "maxa": np.zeros(ns),
        "tmaxa": np.zeros(ns),
        "fmin": np.zeros((ns, n_ax)),
        "fmax": np.zeros((ns, n_ax)),
        "bmax": np.zeros((ns, nun)),
        "pmax": np.zeros((ns, nun)),
        "hd": np.zeros(shape_h + (nx,)),
        "hv": np.zeros(shape_h + (nx,)),
        "ha": np.zeros(shape_h + (nx,)),
        "hf": np.zeros(shape_h + (n_ax,) if s.records_vehicle else one),
        "hb": np.zeros(shape_h + (nun,) if s.records_body else one),
        "hp": np.zeros(shape_h + (nun,) if s.records_pitch else one),
        "hq": np.zeros(shape_s + (nb,)),
        "hqd": np.zeros(shape_s + (nb,)),
        "hu": np.zeros(shape_s + (nun, nu)),
        "hud": np.zeros(shape_s + (nun, nu)),
        "fail": np.full(ns, -1, dtype=np.int64),  # the step of a failure (−1: none)
    }


def _records(s: BatchSetup, out: dict[str, NDArray[np.float64]]) -> tuple[Extremes, Histories]:
    """The kernel's outputs as the numpy path's Extremes and Histories ((step, speed) views)."""
    from bridgecheck.solvers.time_stepping import Extremes, Histories

    rec = s.records_vehicle
    ex = Extremes(
        max_d=out["maxd"],
        t_max_d=out["tmaxd"],
        max_a=out["maxa"],
        t_max_a=out["tmaxa"],
        body_max=out["bmax"] if s.records_body else None,
        f_min=out["fmin"] if rec else None,
        f_max=out["fmax"] if rec else None,
        pitch_max=out["pmax"] if s.records_pitch else None,
    )

    def st(a: NDArray[np.float64]) -> NDArray[np.float64]:
        return np.swapaxes(a, 0, 1)

    h = Histories()
    if s.keep_histories:
        h.d, h.v, h.a = st(out["hd"]), st(out["hv"]), st(out["ha"])
        h.force = st(out["hf"]) if rec else None
        h.body = st(out["hb"]) if s.records_body else None
        h.pitch = st(out["hp"]) if s.records_pitch else None
    if s.keep_states:
        h.q, h.qd, h.u, h.ud = st(out["hq"]), st(out["hqd"]), st(out["hu"]), st(out["hud"])
    return ex, h


def run_batch(
    s: BatchSetup, q0: object, qd0: object, start: UnitStart | None = None
) -> tuple[Extremes, Histories]:
    """Integrate one sorted batch with the compiled kernel; the same records as the numpy path.

    The kernel's arguments, in order: the speeds and the step, the basis (:func:`_geometry`),
    the bridge coordinates, the vehicle (sizes, :func:`_matrices`, reported DOFs), the flags,
    the rail values and start state (bridge; units when ``start`` is given, in the batch's
    sorted order), and the outputs (:func:`_outputs`).
    """
    from bridgecheck.errors import SolverError

    b, sysm = s.basis, s.system
    if s.convective and not s.lti and b.kind == "fe" and b.load_model == "nodal":
        b.shape(np.zeros(1), 1)  # raises the numpy path's SolverError (no shape derivatives)
    ns, nb = s.speeds.size, b.n
    n_rows = (int(s.n_steps.max()) if ns else 0) + 1
    has_track = s.profile is not None and (sysm.n_u > 0 or s.has_mass)
    track = _track_values(s, n_rows) if has_track else np.zeros((1, 1, 1, 3))
    q_init = np.zeros(nb) if q0 is None else _f(np.broadcast_to(np.asarray(q0, float), (nb,)), 1)
    qd_init = np.zeros(nb) if qd0 is None else _f(np.broadcast_to(np.asarray(qd0, float), (nb,)), 1)
    body = sysm.body_dof if s.records_body and sysm.body_dof is not None else -1
    pitch = sysm.pitch_dof if s.records_pitch and sysm.pitch_dof is not None else -1
    run = (_f(s.x_start, 1), s.coef.dt, s.coef.a0, s.coef.a1, s.coef.a2)
    deck = (
        _f(b.mass, 1),
        _f(b.damping, 1),
        _f(b.stiffness, 1),
        _f(s.k_hat, 1),
        _f(s.phi_out, 2),
        _f(s.phi_out_acc, 2),
        _f(s.phi_mid, 1),
        _f(s.phi_mid_acc, 1),
    )
    vehicle = (
        _f(sysm.static_loads_n, 1),
        _f(sysm.wheel_mass_kg, 1),
        sysm.n_units,
        sysm.n_w,
        sysm.n_u,
        body,
        pitch,
    )
    flags = (
        s.convective,
        s.lti,
        s.has_wheel_springs,
        s.records_vehicle,
        s.keep_histories,
        s.keep_states,
        has_track,
    )
    out = _outputs(s, n_rows)
    maxima = tuple(out[k] for k in ("maxd", "tmaxd", "maxa", "tmaxa", "fmin", "fmax"))
    maxima += (out["bmax"], out["pmax"], out["fail"])
    hist = tuple(out[k] for k in ("hd", "hv", "ha", "hf", "hb", "hp", "hq", "hqd", "hu", "hud"))
    args = (
        _f(s.speeds, 1),
        _i(s.n_steps),
        run,
        _geometry(b),
        deck,
        vehicle,
        _matrices(s),
        flags,
        track,
        q_init,
        qd_init,
        _unit_start(s, start),
        maxima,
        hist,
    )
    n_workers = kernel_threads(ns)
    if n_workers == 1:
        _run_speeds(0, 1, *args)
    else:
        with ThreadPoolExecutor(max_workers=n_workers) as pool:
            jobs = [pool.submit(_run_speeds, w, n_workers, *args) for w in range(n_workers)]
            for job in jobs:
                job.result()
    failed = np.flatnonzero(out["fail"] >= 0)
    if failed.size:
        t_fail = (int(out["fail"][failed[0]]) + 1) * s.coef.dt
        raise SolverError(f"integration diverged at t = {t_fail:.4g} s (non-finite response)")
    return _records(s, out)


def _unit_start(s: BatchSetup, start: UnitStart | None) -> tuple[Array, Array, Array]:
    """The kernel's start states (speed in the batch's sorted order, unit, DOF); empty arrays
    for the usual start."""
    if start is None:
        empty = np.zeros((0, 0, 0))
        return empty, empty, empty
    return tuple(_f(a[s.order], 3) for a in start.arrays())  # type: ignore[return-value]  # three arrays


def warm_up() -> float:
    """Compile (or load from the cache) the kernel on a tiny case; returns the seconds taken.

    An install or CI step can call it once (``python -c "from bridgecheck.solvers.kernel
    import warm_up; warm_up()"``) so that the first real passage does not pay the JIT.
    """
    import time

    from bridgecheck.solvers.basis import BridgeBasis
    from bridgecheck.solvers.time_stepping import integrate
    from bridgecheck.solvers.vehicle_system import VehicleSystem

    t0 = time.perf_counter()
    one = np.ones(1)
    basis = BridgeBasis(
        kind="modal",
        span_m=10.0,
        mass=one,
        damping=0.1 * one,
        stiffness=100.0 * one,
        frequencies_hz=np.sqrt(100.0) / (2 * math.pi) * one,
        accel_mask=np.ones(1, dtype=bool),
        cutoff_hz=30.0,
        mode_numbers=one.copy(),
    )
    unit = np.ones((1, 1, 1))
    system = VehicleSystem(
        axle_positions_m=np.zeros(1),
        static_loads_n=np.ones(1),
        wheel_mass_kg=np.ones(1),
        m_uu=unit,
        c_uu=unit,
        k_uu=unit,
        c_uw=-unit,
        k_uw=-unit,
        c_ww=unit,
        k_ww=unit,
        body_dof=0,
    )
    integrate(basis, system, [1.0], 1e-3, 5, x_out_m=[5.0], compiled=True)
    return time.perf_counter() - t0
