"""Rail elevation profiles: measured or designed points, sines and harmonic series.

Conventions (those of :mod:`bridgecheck.solvers.track`): elevation ``r(x)`` positive upward
[m], ``x`` along the track with x = 0 at the bridge's entry support. ``evaluate(x)`` returns
``(r, r′, r″)``; a wheelset rigidly on the rail feels ``m_w v² r″``, so r″ must be right:

- :class:`Profile` (points, e.g. :meth:`Profile.from_csv`): a C² not-a-knot cubic spline through
  the points — r″ is continuous and piecewise linear, with the spline's O(h²) error. Never linear
  interpolation (r″ = 0 between points and infinite at them) and never pchip (its r″ jumps at
  every point and is forced flat at every crest and trough).
- :class:`HarmonicProfile` (:meth:`Profile.sine`, :func:`bridgecheck.irregularity.sample`):
  ``r = Σ a_k cos(Ω_k x + φ_k)`` with r′ and r″ from the series. For speed the solvers get a
  tabulation: r, r′, r″ of the series, exact, at nodes ``h ≤ λ_min/32`` apart, joined by the
  quintic Hermite polynomial that matches all three at both ends (C², error of r″ below
  ``(Ω h)⁴/1000`` of its amplitude ≈ 1.5e-6 at the shortest wave, 3e-7 measured in
  ``tests/irregularity/test_profile.py``). :meth:`HarmonicProfile.evaluate_exact` sums the
  series itself.

Every profile is defined on ``[x_min_m, x_max_m]``; ``evaluate`` outside it is refused (the
solvers check that the wheels' path is covered before they start). ``shortest_wavelength_m``
lets the solvers' automatic time step resolve the rail excitation ``v/λ_min``.
"""

from __future__ import annotations

import csv
import io
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, cast

import numpy as np
from numpy.typing import ArrayLike, NDArray

from bridgecheck.errors import InputError
from bridgecheck.irregularity.piecewise import PiecewisePolynomial, quintic_table, spline_table
from bridgecheck.solvers.track import RailProfile

__all__ = [
    "MAX_ELEVATION_M",
    "HarmonicProfile",
    "HarmonicSeries",
    "Profile",
    "as_rail_profile",
]

Array = NDArray[np.float64]
Triple = tuple[Array, Array, Array]

#: Largest |elevation| accepted [m]: an irregularity is millimetres; 0.1 m is a unit slip.
MAX_ELEVATION_M = 0.1
#: Nodes per shortest wavelength of a harmonic profile's tabulation (at least).
NODES_PER_WAVELENGTH = 32
#: Series with at most this many terms are summed directly by ``evaluate`` (no tabulation).
DIRECT_TERMS = 4
#: Points of a term-by-term series evaluation handled at once (bounds the temporaries).
_CHUNK = 1 << 18


# ------------------------------------------------------------------------- the points
def _check_points(field_name: str, x_m: ArrayLike, elevation_m: ArrayLike) -> tuple[Array, Array]:
    """x strictly increasing and finite, elevations finite and within ±MAX_ELEVATION_M."""
    try:
        x = np.array(x_m, dtype=float).ravel()
        r = np.array(elevation_m, dtype=float).ravel()
    except (TypeError, ValueError):
        raise InputError(f"{field_name}.x_m", "(not numbers)", "arrays of numbers") from None
    if x.size != r.size:
        raise InputError(
            f"{field_name}.elevation_m", f"{r.size} values", f"one per x ({x.size} points)"
        )
    if x.size < 4:
        raise InputError(f"{field_name}.x_m", f"{x.size} points", "at least 4 points")
    for name, arr in (("x_m", x), ("elevation_m", r)):
        bad = ~np.isfinite(arr)
        if bad.any():
            j = int(np.argmax(bad))
            raise InputError(f"{field_name}.{name}[{j}]", float(arr[j]), "a finite number")
    step = np.diff(x)
    if np.any(step <= 0):
        j = int(np.argmax(step <= 0)) + 1
        what = "repeated" if step[j - 1] == 0 else "decreasing"
        raise InputError(
            f"{field_name}.x_m[{j}]",
            float(x[j]),
            f"strictly increasing positions (x[{j}] is {what}: x[{j - 1}] = {x[j - 1]:g} m)",
        )
    big = np.abs(r) > MAX_ELEVATION_M
    if big.any():
        j = int(np.argmax(big))
        raise InputError(
            f"{field_name}.elevation_m[{j}]",
            float(r[j]),
            f"an irregularity within ±{MAX_ELEVATION_M:g} m",
            "is the value in mm?",
        )
    return x, r


def _check_range(profile: Profile, x: Array) -> None:
    if x.size == 0:
        return
    lo, hi = float(np.min(x)), float(np.max(x))
    if lo < profile.x_min_m - 1e-9 or hi > profile.x_max_m + 1e-9:
        raise InputError(
            "x_m",
            f"[{lo:.6g}, {hi:.6g}] m",
            f"positions on the profile [{profile.x_min_m:.6g}, {profile.x_max_m:.6g}] m",
        )


@dataclass(frozen=True, eq=False, init=False, repr=False)
class Profile:
    """A rail profile through points (measured or designed): a C² cubic spline (module
    docstring). ``Profile(x_m, elevation_m)`` with x strictly increasing [m] and elevations
    [m] (positive upward, within ±0.1 m).

    Attributes:
        x_m: the points' positions [m].
        elevations_m: the elevations at ``x_m`` [m].
        x_min_m, x_max_m: the range where the profile is defined [m].
        shortest_wavelength_m: the shortest wave the profile carries [m] (default: twice the
            largest point spacing, the shortest the points can carry); the solvers' automatic
            time step resolves ``v / shortest_wavelength_m``.
        label: what the profile is (file name, spectrum and seed), for reports.
        info: how it was made (e.g. spectrum, band, seed, number of terms of a sample).
    """

    x_m: Array
    elevations_m: Array
    x_min_m: float
    x_max_m: float
    shortest_wavelength_m: float
    label: str
    info: Mapping[str, Any]
    table: PiecewisePolynomial = field(repr=False)

    def __init__(
        self,
        x_m: ArrayLike,
        elevation_m: ArrayLike,
        *,
        shortest_wavelength_m: float | None = None,
        label: str = "",
        field_name: str = "profile",
        info: Mapping[str, Any] | None = None,
    ) -> None:
        x, r = _check_points(field_name, x_m, elevation_m)
        lam = 2.0 * float(np.max(np.diff(x)))
        if shortest_wavelength_m is not None:
            lam = float(shortest_wavelength_m)
            if not (math.isfinite(lam) and lam > 0):
                raise InputError(
                    f"{field_name}.shortest_wavelength_m", shortest_wavelength_m, "a length > 0 m"
                )
        self._set(x, r, lam, label, spline_table(x, r), info)

    def _set(
        self,
        x: Array,
        r: Array,
        lam: float,
        label: str,
        table: PiecewisePolynomial,
        info: Mapping[str, Any] | None,
    ) -> None:
        x.flags.writeable = False
        r.flags.writeable = False
        for name, val in (
            ("x_m", x),
            ("elevations_m", r),
            ("x_min_m", float(x[0])),
            ("x_max_m", float(x[-1])),
            ("shortest_wavelength_m", lam),
            ("label", str(label)),
            ("info", dict(info or {})),
            ("table", table),
        ):
            object.__setattr__(self, name, val)

    # ------------------------------------------------------------------ constructors
    @classmethod
    def sine(
        cls, amplitude_m: float, wavelength_m: float, x_from_m: float, x_to_m: float
    ) -> HarmonicProfile:
        """``r = a sin(2π (x − x_from)/λ)`` on ``[x_from, x_to]`` (r, r′, r″ analytic)."""
        for name, val in (("amplitude_m", amplitude_m), ("wavelength_m", wavelength_m)):
            if not (isinstance(val, (int, float)) and math.isfinite(val) and val > 0):
                raise InputError(f"Profile.sine.{name}", val, "a finite number > 0")
        if abs(amplitude_m) > MAX_ELEVATION_M:
            raise InputError(
                "Profile.sine.amplitude_m",
                amplitude_m,
                f"at most {MAX_ELEVATION_M:g} m",
                "is the value in mm?",
            )
        om = 2 * math.pi / float(wavelength_m)
        series = HarmonicSeries(
            np.array([om]), np.array([float(amplitude_m)]), np.array([-om * x_from_m - math.pi / 2])
        )
        label = f"sine, amplitude {amplitude_m * 1e3:g} mm, wavelength {wavelength_m:g} m"
        return HarmonicProfile(series, x_from_m, x_to_m, label=label)

    @classmethod
    def from_csv(cls, path: str | Path, *, field_name: str | None = None) -> Profile:
        """Read ``x_m,elevation_mm`` columns (header row; ``#`` lines are comments).

        Errors name the file and line (or ``field_name``, e.g. ``irregularity.profile``).
        """
        p = Path(path)
        name = field_name or f"profile file {p.name}"
        try:
            text = p.read_text(encoding="utf-8")
        except FileNotFoundError:
            raise InputError(name, str(p), "an existing CSV file (x_m,elevation_mm)") from None
        except (OSError, UnicodeDecodeError) as exc:
            raise InputError(name, str(p), "a readable UTF-8 CSV file", str(exc)) from None
        x, r_mm = _parse_csv(name, text)
        return cls(x, r_mm * 1e-3, label=p.name, field_name=name, info={"file": p.name})

    # ------------------------------------------------------------------ evaluation
    def evaluate(self, x_m: ArrayLike) -> Triple:
        """``(r, r′, r″)`` at ``x_m`` [m, m/m, 1/m], arrays of the shape of ``x_m``."""
        x = np.asarray(x_m, dtype=float)
        _check_range(self, x)
        return self.table.evaluate(x)

    def elevation_m(self, x_m: ArrayLike) -> Array:
        """``r(x)`` [m] at ``x_m``."""
        return self.evaluate(x_m)[0]

    def to_csv(self, x_m: ArrayLike | None = None, comments: Sequence[str] | None = None) -> str:
        """CSV text ``x_m,elevation_mm`` at ``x_m`` (default: the profile's points), after
        ``# `` comment lines (default: the label)."""
        x = self.x_m if x_m is None else np.asarray(x_m, dtype=float)
        r = self.elevation_m(x)
        out = io.StringIO()
        notes = ([self.label] if self.label else []) if comments is None else list(comments)
        for line in notes:
            out.write(f"# {line}\n")
        w = csv.writer(out, lineterminator="\n")
        w.writerow(("x_m", "elevation_mm"))
        w.writerows((f"{a:.6f}", f"{b * 1e3:.9f}") for a, b in zip(x, r, strict=True))
        return out.getvalue()

    def __repr__(self) -> str:
        return (
            f"{type(self).__name__}({self.label or 'points'}, "
            f"x {self.x_min_m:g}…{self.x_max_m:g} m, {self.x_m.size} points, "
            f"λ_min {self.shortest_wavelength_m:g} m)"
        )


def _parse_csv(name: str, text: str) -> tuple[Array, Array]:
    rows = [(n, ln) for n, ln in enumerate(text.splitlines(), 1) if ln.strip() and ln[:1] != "#"]
    if not rows:
        raise InputError(name, "(empty)", "a header x_m,elevation_mm and rows of numbers")
    header = [h.strip().lower() for h in rows[0][1].split(",")]
    if header[:2] != ["x_m", "elevation_mm"]:
        raise InputError(f"{name} line {rows[0][0]}", rows[0][1], "the header x_m,elevation_mm")
    xs, rs = [], []
    for n, ln in rows[1:]:
        cells = [c.strip() for c in ln.split(",")]
        try:
            a, b = float(cells[0]), float(cells[1])
        except (ValueError, IndexError):
            raise InputError(f"{name} line {n}", ln, "two numbers x_m,elevation_mm") from None
        xs.append(a)
        rs.append(b)
    return np.array(xs), np.array(rs)


# ------------------------------------------------------------------------ harmonic series
@dataclass(frozen=True, eq=False)
class HarmonicSeries:
    """``r(x) = Σ a_k cos(Ω_k x + φ_k)`` (x absolute, so a series means the same rail whatever
    range it is tabulated on).

    Attributes:
        wavenumbers_rad_m: Ω_k [rad/m]. amplitudes_m: a_k [m]. phases_rad: φ_k.
    """

    wavenumbers_rad_m: Array
    amplitudes_m: Array
    phases_rad: Array

    @property
    def n_terms(self) -> int:
        return int(self.wavenumbers_rad_m.size)

    @property
    def shortest_wavelength_m(self) -> float:
        return 2 * math.pi / float(np.max(self.wavenumbers_rad_m))

    @property
    def variance_m2(self) -> float:
        """Σ a_k²/2: the mean square over a period (orthogonality of the terms)."""
        return float(0.5 * np.sum(self.amplitudes_m**2))

    def evaluate(self, x_m: ArrayLike) -> Triple:
        """``(r, r′, r″)`` summed term by term (exact to round-off)."""
        x = np.asarray(x_m, dtype=float)
        flat = x.ravel()
        out = [np.zeros(flat.size) for _ in range(3)]
        om, a, ph = self.wavenumbers_rad_m, self.amplitudes_m, self.phases_rad
        step = max(1, _CHUNK // max(1, om.size))
        for lo in range(0, flat.size, step):
            th = np.outer(flat[lo : lo + step], om) + ph
            c, s = np.cos(th), np.sin(th)
            out[0][lo : lo + step] = c @ a
            out[1][lo : lo + step] = -(s @ (a * om))
            out[2][lo : lo + step] = -(c @ (a * om * om))
        r, r1, r2 = (o.reshape(x.shape) for o in out)
        return r, r1, r2

    def grid_spacing(self, h_max_m: float) -> float:
        """The node spacing ≤ ``h_max_m`` that :meth:`on_grid` tabulates by FFT: ``P/M`` with
        the series' period ``P = 2π/ΔΩ`` and ``M`` a power of two (``h_max_m`` itself when the
        wavenumbers are not a uniform grid of at least 64 terms)."""
        d_om = self._uniform_step()
        if d_om is None:
            return float(h_max_m)
        period = 2 * math.pi / d_om
        m = 1 << max(0, math.ceil(math.log2(period / h_max_m - 1e-9)))
        return period / m

    def on_grid(self, x0_m: float, h_m: float, n: int) -> Triple:
        """``(r, r′, r″)`` at ``x0 + j h``, j < n: by FFT when the wavenumbers are a uniform grid
        ``Ω_k = Ω₀ + k ΔΩ`` and ``h ΔΩ = 2π/M`` for an integer ``M`` ≥ the number of terms
        (:meth:`grid_spacing`), else term by term. With ``x_j = x0 + j h``,
        ``Σ c_k e^{iΩ_k x_j} = e^{iΩ₀x_j} Σ (c_k e^{ikΔΩx0}) e^{2πikj/M}``: one inverse FFT of
        size M per derivative, periodic in j with M (exact, no interpolation)."""
        d_om = self._uniform_step()
        m_real = None if d_om is None else 2 * math.pi / (h_m * d_om)
        om = self.wavenumbers_rad_m
        if m_real is None or abs(m_real - round(m_real)) > 1e-6 * m_real or m_real < om.size:
            return self.evaluate(x0_m + h_m * np.arange(n))
        m = round(m_real)
        assert d_om is not None
        k = np.arange(om.size)
        c = self.amplitudes_m * np.exp(1j * (self.phases_rad + k * d_om * x0_m))
        j = np.arange(n)
        carrier = np.exp(1j * float(om[0]) * (x0_m + h_m * j))
        out = []
        for factor in (np.ones(om.size), 1j * om, -(om * om)):
            spec = np.zeros(m, dtype=complex)
            spec[: om.size] = c * factor
            inner = np.fft.ifft(spec) * m
            out.append(np.real(carrier * inner[j % m]))
        return out[0], out[1], out[2]

    def _uniform_step(self) -> float | None:
        om = self.wavenumbers_rad_m
        if om.size < 64:
            return None
        d = np.diff(om)
        if np.max(np.abs(d - d[0])) > 1e-9 * d[0]:
            return None
        return float(d[0])


@dataclass(frozen=True, eq=False, init=False, repr=False)
class HarmonicProfile(Profile):
    """A profile that is a :class:`HarmonicSeries` on ``[x_from, x_to]`` (module docstring).

    ``x_m``/``elevations_m`` are the tabulation's nodes from ``x_from`` on, spaced
    ``node_spacing_m`` (default λ_min/32) or finer, the last at or beyond ``x_to`` (the profile
    is defined from the first to the last node); :meth:`evaluate` interpolates them with the C²
    quintic Hermite polynomials of r, r′, r″ (series of at most 4 terms are summed directly),
    :meth:`evaluate_exact` sums the series.
    """

    series: HarmonicSeries = field(repr=False)

    def __init__(
        self,
        series: HarmonicSeries,
        x_from_m: float,
        x_to_m: float,
        *,
        node_spacing_m: float | None = None,
        label: str = "",
        info: Mapping[str, Any] | None = None,
    ) -> None:
        lo, hi = float(x_from_m), float(x_to_m)
        if not (math.isfinite(lo) and math.isfinite(hi) and lo < hi):
            raise InputError("profile range", [x_from_m, x_to_m], "from < to, finite (m)")
        lam = series.shortest_wavelength_m
        h_max = lam / NODES_PER_WAVELENGTH if node_spacing_m is None else float(node_spacing_m)
        if not (math.isfinite(h_max) and h_max > 0):
            raise InputError("node_spacing_m", node_spacing_m, "a length > 0 m")
        h = series.grid_spacing(h_max)
        n = math.ceil((hi - lo) / h - 1e-9) + 1
        r, r1, r2 = series.on_grid(lo, h, n)
        x = lo + h * np.arange(n, dtype=np.float64)
        self._set(x, r, lam, label, quintic_table(x, r, r1, r2), info)
        object.__setattr__(self, "series", series)

    def evaluate(self, x_m: ArrayLike) -> Triple:
        x = np.asarray(x_m, dtype=float)
        _check_range(self, x)
        if self.series.n_terms <= DIRECT_TERMS:
            return self.series.evaluate(x)
        return self.table.evaluate(x)

    def evaluate_exact(self, x_m: ArrayLike) -> Triple:
        """``(r, r′, r″)`` from the series itself (no tabulation)."""
        x = np.asarray(x_m, dtype=float)
        _check_range(self, x)
        return self.series.evaluate(x)


def as_rail_profile(profile: Profile) -> RailProfile:
    """``profile`` typed as the solvers' :class:`~bridgecheck.solvers.track.RailProfile`.

    A frozen profile has read-only ``x_min_m``/``x_max_m``; the protocol declares them as plain
    attributes, which a type checker takes as settable, so the match is stated here once.
    """
    return cast(RailProfile, profile)
