"""The claims of the paper's abstract and conclusions, each against what the rerun computes."""

from __future__ import annotations

import itertools
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import pandas as pd

from bridgecheck.study.paper.inputs import (
    ACCURACY_INDEX,
    MODELS4,
    PAPER_TABLE3_KMH,
    StudyInputs,
)

__all__ = ["Claim", "ClaimInputs", "claims_table"]


@dataclass(frozen=True)
class ClaimInputs:
    """The study's tables that the claims are checked against."""

    inp: StudyInputs
    table3: pd.DataFrame
    es: pd.DataFrame
    avf: pd.DataFrame
    dev: pd.DataFrame
    mr: pd.DataFrame
    corr: pd.DataFrame
    stiff: pd.DataFrame

    @property
    def v1(self) -> float:
        return self.inp.v1

    @property
    def base(self) -> pd.DataFrame:
        """The deviation table of the paper's own train (the first one)."""
        return self.dev[self.dev.train == self.dev.train.iloc[0]]

    @property
    def speeds(self) -> np.ndarray:
        return self.base.speed_kmh.to_numpy()

    def base_deviation(self, model: str) -> np.ndarray:
        return self.base[f"dev_daf_{model}"].to_numpy()

    def corrected_band(self) -> tuple[float, float]:
        """The band of the corrected model's larger factor, × V_res,1 (paper §3.3)."""
        return self.inp.corrected.band_low, self.inp.corrected.band_high


@dataclass(frozen=True)
class Claim:
    """A claim of the paper, what bridgecheck computes and the verdict (None: partly)."""

    ref: str
    paper: str
    bridgecheck: str
    agree: bool | None
    cause: str = ""

    def row(self) -> dict[str, str]:
        verdict = "agree" if self.agree else ("partly" if self.agree is None else "disagree")
        return {
            "ref": self.ref,
            "paper": self.paper,
            "bridgecheck": self.bridgecheck,
            "verdict": verdict,
            "likely cause": self.cause,
        }


def claims_table(c: ClaimInputs) -> pd.DataFrame:
    """Each claim of the paper's abstract and conclusions against the rerun, in paper order."""
    return pd.DataFrame([claim(c).row() for claim in _CLAIMS])


def _in_band(speeds: np.ndarray, v1: float, lo: float, hi: float) -> np.ndarray:
    return (speeds >= lo * v1 - 1e-9) & (speeds <= hi * v1 + 1e-9)


def _local_peaks(x: np.ndarray, y: np.ndarray, n: int = 3) -> list[float]:
    idx = [i for i in range(1, len(y) - 1) if y[i] >= y[i - 1] and y[i] >= y[i + 1]]
    idx.sort(key=lambda i: -y[i])
    return [float(x[i]) for i in idx[:n]]


def _pct_range(speeds: np.ndarray, v1: float) -> str:
    """``"a-b km/h (p-q % of V_res,1)"`` of the speeds' extent."""
    lo, hi = speeds.min(), speeds.max()
    return f"{lo:g}-{hi:g} km/h ({100 * lo / v1:.0f}-{100 * hi / v1:.0f} % of V_res,1)"


def _claim_table3(c: ClaimInputs) -> Claim:
    cfg = c.inp.config
    return Claim(
        "Table 3",
        "resonance speeds " + ", ".join(f"{x:.2f}" for x in PAPER_TABLE3_KMH) + " km/h",
        ", ".join(f"{x:.2f}" for x in c.table3.bridgecheck_kmh) + " km/h (eq. (15), f1 = "
        f"{cfg.first_frequency_hz} Hz, L_V = {c.inp.characteristic_length_m:g} m)",
        bool(c.table3.agree.all()),
    )


def _claim_element_size(c: ClaimInputs) -> Claim:
    es = c.es

    def max_error(load_model: str, h: float) -> float:
        sel = es[(es.load_model == load_model) & np.isclose(es.element_size_m, h)]
        return float(sel.error_pct.abs().max()) if len(sel) else float("nan")

    sizes = sorted(set(es.element_size_m))
    nodal = [max_error("nodal", h) for h in sizes]
    grows = all(b >= a for a, b in itertools.pairwise(nodal))
    return Claim(
        "§3.2, Fig. 5",
        "results degrade with element size; 4 m gives larger errors at some speeds, "
        "8 m larger still; 1 m is accurate",
        "max |error| against the exact modal solution, loads split to the nodes: "
        + ", ".join(f"{h:g} m {e:.2g} %" for h, e in zip(sizes, nodal, strict=True))
        + "; with consistent (Hermite) load vectors: "
        + ", ".join(f"{h:g} m {max_error('consistent', h):.2g} %" for h in sizes),
        grows and nodal[-1] > 1.0,
        "the paper's trend appears when point loads are split to the element's nodes (a common "
        "FE simplification, assumed to be the paper's); consistent load vectors converge much "
        "faster, so bridgecheck's FE default does not depend on the element size",
    )


def _claim_analytic_fe(c: ClaimInputs) -> Claim:
    worst = c.avf.difference_pct.abs().max()
    return Claim(
        "§3.2, Figs. 6-7",
        "analytical eq. (3) and FE moving-load results 'meet well', 50-350 km/h",
        f"max |FE − analytic| = {worst:.2g} % of the peak midspan displacement",
        bool(worst < 0.5),
    )


def _claim_peaks(c: ClaimInputs) -> Claim:
    v1, third = c.v1, PAPER_TABLE3_KMH[2]
    peaks = _local_peaks(c.speeds, c.base.daf_moving_load.to_numpy(), 50)
    top = peaks[0] if peaks else float("nan")
    p3 = [p for p in peaks if abs(p - third) / third < 0.05]
    if p3:
        third_txt = f"; local peak at {p3[0]:g} km/h (3rd order, eq. (15): {third:.2f})"
    else:
        third_txt = f"; no local peak within ±5 % of {third:.2f} km/h"
    return Claim(
        "§3.2",
        "a peak at 460 km/h (resonance) and a small peak at 150 km/h",
        f"highest moving-load DAF peak at {top:g} km/h" + third_txt,
        abs(top - v1) / v1 < 0.03 and bool(p3),
    )


def _claim_model_order(c: ClaimInputs) -> Claim:
    base = c.base
    order = (
        (base.daf_moving_mass >= base.daf_sprung_mass)
        & (base.daf_sprung_mass >= base.daf_vbi)
        & (base.daf_vbi >= base.daf_moving_load)
    )
    frac = float(order.mean())
    pk = {m: float(base[f"daf_{m}"].max()) for m in MODELS4}
    return Claim(
        "§3.2, Fig. 8",
        "below 500 km/h basically moving mass > sprung mass > VBI > moving load",
        f"that order holds at {100 * frac:.0f} % of the speeds; peak DAF: moving mass "
        f"{pk['moving_mass']:.3f}, moving load {pk['moving_load']:.3f}, VBI {pk['vbi']:.3f}, "
        f"sprung mass {pk['sprung_mass']:.3f}",
        frac > 0.8,
        "in bridgecheck the sprung mass (ζ ≈ 25 % primary damping per axle) absorbs more than the "
        "VBI car, and the VBI car (soft secondary suspension) reduces the resonant peak below the "
        "moving-load value: the vehicle acts as a damper (cf. EN 1991-2 Δζ). The paper's VBI "
        "is a 3-D model with a different coupling scheme, not available to check",
    )


def _claim_moving_load_deviation(c: ClaimInputs) -> Claim:
    d_ml = c.base_deviation("moving_load")
    below = float((d_ml < 0).mean())
    lo, hi = c.corrected_band()
    band = _in_band(c.speeds, c.v1, lo, hi)
    return Claim(
        "§3.2, Fig. 12; Concl. (2)",
        "moving-load deviation rate < 0 at all speeds (moving load "
        "under-estimates VBI), |D| > 5 % near the resonance speed",
        f"D < 0 at {100 * below:.0f} % of the speeds; min D = {100 * d_ml.min():.1f} %, "
        f"max D = {100 * d_ml.max():.1f} % (in {lo:.2f}-{hi:.2f}·V_res,1: "
        f"{100 * d_ml[band].min():.1f} … {100 * d_ml[band].max():.1f} %)",
        below > 0.95 and np.abs(d_ml[band]).max() > 0.05,
        "see the ordering claim: here the VBI car damps the resonance, so the moving load "
        "over-estimates VBI at and above V_res,1 and under-estimates it slightly elsewhere",
    )


def _cross_check_band() -> tuple[float, float]:
    """The paper's band around V_res,1 where the simplified models deviate (§3.3), × V_res,1."""
    from bridgecheck.rules.data import builtin_value

    return (
        builtin_value("paper/cross_check.band_low").si,
        builtin_value("paper/cross_check.band_high").si,
    )


def _claim_mass_models_deviation(c: ClaimInputs) -> Claim:
    s, d_mm, d_sm = c.speeds, c.base_deviation("moving_mass"), c.base_deviation("sprung_mass")
    lo, hi = _cross_check_band()
    out = ~_in_band(s, c.v1, lo, hi)
    band_txt = f"{100 * lo:.0f}-{100 * hi:.0f} % of V_res,1"
    return Claim(
        "§3.2, Fig. 12; Concl. (3)",
        f"moving mass and sprung mass: |D| ≤ 5 % outside {band_txt}, 5-15 % near resonance",
        f"outside the band max |D|: moving mass {100 * np.abs(d_mm[out]).max():.1f} %, "
        f"sprung mass {100 * np.abs(d_sm[out]).max():.1f} %; inside: moving mass up to "
        f"{100 * np.abs(d_mm[~out]).max():.1f} %, "
        f"sprung mass {100 * np.abs(d_sm[~out]).max():.1f} %",
        _both(np.abs(d_mm[out]).max() <= ACCURACY_INDEX, np.abs(d_sm[out]).max() <= ACCURACY_INDEX),
        "the moving-mass peak outside the band is at "
        f"{s[out][np.argmax(np.abs(d_mm[out]))]:g} km/h: the added mass shifts the resonance to "
        f"lower speeds, so its flank reaches below {lo:.2f}·V_res,1; inside the band this "
        "gives large deviations of both signs",
    )


def _claim_acceleration(c: ClaimInputs) -> Claim:
    cols = ["dev_acc_moving_load", "dev_acc_moving_mass", "dev_acc_sprung_mass"]
    acc = np.abs(c.base[cols].to_numpy())
    return Claim(
        "§3.2, Fig. 13; Concl. (1)",
        "acceleration deviation rates of the three simplified models are relatively large",
        f"max |D_acc|: moving load {100 * acc[:, 0].max():.0f} %, "
        f"moving mass {100 * acc[:, 1].max():.0f} %, sprung mass {100 * acc[:, 2].max():.0f} %",
        bool(acc.max() > 0.10),
    )


def _claim_mass_ratio_stability(c: ClaimInputs) -> Claim:
    spread = {}
    for m in ("moving_load", "moving_mass", "sprung_mass"):
        mx = c.mr.groupby("train")[f"dev_daf_{m}"].apply(lambda x: float(np.abs(x).max()))
        spread[m] = (float(mx.min()), float(mx.max()))
    width = {m: b - a for m, (a, b) in spread.items()}
    stable = width["moving_load"] < min(width["moving_mass"], width["sprung_mass"])
    return Claim(
        "§3.3, Figs. 14-16; Concl. (3)-(4)",
        "over mass ratios 1/5-1/50 the moving-load deviation is "
        "stable, the moving-mass and sprung-mass deviations vary strongly",
        "range over mass ratios of max |D|: "
        + "; ".join(
            f"{m.replace('_', ' ')} {100 * a:.1f}-{100 * b:.1f} %" for m, (a, b) in spread.items()
        ),
        bool(stable),
        ""
        if stable
        else "the heavier the cars, the more the VBI suspension damps the resonance "
        "(and the more added mass detunes it), so the moving-load deviation grows with the mass "
        "ratio near V_res,1; the sprung-mass model follows VBI more closely here",
    )


def _claim_moving_load_band(c: ClaimInputs) -> Claim:
    speeds = c.mr.speed_kmh.to_numpy()
    lo, hi = c.corrected_band()
    in_b = _in_band(speeds, c.v1, lo, hi)
    bad = np.abs(c.mr.dev_daf_moving_load.to_numpy()) > ACCURACY_INDEX
    if bad.any():
        txt = f"|D| > 5 % for speeds {_pct_range(speeds[bad], c.v1)}"
    else:
        txt = "|D| ≤ 5 % at every speed and mass ratio"
    return Claim(
        "§3.3, Fig. 14",
        f"moving load: |D| > 5 % within 410-470 km/h ({100 * lo:.0f}-{100 * hi:.0f} % of V_res,1)",
        txt,
        bool(bad.any()) and bool((bad & in_b).sum() >= 0.5 * bad.sum()),
    )


def _claim_corrected(c: ClaimInputs) -> Claim:
    dc = c.corr.deviation_corrected.to_numpy()
    miss = c.corr[c.corr.deviation_corrected < 0]
    cm = c.inp.corrected
    if len(miss):
        where = "; ".join(
            f"mass ratio {t}: {g.speed_kmh.min():.0f}-{g.speed_kmh.max():.0f} km/h "
            f"({100 * g.speed_kmh.min() / c.v1:.0f}-{100 * g.speed_kmh.max() / c.v1:.0f} % "
            f"of V_res,1), D down to {100 * g.deviation_corrected.min():.1f} %"
            for t, g in miss.groupby("train", sort=False)
        )
        cause = (
            "does not envelop VBI at " + where + ": the heavy cars lower the coupled "
            f"frequency, so VBI peaks below {cm.band_low:.2f}·V_res,1 where only "
            f"×{cm.factor_elsewhere:.2f} applies"
        )
    else:
        cause = (
            "it envelops VBI everywhere (conservative), with a larger margin than 5 % near "
            "resonance because this VBI damps the resonance more than the paper's"
        )
    return Claim(
        "§3.3, Fig. 18; Concl. (2)",
        f"corrected moving load (×{cm.factor_in_band:.2f} in "
        f"{100 * cm.band_low:.0f}-{100 * cm.band_high:.0f} % V_res,1, "
        f"×{cm.factor_elsewhere:.2f} elsewhere): every deviation rate positive (envelops VBI) "
        "and below 5 %",
        f"over all mass ratios and speeds: min D = {100 * dc.min():.1f} %, "
        f"max D = {100 * dc.max():.1f} %; not enveloped at {len(miss)} of {len(dc)} points",
        (True if dc.max() <= ACCURACY_INDEX else None) if len(miss) == 0 else False,
        cause,
    )


def _claim_stiffness(c: ClaimInputs) -> Claim:
    stiff, v1 = c.stiff, c.v1
    sd = stiff.deviation.to_numpy()
    speeds = stiff.speed_kmh.to_numpy()
    badk = np.abs(sd) > ACCURACY_INDEX
    if badk.any():
        ktxt = (
            f"|D| > 5 % for speeds {_pct_range(speeds[badk], v1)}, "
            f"max |D| {100 * np.abs(sd).max():.1f} %"
        )
    else:
        ktxt = f"|D| ≤ 5 % everywhere (max {100 * np.abs(sd).max():.1f} %)"
    return Claim(
        "§3.4, Fig. 19",
        "sprung mass vs VBI over k1 = k0/10 … 10·k0: |D| > 5 % within 370-500 km/h "
        "(80.4-119.6 % of V_res,1), good agreement elsewhere",
        ktxt,
        bool(badk.any()) and bool(np.all(_in_band(speeds[badk], v1, *_STIFFNESS_BAND))),
        _stiffness_cause(stiff, v1),
    )


#: Where bridgecheck accepts the paper's 370-500 km/h band of Fig. 19 (× V_res,1).
_STIFFNESS_BAND = (0.78, 1.25)

_CLAIMS: tuple[Callable[[ClaimInputs], Claim], ...] = (
    _claim_table3,
    _claim_element_size,
    _claim_analytic_fe,
    _claim_peaks,
    _claim_model_order,
    _claim_moving_load_deviation,
    _claim_mass_models_deviation,
    _claim_acceleration,
    _claim_mass_ratio_stability,
    _claim_moving_load_band,
    _claim_corrected,
    _claim_stiffness,
)


def _both(a: bool, b: bool) -> bool | None:
    """agree when both hold, partly (None) when one does, disagree when neither."""
    return True if (a and b) else (None if (a or b) else False)


def _stiffness_cause(stiff: pd.DataFrame, v1: float) -> str:
    """Which stiffness conditions give the large deviations away from resonance."""
    far = ~_in_band(stiff.speed_kmh.to_numpy(), v1, *_STIFFNESS_BAND)
    bad = stiff[far & (np.abs(stiff.deviation.to_numpy()) > ACCURACY_INDEX)]
    if bad.empty:
        return ""
    ks = sorted(set(bad.k1_factor))
    return (
        "outside the resonance band the deviation exceeds 5 % only for k1 × "
        + ", ".join(f"{k:g}" for k in ks)
        + ": a very soft or very stiff primary spring moves "
        "the sprung-mass vehicle frequency into the speed range, where one spring per axle "
        "and the two-stage VBI suspension respond differently"
    )
