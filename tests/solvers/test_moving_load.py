"""Validation of the exact modal moving-load solver (issue #3, paper §2.1 eq. (3)).

Every number is checked against something the solver did not produce: an independent real-
arithmetic closed form of each modal equation (Frýba's single moving force), scipy's solve_ivp,
exact statics, resonance speeds of eq. (15), and convergence in modes and sampling step.
"""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from bridgecheck.errors import InputError
from bridgecheck.model.bridge import Bridge
from bridgecheck.model.train import Train
from bridgecheck.solvers import moving_load as ml
from bridgecheck.solvers import solve as dispatch_solve
from bridgecheck.solvers.base import SolverSettings

P = 100e3
SPAN = 20.0
EI = 1.0e10
F1 = 3.0


def fryba_bridge(zeta: float, n_modes: int) -> Bridge:
    return Bridge.from_parameters(
        span_m=SPAN, EI_Nm2=EI, first_frequency_hz=F1, damping_ratio=zeta, n_modes=n_modes
    )


def closed_form_midspan(bridge: Bridge, speed: float, t: np.ndarray, n_modes: int) -> np.ndarray:
    """Single force P crossing at speed v: Σ_n φ_n(L/2) q_n(t), each q_n in closed form.

    Derived independently (real arithmetic, undetermined coefficients), zero initial conditions:
    forced phase 0 ≤ t ≤ T = L/v: q = A sin Ωt + B cos Ωt + e^{−ζωt}(C1 sin ω_d t + C2 cos ω_d t)
    with F0 = 2P/(m̄L), D = (ω²−Ω²)² + (2ζωΩ)², A = F0(ω²−Ω²)/D, B = −2ζωΩF0/D, C2 = −B,
    C1 = (ζωC2 − AΩ)/ω_d; undamped resonance Ω = ω: q = F0/(2ω²)(sin ωt − ωt cos ωt).
    Free phase t > T: damped free vibration from (q(T), q'(T)).
    """
    L, m, z = bridge.span_m, bridge.mass_kg_per_m, bridge.damping_ratio
    F0 = 2 * P / (m * L)
    T = L / speed
    y = np.zeros_like(t)
    for n in range(1, n_modes + 1):
        w = bridge.circular_frequency(n)
        W = n * math.pi * speed / L
        wd = w * math.sqrt(1 - z * z)

        if z == 0.0 and abs(W - w) < 1e-12 * w:

            def q(tt: np.ndarray, w: float = w) -> np.ndarray:
                return F0 / (2 * w * w) * (np.sin(w * tt) - w * tt * np.cos(w * tt))

            def qd(tt: np.ndarray, w: float = w) -> np.ndarray:
                return F0 / (2 * w * w) * (w * w * tt * np.sin(w * tt))
        else:
            D = (w * w - W * W) ** 2 + (2 * z * w * W) ** 2
            A = F0 * (w * w - W * W) / D
            B = -2 * z * w * W * F0 / D
            C2 = -B
            C1 = (z * w * C2 - A * W) / wd

            def q(  # the mode's constants bound as defaults (B023)
                tt: np.ndarray, A=A, B=B, W=W, w=w, C1=C1, C2=C2, wd=wd
            ) -> np.ndarray:
                return (
                    A * np.sin(W * tt)
                    + B * np.cos(W * tt)
                    + np.exp(-z * w * tt) * (C1 * np.sin(wd * tt) + C2 * np.cos(wd * tt))
                )

            def qd(tt: np.ndarray, A=A, B=B, W=W, w=w, C1=C1, C2=C2, wd=wd) -> np.ndarray:
                e = np.exp(-z * w * tt)
                return (
                    A * W * np.cos(W * tt)
                    - B * W * np.sin(W * tt)
                    + e
                    * (
                        (-z * w * C1 - wd * C2) * np.sin(wd * tt)
                        + (-z * w * C2 + wd * C1) * np.cos(wd * tt)
                    )
                )

        qT, vT = float(q(np.array([T]))[0]), float(qd(np.array([T]))[0])
        tau = np.maximum(t - T, 0.0)
        free = np.exp(-z * w * tau) * (
            qT * np.cos(wd * tau) + (vT + z * w * qT) / wd * np.sin(wd * tau)
        )
        qn = np.where(t <= T, q(np.clip(t, 0.0, T)), free)
        y += math.sin(n * math.pi / 2) * qn
    return np.where(t < 0, 0.0, y)


def dense_max(f, t_end: float, n: int = 200_001) -> float:
    """Max |f| on a dense grid then on a 2000-point grid around the best sample."""
    t = np.linspace(0.0, t_end, n)
    y = np.abs(f(t))
    k = int(np.argmax(y))
    tt = np.linspace(t[max(k - 1, 0)], t[min(k + 1, n - 1)], 2001)
    return float(max(y[k], np.abs(f(tt)).max()))


@pytest.mark.parametrize("zeta", [0.0, 0.02])
@pytest.mark.parametrize("n_modes", [1, 9])
@pytest.mark.parametrize("alpha", [0.1, 0.25, 0.5, 0.62, 1.0])
def test_fryba_single_force_dynamic_coefficient(zeta: float, n_modes: int, alpha: float) -> None:
    """DAF = max y(L/2)/(PL³/48EI) vs α = v/(2 f1 L), against the closed form.

    Tolerance 1e-7 relative: both sides are exact; the residue is the dense-grid search of the
    closed form (bounded below 1e-8 by the 2000-point local refinement) and rounding. α = 1,
    ζ = 0 is the undamped resonance Ω = ω (solver's degenerate branch, ζ floor 1e-7 → ≤ 1e-6).
    """
    bridge = fryba_bridge(zeta, n_modes)
    speed = alpha * 2 * F1 * SPAN
    train = Train.from_axles("P", [0.0], P)
    st = SolverSettings(n_modes=n_modes, keep_histories=False)
    r = ml.solve(bridge, train, speed, st)
    t_end = SPAN / speed + 2.0 / F1
    ref = dense_max(lambda t: closed_form_midspan(bridge, speed, t, n_modes), t_end)
    tol = 1e-6 if (alpha == 1.0 and zeta == 0.0) else 1e-7
    assert r.max_displacement_m == pytest.approx(ref, rel=tol)
    # the exact static reference PL³/48EI (bridge statics, not modal-truncated)
    assert r.static_displacement_m == pytest.approx(P * SPAN**3 / (48 * EI), rel=1e-12)


def test_fryba_literature_value_one_mode_undamped() -> None:
    """Frýba (Vibration of Solids and Structures under Moving Loads, 1972/1999 §1): one-term
    solution, undamped, max dynamic coefficient 1.743 at α ≈ 0.62. Quoted to 3 decimals →
    tolerance 1e-3 on δ and 0.01 on α (grid step 0.0025)."""
    bridge = fryba_bridge(0.0, 1)
    alphas = np.arange(0.58, 0.66, 0.0025)
    mx = ml.maxima_many(
        bridge, Train.from_axles("P", [0.0], P), alphas * 2 * F1 * SPAN, SolverSettings(n_modes=1)
    )
    daf = mx.max_displacement_m / mx.static_displacement_m
    k = int(np.argmax(daf))
    assert daf[k] == pytest.approx(1.743, abs=1e-3)
    assert alphas[k] == pytest.approx(0.62, abs=0.01)


def test_history_matches_solve_ivp_multi_axle() -> None:
    """Histories (5 modes, 6 axles, damped) against solve_ivp (DOP853, rtol 1e-11), integrated
    piecewise between axle events. Tolerance 1e-8 of the peak: the integrator's error."""
    bridge = Bridge.from_parameters(
        span_m=32.0, E_Pa=3.55e10, I_m4=11.092, first_frequency_hz=4.898, n_modes=5
    )
    train = Train.from_axles("t", [0, 2.5, 18, 20.5, 26.3, 28.8], 150e3)
    speed = 60.0
    st = SolverSettings(n_modes=5)
    r = ml.solve(bridge, train, speed, st)
    L, m, z = bridge.span_m, bridge.mass_kg_per_m, bridge.damping_ratio
    ns = np.arange(1, 6)
    w = bridge.circular_frequency(ns)
    p, loads = train.positions_m, train.loads_n

    def rhs(t: float, u: np.ndarray) -> np.ndarray:
        x = speed * t - p
        on = (x >= 0) & (x <= L)
        F = (
            2
            / (m * L)
            * (loads[on][None, :] * np.sin(ns[:, None] * np.pi * x[on][None, :] / L)).sum(1)
        )
        return np.concatenate([u[5:], F - 2 * z * w * u[5:] - w**2 * u[:5]])

    ts = r.time_s
    ev = np.sort(np.concatenate([p, p + L])) / speed
    bounds = np.unique(np.concatenate([[0.0], ev[ev < ts[-1]], [ts[-1]]]))
    u = np.zeros(10)
    Q = np.zeros((ts.size, 5))
    for a, b in itertools.pairwise(bounds):
        sel = (ts >= a) & (ts <= b)
        sol = solve_ivp(
            rhs,
            (a, b),
            u,
            t_eval=np.unique(np.append(ts[sel], b)),
            rtol=1e-11,
            atol=1e-16,
            method="DOP853",
        )
        Q[sel] = sol.y[:5, : int(sel.sum())].T
        u = sol.y[:, -1]
    yref = Q @ np.sin(ns * np.pi / 2)
    peak = np.abs(yref).max()
    assert np.abs(yref - r.displacement_m[:, 0]).max() < 1e-8 * peak
    # the reported maximum is never below any history sample and within its error bound above
    assert r.max_displacement_m >= np.abs(r.displacement_m[:, 0]).max() - 1e-15
    assert r.max_displacement_m - peak <= r.info["max_displacement_error_bound_m"] + 1e-3 * peak


def test_speed_to_zero_gives_statics() -> None:
    """v → 0: max deflection → static. Single central-passing axle, 10 modes (odd up to 9).

    Against exact statics PL³/48EI: modal truncation of a central point load
    1 − (96/π⁴)Σ_{n odd ≤ 9} n⁻⁴ = 1.61e-4 plus the quasi-static dynamic increment O(α),
    α = v/(2 f1 L) = 1.7e-4 → tolerance 4e-4. Against the modal-truncated static series the
    only difference is O(α) → tolerance 3e-4.
    """
    bridge = fryba_bridge(0.02, 10)
    speed = 0.02
    r = ml.solve(
        bridge, Train.from_axles("P", [0.0], P), speed, SolverSettings(keep_histories=False)
    )
    exact = P * SPAN**3 / (48 * EI)
    modal = sum(2 * P * SPAN**3 / (EI * math.pi**4 * n**4) for n in range(1, 10, 2))
    trunc = 1 - modal / exact
    assert trunc == pytest.approx(1.61e-4, rel=0.01)
    assert r.max_displacement_m == pytest.approx(exact, rel=4e-4)
    assert r.max_displacement_m == pytest.approx(modal, rel=3e-4)
    assert r.daf == pytest.approx(1.0, abs=4e-4)


def test_sweep_peaks_at_resonance_speeds() -> None:
    """Regular train (24 axles every d = 10 m), f1 = 4 Hz: DAF peaks at V_i = f1·d/i (eq. (15)).

    Tolerance 1.5 % on the speed: the peak of a damped resonance of a finite train lies within
    ~ζ-order of f1·d (damped frequency, finite-train build-up) plus the 0.25 km/h grid step."""
    bridge = Bridge.from_parameters(
        span_m=20.0, EI_Nm2=5e10, first_frequency_hz=4.0, damping_ratio=0.02, n_modes=5
    )
    d = 10.0
    train = Train.from_axles("regular", np.arange(24) * d, 150e3)
    speeds_kmh = np.arange(60.0, 170.0, 0.25)
    mx = ml.maxima_many(bridge, train, speeds_kmh / 3.6, SolverSettings())
    daf = mx.max_displacement_m / mx.static_displacement_m
    v1 = 3.6 * 4.0 * d  # 144 km/h
    v2 = v1 / 2  # 72 km/h
    k = int(np.argmax(daf))
    assert speeds_kmh[k] == pytest.approx(v1, rel=0.015)
    band = (speeds_kmh > 0.8 * v2) & (speeds_kmh < 1.2 * v2)
    k2 = int(np.argmax(np.where(band, daf, -1)))
    assert speeds_kmh[k2] == pytest.approx(v2, rel=0.015)
    # a resonance is a resonance: well above the off-resonance level between them
    mid = (speeds_kmh > 95) & (speeds_kmh < 115)
    assert daf[k] > 1.5 * daf[mid].max()


def test_convergence_in_modes_reported() -> None:
    """Max midspan displacement vs number of modes (paper bridge, HSLM-like pair of bogies).

    Adding odd mode n changes the maximum by less than 2·n⁻⁴ of it (its static share is n⁻⁴ of
    mode 1's, times a dynamic factor < 2 since α_n = α/n ≪ 1), and by < 1e-4 from 9 to 11
    modes: the default 10 modes are converged for displacement to ~1e-5. Measured (printed):
    5.5e-3, 1.4e-4, 2.9e-4, 8.0e-6, 9.7e-6 for n = 3, 5, 7, 9, 11."""
    bridge = Bridge.from_parameters(
        span_m=32.0, E_Pa=3.55e10, I_m4=11.092, first_frequency_hz=4.898, n_modes=11
    )
    train = Train.from_axles("bogies", [0, 2.5, 18, 20.5], 170e3)
    vals = []
    for n in (1, 3, 5, 7, 9, 11):
        vals.append(
            ml.solve(
                bridge, train, 80.0, SolverSettings(n_modes=n, keep_histories=False)
            ).max_displacement_m
        )
    diffs = np.abs(np.diff(vals)) / vals[-1]
    print("relative change per added odd mode:", diffs)
    n_added = np.array([3, 5, 7, 9, 11], dtype=float)
    assert np.all(diffs < 2.0 * n_added**-4)
    assert diffs[-1] < 1e-4


def test_sampling_step_does_not_change_the_maximum() -> None:
    """The maximum comes from exact refinement, so the coarse step only changes the work: steps
    from 1/32 to 23 times the default (the latter far too coarse to see the 44 Hz mode or even
    separate the 4.9 Hz peaks: only the interval bounds find the right windows) give the same
    maxima (1e-7 / 1e-6 relative), and a brute-force 5 µs evaluation of the exact solution
    agrees (1e-7: its own sampling error is (π·f·5 µs)² < 1e-6 for the 44 Hz mode, far less for
    the displacement peak)."""
    bridge = Bridge.from_parameters(
        span_m=32.0, E_Pa=3.55e10, I_m4=11.092, first_frequency_hz=4.898, n_modes=10
    )
    train = Train.from_axles("t", [0, 2.5, 18, 20.5, 26.3, 28.8, 44.3, 46.8], 170e3)
    speed = 95.0
    base = ml.solve(bridge, train, speed, SolverSettings(keep_histories=False))
    dt0 = base.info["coarse_time_step_s"]
    for frac in (1 / 32, 1 / 4, 2.0, 7.3, 23.0):
        r = ml.solve(
            bridge, train, speed, SolverSettings(time_step_s=dt0 * frac, keep_histories=False)
        )
        assert r.max_displacement_m == pytest.approx(base.max_displacement_m, rel=1e-7)
        assert r.max_acceleration_m_s2 == pytest.approx(base.max_acceleration_m_s2, rel=1e-6)
    t = np.arange(0.0, (train.length_m + 32.0) / speed + 2 / 4.898, 5e-6)
    y, _, a = ml.evaluate_history(bridge, train, speed, t)
    assert base.max_displacement_m >= np.abs(y).max() - 1e-15
    assert base.max_displacement_m == pytest.approx(np.abs(y).max(), rel=1e-7)
    assert base.max_acceleration_m_s2 >= np.abs(a).max() - 1e-12
    assert base.max_acceleration_m_s2 == pytest.approx(np.abs(a).max(), rel=1e-6)


def test_solve_many_equals_solve() -> None:
    """Vectorised speeds give the same numbers as one speed at a time (1e-12: same formulas,
    different blocking)."""
    bridge = fryba_bridge(0.02, 6)
    train = Train.from_axles("t", [0, 3, 17, 20], 120e3)
    sp = [20.0, 35.5, 61.0]
    many = ml.solve_many(bridge, train, sp, SolverSettings(keep_histories=False))
    for s, rm in zip(sp, many, strict=False):
        r1 = ml.solve(bridge, train, s, SolverSettings(keep_histories=False))
        assert rm.max_displacement_m == pytest.approx(r1.max_displacement_m, rel=1e-12)
        assert rm.max_acceleration_m_s2 == pytest.approx(r1.max_acceleration_m_s2, rel=1e-12)


def test_acceleration_uses_modes_below_cutoff() -> None:
    """Deck acceleration from modes ≤ cutoff only: with cutoff just above f1 it equals the
    1-mode acceleration (1e-12), and histories at other x use the same rule."""
    bridge = fryba_bridge(0.02, 6)
    train = Train.from_axles("t", [0, 3, 17, 20], 120e3)
    r_cut = ml.solve(
        bridge, train, 40.0, SolverSettings(acceleration_cutoff_hz=F1 * 1.01, keep_histories=False)
    )
    r_one = ml.solve(bridge, train, 40.0, SolverSettings(n_modes=1, keep_histories=False))
    assert r_cut.max_acceleration_m_s2 == pytest.approx(r_one.max_acceleration_m_s2, rel=1e-12)
    assert r_cut.max_displacement_m != pytest.approx(r_one.max_displacement_m, rel=1e-6)


def test_histories_at_output_points_and_dispatch() -> None:
    bridge = fryba_bridge(0.02, 4)
    train = Train.from_axles("t", [0, 3], 120e3)
    st = SolverSettings(output_x_m=(5.0, 10.0, 15.0))
    r = dispatch_solve(bridge, train, 30.0, settings=st)
    assert r.model == "moving_load" and r.displacement_m.shape == (r.time_s.size, 3)
    # causality: nothing moves at t = 0 (first axle on the bearing, zero initial state)
    assert np.all(r.displacement_m[0] == 0.0)
    # midspan column equals the maxima engine's midspan within its error bound
    assert np.abs(r.displacement_m[:, 1]).max() <= r.max_displacement_m + 1e-15
    with pytest.raises(InputError, match="model"):
        dispatch_solve(bridge, train, 30.0, model="moving_lod")
    with pytest.raises(InputError, match="discretisation"):
        dispatch_solve(bridge, train, 30.0, settings=SolverSettings(discretisation="xfem"))  # type: ignore[arg-type]


@pytest.mark.parametrize("bad", [0.0, -3.0, float("nan"), 400.0, "fast"])
def test_bad_speed_raises_input_error(bad: object) -> None:
    bridge = fryba_bridge(0.02, 2)
    with pytest.raises(InputError, match="speed_m_s"):
        ml.solve(bridge, Train.from_axles("t", [0.0], 1e5), bad)  # type: ignore[arg-type]


def test_staged_candidates_equal_all_mode_coarse_pass(monkeypatch) -> None:
    """The default coarse pass samples only the acceleration modes and bounds the others;
    sampling every mode instead must give the same maxima (1e-12: same exact refinement, the
    bounds only decide where to look). Low and resonant speeds of a long regular train, where
    many near-equal peaks compete."""
    bridge = Bridge.from_parameters(
        span_m=32.0, E_Pa=3.55e10, I_m4=11.092, first_frequency_hz=4.898, n_modes=10
    )
    pos = np.concatenate([[0.0, 3.0], np.arange(1, 16) * 18.0, np.arange(1, 16) * 18.0 + 2.0])
    train = Train.from_axles("regular", np.sort(pos), 170e3)
    speeds = np.array([15.0, 22.0, 41.0, 65.0, 88.2, 120.0])
    for st in (SolverSettings(), SolverSettings(time_step_s=0.03)):  # default and very coarse
        monkeypatch.setattr(ml, "_COARSE_ALL_MODES", False)
        staged = ml.maxima_many(bridge, train, speeds, st)
        monkeypatch.setattr(ml, "_COARSE_ALL_MODES", True)
        full = ml.maxima_many(bridge, train, speeds, st)
        np.testing.assert_allclose(staged.max_displacement_m, full.max_displacement_m, rtol=1e-12)
        np.testing.assert_allclose(
            staged.max_acceleration_m_s2, full.max_acceleration_m_s2, rtol=1e-12
        )
