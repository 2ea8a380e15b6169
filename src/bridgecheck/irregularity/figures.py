"""The profile check figure: elevation along the track and its PSD against a spectrum (SVG).

matplotlib's object API (no pyplot state), glyphs drawn as paths so the SVG needs no fonts.
Top: r(x) in mm. Bottom: the Welch PSD of the profile (:func:`.estimate.welch_psd`) in
m²/(rad/m) against Ω, log–log, with the spectrum's S(Ω) over its band and the sampled band
marked when a spectrum is given.
"""

from __future__ import annotations

import io
from collections.abc import Sequence
from typing import Any

import matplotlib
import numpy as np
from matplotlib.backends.backend_svg import FigureCanvasSVG
from matplotlib.figure import Figure

from bridgecheck.irregularity.estimate import welch_psd
from bridgecheck.irregularity.profile import Profile
from bridgecheck.irregularity.spectra import Spectrum

__all__ = ["profile_figure"]

WIDTH_IN = 170 / 25.4


def _psd_limits(
    ax: Any,
    om: np.ndarray,
    s: np.ndarray,
    spectrum: Spectrum | None,
    wavelengths_m: Sequence[float] | None,
) -> None:
    """Ω from half the longest to twice the shortest wavenumber of interest; S from 1e-4 of
    the smallest in-range value up: the numerical floor beyond the band stays out of view."""
    if wavelengths_m is not None:
        lo, hi = 2 * np.pi / max(wavelengths_m), 2 * np.pi / min(wavelengths_m)
    elif spectrum is not None:
        lo, hi = spectrum.omega_band_rad_m
    else:
        lo, hi = float(om[0]), float(om[-1])
    ax.set_xlim(lo / 2, hi * 2)
    inside = (om >= lo) & (om <= hi) & (s > 0)
    if inside.any():
        ax.set_ylim(float(s[inside].min()) * 1e-2, float(s[inside].max()) * 10)


def profile_figure(
    profile: Profile,
    spectrum: Spectrum | None = None,
    wavelengths_m: Sequence[float] | None = None,
) -> str:
    """SVG text of the check figure (module docstring)."""
    fig = Figure(figsize=(WIDTH_IN, 5.2), layout="constrained")
    FigureCanvasSVG(fig)
    top, bottom = fig.subplots(2, 1, height_ratios=(1, 1.4))
    x = np.linspace(profile.x_min_m, profile.x_max_m, min(20000, 20 * profile.x_m.size))
    top.plot(x, profile.elevation_m(x) * 1e3, lw=0.6, color="#1f4e79")
    top.set_xlabel("x [m] (0 = entry support)")
    top.set_ylabel("r [mm] (up +)")
    top.set_title(profile.label or "rail profile", fontsize=9)
    om, s = welch_psd(profile)
    bottom.loglog(om, s, lw=0.8, color="#1f4e79", label="profile (Welch)")
    if spectrum is not None:
        lo, hi = spectrum.omega_band_rad_m
        grid = np.geomspace(lo, hi, 400)
        bottom.loglog(grid, spectrum.psd(grid), lw=1.4, color="#c00000", label=spectrum.name)
    if wavelengths_m is not None:
        for lam in wavelengths_m:
            bottom.axvline(2 * np.pi / float(lam), color="0.4", ls=":", lw=0.8)
    _psd_limits(bottom, om, s, spectrum, wavelengths_m)
    bottom.set_xlabel("Ω [rad/m]")
    bottom.set_ylabel("S(Ω) [m²/(rad/m)], one-sided")
    bottom.legend(fontsize=8, frameon=False)
    for ax in (top, bottom):
        ax.grid(True, lw=0.3, color="0.85")
        ax.tick_params(labelsize=8)
    buf = io.StringIO()
    with matplotlib.rc_context({"svg.fonttype": "path", "svg.hashsalt": "bridgecheck"}):
        fig.savefig(buf, format="svg", metadata={"Date": None, "Creator": "bridgecheck"})
    return buf.getvalue()
