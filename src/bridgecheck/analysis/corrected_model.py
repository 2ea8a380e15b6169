"""The corrected moving-load model (the seed paper's proposal, §3.3 Figure 18 and Conclusions (2)).

The moving-load dynamic coefficient is multiplied by ``factor_in_band`` for speeds in
``[band_low, band_high] × V_res,1`` (both ends inclusive) and by ``factor_elsewhere`` at every
other speed, with ``V_res,1 = f1·L_V`` (paper eq. (15), i = 1; L_V the train's characteristic
length). The paper proposes 1.10 in 0.90–1.05 × V_res,1 and 1.05 elsewhere. The load effects
derived from the dynamic coefficient (the maximum midspan displacement) are multiplied by the
same factor; the static displacement is not, and the deck acceleration is not corrected (the
paper corrects the dynamic coefficient only and warns, Conclusions (1), that simplified models do
not reproduce acceleration).

The numbers come from ``standards/paper/corrected_model.toml`` (group ``[corrected_model]``, read
through :data:`DATA_KEYS`; a bare ``CorrectedModel()`` takes the built-in values); a project may
override each in ``[corrected_model]``; :attr:`CorrectedModel.sources` says where every value came
from.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import pandas as pd
from numpy.typing import ArrayLike, NDArray

from bridgecheck.analysis.resonance import resonance_speed_kmh
from bridgecheck.analysis.span_columns import corrected_columns
from bridgecheck.errors import InputError
from bridgecheck.model.train import Train
from bridgecheck.rules.data import StandardsData, StandardValue, builtin_value, weakest

DATA_KEYS = {
    "factor_in_band": "paper/corrected_model.factor_in_band",
    "factor_elsewhere": "paper/corrected_model.factor_elsewhere",
    "band_low": "paper/corrected_model.band_low",
    "band_high": "paper/corrected_model.band_high",
}
#: Relative tolerance on the band edges, so that 0.90·V_res,1 computed in floating point is "in".
EDGE_RTOL = 1e-9


def builtin_setting(name: str) -> float:
    """The built-in (standards/) value of one setting, e.g. ``builtin_setting("band_low")``."""
    return float(builtin_value(DATA_KEYS[name]).si)


def _default(name: str) -> Any:
    return field(default_factory=lambda: builtin_setting(name))


@dataclass(frozen=True)
class CorrectedModel:
    """Factors and band of the corrected moving-load model, with provenance (defaults: the
    built-in standards values, see :func:`builtin_setting`)."""

    factor_in_band: float = _default("factor_in_band")
    factor_elsewhere: float = _default("factor_elsewhere")
    band_low: float = _default("band_low")
    band_high: float = _default("band_high")
    sources: Mapping[str, str] = field(default_factory=dict)
    confidence: str = "H"

    def __post_init__(self) -> None:
        for name in ("factor_in_band", "factor_elsewhere"):
            val = getattr(self, name)
            if not (isinstance(val, (int, float)) and 1.0 <= val <= 2.0):
                raise InputError(f"corrected_model.{name}", val, "a number in [1, 2]")
        if not 0.0 < self.band_low < self.band_high:
            raise InputError(
                "corrected_model.band_high",
                self.band_high,
                f"greater than band_low = {self.band_low}",
            )

    @classmethod
    def from_data(
        cls,
        data: StandardsData,
        overrides: Mapping[str, Any] | None = None,
        override_label: str = "project [corrected_model]",
    ) -> CorrectedModel:
        """Values from the standards data, replaced by ``overrides`` where given."""
        ov = dict(overrides or {})
        vals: dict[str, float] = {}
        sources: dict[str, str] = {}
        confs: list[str] = []
        for name, key in DATA_KEYS.items():
            if name in ov:
                vals[name] = float(ov[name])
                sources[name] = override_label + (f" ({ov['source']})" if ov.get("source") else "")
            else:
                sv: StandardValue = data.get(key)
                vals[name] = float(sv.si)
                sources[name] = f"{sv.source} [{key}, {sv.confidence}]"
                confs.append(sv.confidence)
        return cls(**vals, sources=sources, confidence=weakest(confs))

    def band_kmh(self, v_res1_kmh: float) -> tuple[float, float]:
        return self.band_low * v_res1_kmh, self.band_high * v_res1_kmh

    def factors(self, speeds_kmh: ArrayLike, v_res1_kmh: float | None) -> NDArray[np.float64]:
        """The factor at each speed. Without V_res,1 (train without a characteristic length) the
        larger factor applies everywhere (conservative)."""
        s = np.asarray(speeds_kmh, dtype=float)
        if v_res1_kmh is None:
            return np.full(s.shape, max(self.factor_in_band, self.factor_elsewhere))
        return np.where(self.in_band(s, v_res1_kmh), self.factor_in_band, self.factor_elsewhere)

    def in_band(self, speeds_kmh: ArrayLike, v_res1_kmh: float | None) -> NDArray[np.bool_]:
        """True where band_low·V_res,1 ≤ speed ≤ band_high·V_res,1 (edges inclusive)."""
        s = np.asarray(speeds_kmh, dtype=float)
        if v_res1_kmh is None:
            return np.zeros(s.shape, dtype=bool)
        lo, hi = self.band_kmh(v_res1_kmh)
        tol = EDGE_RTOL * v_res1_kmh
        return (s >= lo - tol) & (s <= hi + tol)

    def as_dict(self) -> dict[str, Any]:
        return {
            "factor_in_band": self.factor_in_band,
            "factor_elsewhere": self.factor_elsewhere,
            "band_low": self.band_low,
            "band_high": self.band_high,
            "sources": dict(self.sources),
            "confidence": self.confidence,
        }


def first_resonance_kmh(train: Train, first_frequency_hz: float) -> float | None:
    """V_res,1 = f1·L_V [km/h] (paper eq. (15), i = 1), None without L_V."""
    if train.characteristic_length_m is None:
        return None
    return resonance_speed_kmh(first_frequency_hz, train.characteristic_length_m, 1)


def apply(
    sweep_df: pd.DataFrame,
    model: CorrectedModel,
    v_res1_kmh: float | None,
    other_resonances_kmh: Sequence[float] = (),
) -> pd.DataFrame:
    """Corrected rows from moving-load rows of one train.

    Output columns: the input columns with ``model = "corrected_moving_load"``, ``daf`` and
    ``max_displacement_mm`` multiplied by the factor, plus ``daf_raw``, ``correction_factor``,
    ``v_res1_kmh`` and ``in_band``. Accelerations are copied unchanged. On a bridge of several
    spans the per-span and per-pier dynamic columns (DAFs, maximum displacements and moments,
    :func:`bridgecheck.analysis.span_columns.corrected_columns`) are multiplied by the same
    factor, their static values are not.

    ``other_resonances_kmh``: the first resonance speeds f_n·L_V of the other significant modes
    of a bridge of several spans (:mod:`bridgecheck.analysis.significant_modes`); a speed in the
    band of any of them takes ``factor_in_band`` too (one span: none, the paper's model).
    """
    if len(sweep_df) == 0:
        raise InputError("sweep", "(empty)", "moving-load rows to correct")
    bad = set(sweep_df["model"].unique()) - {"moving_load"}
    if bad:
        raise InputError(
            "sweep.model",
            sorted(bad)[0],
            "moving_load rows only (the correction applies to the moving-load model)",
        )
    out = sweep_df.copy()
    speeds = out["speed_kmh"].to_numpy(dtype=float)
    band = model.in_band(speeds, v_res1_kmh)
    for vr in other_resonances_kmh:
        band = band | model.in_band(speeds, float(vr))
    f = model.factors(speeds, v_res1_kmh)
    if v_res1_kmh is not None:
        f = np.where(band, model.factor_in_band, model.factor_elsewhere)
    out["daf_raw"] = out["daf"].to_numpy(dtype=float)
    out["correction_factor"] = f
    out["daf"] = out["daf_raw"] * f
    out["max_displacement_mm"] = out["max_displacement_mm"].to_numpy(dtype=float) * f
    for col in corrected_columns(list(out.columns)):
        out[col] = out[col].to_numpy(dtype=float) * f
    out["model"] = "corrected_moving_load"
    out["v_res1_kmh"] = np.nan if v_res1_kmh is None else v_res1_kmh
    out["in_band"] = band
    return out
