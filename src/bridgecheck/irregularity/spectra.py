"""Vertical track irregularity spectra: one-sided PSD ``S(Ω)`` in m²/(rad/m).

Convention (fixed): ``Ω = 2π/λ`` is the angular wavenumber [rad/m], ``S`` is one-sided and
``σ² = ∫ S(Ω) dΩ`` over the wavenumbers of the wavelength band ``[λ_min, λ_max]``. Public codes
disagree by factors of 2, 2π and 4 when they turn a PSD into amplitudes; the worked σ of every
preset in ``tests/irregularity/test_spectra.py`` (e.g. German low over 1–120 m: 2.570 mm) is the
guard.

Each preset is read from ``standards/irregularity/`` in the units its source gives and converted
here, explicitly:

- ``german-low``, ``german-high`` [Guo2012]: ``S = A_v Ω_c² / ((Ω² + Ω_r²)(Ω² + Ω_c²))`` with
  A_v in m·rad and Ω in rad/m — already m²/(rad/m), factor 1;
- ``fra-1`` … ``fra-6`` [Berawi2013]: ``S = k A_v Ω_c² / (Ω² (Ω² + Ω_c²))`` in cm²/(rad/m), A_v
  in cm²·rad/m: factor 1e-4 (cm² → m²);
- ``china-ballastless`` [TBT3352]: ``S(n) = A_i / n^k_i`` in mm²/(1/m) with n = Ω/2π in 1/m:
  ``S(Ω) = S(n = Ω/2π) · 1e-6 / (2π)`` (mm² → m², and dn = dΩ/2π).

σ over a band is the closed-form integral of each form (partial fractions for the German and FRA
forms, power laws segment by segment); the tests check it against numerical quadrature.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from bridgecheck.errors import InputError, StandardDataError
from bridgecheck.irregularity.data import IrregularityDocument, load_named
from bridgecheck.rules.data import weakest

__all__ = ["SPECTRUM_DOCUMENTS", "Spectrum", "check_band", "preset_names"]

Array = NDArray[np.float64]

#: The documents holding spectra, with the groups of each that are shared (not presets).
SPECTRUM_DOCUMENTS: Mapping[str, tuple[str, ...]] = {
    "irregularity-german": ("form", "band"),
    "irregularity-fra": ("form", "band"),
    "irregularity-china": (),
}

#: Relative slack on a band end (a band given as [1, 120] m stays inside [1, 120] m after the
#: round trip through wavenumbers).
_BAND_SLACK = 1e-9


@dataclass(frozen=True)
class Spectrum:
    """A one-sided vertical profile PSD (module docstring for the convention and units).

    Attributes:
        name: preset name (``german-low``, ``fra-6``, ...).
        title: one line for reports.
        form: ``"german"``, ``"fra"`` or ``"power-law"``.
        band_m: (λ_min, λ_max), the wavelength range where the spectrum is defined [m].
        parameters: the form's constants in SI (see :meth:`psd`).
        native: the source's form and constants in its own units (for reports).
        source: source keys of the values.
        confidence: the weakest confidence tag of the values used.
        data_keys: the data keys read (``irregularity-german/german-low.A_v``, ...).
    """

    name: str
    title: str
    form: str
    band_m: tuple[float, float]
    parameters: Mapping[str, Any] = field(hash=False)
    native: str
    source: str
    confidence: str
    data_keys: tuple[str, ...] = ()

    # ------------------------------------------------------------------ construction
    @classmethod
    def preset(cls, name: str, *, field_name: str = "spectrum") -> Spectrum:
        """The built-in spectrum ``name`` (:func:`preset_names`); ``field_name`` names the input
        in the error of an unknown name."""
        names = preset_names()
        if not isinstance(name, str) or name not in names:
            raise InputError(field_name, name, "one of " + ", ".join(names))
        for doc_id, shared in SPECTRUM_DOCUMENTS.items():
            doc = load_named(doc_id)
            if name in doc.groups and name not in shared:
                return _BUILDERS[doc_id](doc, name)
        raise AssertionError(name)  # pragma: no cover - preset_names comes from the same files

    # ------------------------------------------------------------------ values
    @property
    def omega_band_rad_m(self) -> tuple[float, float]:
        """The defined range in angular wavenumber (2π/λ_max, 2π/λ_min) [rad/m]."""
        return 2 * math.pi / self.band_m[1], 2 * math.pi / self.band_m[0]

    def psd(self, omega_rad_m: ArrayLike) -> Array:
        """One-sided ``S(Ω)`` [m²/(rad/m)] at ``Ω`` [rad/m]; NaN outside the defined range."""
        om = np.asarray(omega_rad_m, dtype=float)
        lo, hi = self.omega_band_rad_m
        inside = (om >= lo * (1 - _BAND_SLACK)) & (om <= hi * (1 + _BAND_SLACK))
        out = np.full(om.shape, np.nan)
        out[inside] = _PSD[self.form](self.parameters, om[inside])
        return out

    def variance_m2(self, wavelengths_m: Sequence[float] = (1.0, 120.0)) -> float:
        """``σ² = ∫ S dΩ`` over the band [m²] (closed form)."""
        lam = check_band(self, wavelengths_m)
        a, b = 2 * math.pi / lam[1], 2 * math.pi / lam[0]
        return float(_INTEGRAL[self.form](self.parameters, a, b))

    def rms_m(self, wavelengths_m: Sequence[float] = (1.0, 120.0)) -> float:
        """σ of the profile over the wavelength band [m] (``√∫S dΩ``)."""
        return math.sqrt(self.variance_m2(wavelengths_m))

    def describe(self) -> str:
        lo, hi = self.band_m
        return f"{self.name}: {self.title} (defined {lo:g}–{hi:g} m; {self.source})"


def check_band(
    spectrum: Spectrum, wavelengths_m: Sequence[float], field_name: str = "wavelengths_m"
) -> tuple[float, float]:
    """``(λ_min, λ_max)`` validated: two finite numbers, λ_min < λ_max, inside the spectrum's
    defined range; InputError naming ``field_name`` otherwise."""
    try:
        lam = tuple(float(x) for x in wavelengths_m)
    except (TypeError, ValueError):
        raise InputError(field_name, wavelengths_m, "two wavelengths [min, max] in m") from None
    if len(lam) != 2 or not all(math.isfinite(x) and x > 0 for x in lam) or lam[0] >= lam[1]:
        raise InputError(
            field_name, list(wavelengths_m), "two wavelengths [min, max] in m, min < max"
        )
    lo, hi = spectrum.band_m
    if lam[0] < lo * (1 - _BAND_SLACK) or lam[1] > hi * (1 + _BAND_SLACK):
        raise InputError(
            field_name,
            list(lam),
            f"a band inside {lo:g}–{hi:g} m, where {spectrum.name} is defined",
        )
    return lam[0], lam[1]


def preset_names() -> tuple[str, ...]:
    """Every built-in spectrum, in file order."""
    out: list[str] = []
    for doc_id, shared in SPECTRUM_DOCUMENTS.items():
        out += [g for g in load_named(doc_id).groups if g not in shared]
    return tuple(out)


# ---------------------------------------------------------------------------- the forms
def _german_psd(p: Mapping[str, Any], om: Array) -> Array:
    """``A_v Ω_c² / ((Ω² + Ω_r²)(Ω² + Ω_c²))`` [Guo2012]."""
    oc2, or2 = p["omega_c"] ** 2, p["omega_r"] ** 2
    return np.asarray(p["A_v"] * oc2 / ((om * om + or2) * (om * om + oc2)))


def _german_integral(p: Mapping[str, Any], a: float, b: float) -> float:
    """Partial fractions:
    Ω_c²/((Ω²+Ω_r²)(Ω²+Ω_c²)) = Ω_c²/(Ω_c²−Ω_r²)·(1/(Ω²+Ω_r²) − 1/(Ω²+Ω_c²))."""
    oc, orr = p["omega_c"], p["omega_r"]

    def arc(w: float) -> float:
        return (math.atan(b / w) - math.atan(a / w)) / w

    return float(p["A_v"] * oc * oc / (oc * oc - orr * orr) * (arc(orr) - arc(oc)))


def _fra_psd(p: Mapping[str, Any], om: Array) -> Array:
    """``k A_v Ω_c² / (Ω² (Ω² + Ω_c²))`` [Berawi2013], ``scale = k A_v`` in m²·rad/m."""
    oc2 = p["omega_c"] ** 2
    return np.asarray(p["scale"] * oc2 / (om * om * (om * om + oc2)))


def _fra_integral(p: Mapping[str, Any], a: float, b: float) -> float:
    """Ω_c²/(Ω²(Ω²+Ω_c²)) = 1/Ω² − 1/(Ω²+Ω_c²)."""
    oc = p["omega_c"]
    return float(p["scale"] * ((1 / a - 1 / b) - (math.atan(b / oc) - math.atan(a / oc)) / oc))


def _power_law_psd(p: Mapping[str, Any], om: Array) -> Array:
    """``S(Ω) = S_n(Ω/2π)/(2π)``, ``S_n = A_i n^−k_i`` [m²/(1/m)] on segment i."""
    n = om / (2 * math.pi)
    breaks = np.asarray(p["n_breaks"])
    seg = np.clip(np.searchsorted(breaks, n, side="right") - 1, 0, breaks.size - 2)
    A, k = np.asarray(p["A"]), np.asarray(p["k"])
    return np.asarray(A[seg] * n ** (-k[seg]) / (2 * math.pi))


def _power_law_integral(p: Mapping[str, Any], a: float, b: float) -> float:
    """``∫ S dΩ = ∫ S_n dn``, each segment in closed form ``A (n₂^{1−k} − n₁^{1−k})/(1−k)``."""
    na, nb = a / (2 * math.pi), b / (2 * math.pi)
    breaks, A, k = p["n_breaks"], p["A"], p["k"]
    total = 0.0
    for i in range(len(A)):
        n1, n2 = max(na, breaks[i]), min(nb, breaks[i + 1])
        if n2 <= n1:
            continue
        if abs(k[i] - 1.0) < 1e-12:
            total += A[i] * math.log(n2 / n1)
        else:
            total += A[i] * (n2 ** (1 - k[i]) - n1 ** (1 - k[i])) / (1 - k[i])
    return total


_PSD: Mapping[str, Callable[[Mapping[str, Any], Array], Array]] = {
    "german": _german_psd,
    "fra": _fra_psd,
    "power-law": _power_law_psd,
}
_INTEGRAL: Mapping[str, Callable[[Mapping[str, Any], float, float], float]] = {
    "german": _german_integral,
    "fra": _fra_integral,
    "power-law": _power_law_integral,
}


# ------------------------------------------------------------------------- from the data
def _provenance(doc: IrregularityDocument, refs: Sequence[tuple[str, str]]) -> dict[str, Any]:
    vals = [doc.value(g, n) for g, n in refs]
    sources = sorted({v.source for v in vals})
    return {
        "source": "; ".join(sources),
        "confidence": weakest(v.confidence for v in vals),
        "data_keys": tuple(v.key for v in vals),
    }


def _german(doc: IrregularityDocument, name: str) -> Spectrum:
    A_v = doc.number(name, "A_v", "m*rad")  # m·rad: S is then in m²/(rad/m), factor 1
    oc = doc.number("form", "omega_c", "rad/m")
    orr = doc.number("form", "omega_r", "rad/m")
    band = (doc.number("band", "lambda_min", "m"), doc.number("band", "lambda_max", "m"))
    refs = [(name, "A_v"), ("form", "omega_c"), ("form", "omega_r")]
    refs += [("band", "lambda_min"), ("band", "lambda_max")]
    return Spectrum(
        name=name,
        title=doc.group_titles[name],
        form="german",
        band_m=band,
        parameters={"A_v": A_v, "omega_c": oc, "omega_r": orr},
        native=(
            f"S(Ω) = A_v Ω_c²/((Ω²+Ω_r²)(Ω²+Ω_c²)) m²/(rad/m); A_v = {A_v:g} m·rad, "
            f"Ω_c = {oc:g} rad/m, Ω_r = {orr:g} rad/m"
        ),
        **_provenance(doc, refs),
    )


def _fra(doc: IrregularityDocument, name: str) -> Spectrum:
    A_cm2 = doc.number(name, "A_v", "cm2*rad/m")
    k = doc.number("form", "k", "-")
    oc = doc.number("form", "omega_c", "rad/m")
    band = (doc.number("band", "lambda_min", "m"), doc.number("band", "lambda_max", "m"))
    refs = [(name, "A_v"), ("form", "k"), ("form", "omega_c")]
    refs += [("band", "lambda_min"), ("band", "lambda_max")]
    return Spectrum(
        name=name,
        title=doc.group_titles[name],
        form="fra",
        band_m=band,
        parameters={"scale": k * A_cm2 * 1e-4, "omega_c": oc},  # cm² → m²
        native=(
            f"S(Ω) = k A_v Ω_c²/(Ω²(Ω²+Ω_c²)) cm²/(rad/m); k = {k:g}, A_v = {A_cm2:g} cm²·rad/m, "
            f"Ω_c = {oc:g} rad/m"
        ),
        **_provenance(doc, refs),
    )


def _power_law(doc: IrregularityDocument, name: str) -> Spectrum:
    breaks = doc.numbers(name, "n_breaks", "1/m")
    A_mm2 = doc.numbers(name, "A", "mm2/(1/m)")
    k = doc.numbers(name, "k", "-")
    if len(A_mm2) != len(k) or len(breaks) != len(k) + 1 or list(breaks) != sorted(breaks):
        raise StandardDataError(
            f"{doc.path}: [{name}] needs increasing n_breaks, one more than A and k"
        )
    return Spectrum(
        name=name,
        title=doc.group_titles[name],
        form="power-law",
        band_m=(1.0 / breaks[-1], 1.0 / breaks[0]),
        parameters={"n_breaks": breaks, "A": tuple(a * 1e-6 for a in A_mm2), "k": k},  # mm² → m²
        native=(
            "S(n) = A_i/n^k_i mm²/(1/m), n in 1/m; segments "
            + ", ".join(
                f"[{breaks[i]:g}, {breaks[i + 1]:g}]: A = {A_mm2[i]:g}, k = {k[i]:g}"
                for i in range(len(k))
            )
        ),
        **_provenance(doc, [(name, "n_breaks"), (name, "A"), (name, "k")]),
    )


_BUILDERS: Mapping[str, Callable[[IrregularityDocument, str], Spectrum]] = {
    "irregularity-german": _german,
    "irregularity-fra": _fra,
    "irregularity-china": _power_law,
}
