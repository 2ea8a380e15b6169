"""``bridgecheck irregularity spectra | sample | show``: rail profiles from the command line.

- ``spectra`` — the built-in spectra: defined band, σ over it and over 1–120 m where defined,
  source and confidence.
- ``sample --spectrum NAME --from M --to M [--seed N] [--wavelengths MIN MAX] [--step M]
  --out FILE.csv`` — one random profile (harmonic superposition, reproducible for a seed) as
  ``x_m,elevation_mm`` with ``#`` comment lines stating spectrum, band, seed and σ.
- ``show FILE.csv [--spectrum NAME] [--bands MIN MAX ...] [-o FIG.svg]`` — what a profile
  holds: range, spacing, σ over bands (against the spectrum's σ when one is named) and, with
  ``-o``, the check figure (elevation and Welch PSD against the spectrum).

Bad input is one line naming the option, exit status 2, and nothing is written: every input
and the output path are checked before any work.
"""

from __future__ import annotations

import argparse
from typing import TYPE_CHECKING

from bridgecheck.cli.text import print_table, show_help
from bridgecheck.errors import InputError
from bridgecheck.model import validate as v

if TYPE_CHECKING:
    from bridgecheck.irregularity.profile import Profile
    from bridgecheck.irregularity.spectra import Spectrum

#: Bands of ``show`` when none is given [m].
DEFAULT_BANDS: tuple[tuple[float, float], ...] = ((1.0, 120.0), (3.0, 25.0), (25.0, 70.0))
#: Longest range ``sample`` writes [m] (a line section; longer ones go through the Python API).
MAX_RANGE_M = 100_000.0


def register(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    p = sub.add_parser(
        "irregularity",
        help="rail irregularity profiles: spectra, samples, checks",
        description="Vertical rail irregularities: list the spectra, sample a profile, show "
        "what a profile holds.",
    )
    isub = p.add_subparsers(dest="irregularity_command", metavar="ACTION", parser_class=type(p))
    ls = isub.add_parser("spectra", help="list the built-in spectra", description=__doc__)
    ls.set_defaults(func=run_spectra)
    _register_sample(isub)
    _register_show(isub)
    p.set_defaults(func=show_help(p))


def _register_sample(isub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    s = isub.add_parser(
        "sample",
        help="a random profile of a spectrum as CSV",
        description="One random profile (harmonic superposition of the one-sided PSD, phases "
        "from PCG64(seed)) written as x_m,elevation_mm.",
    )
    s.add_argument("--spectrum", required=True, help="a spectrum name (see 'spectra')")
    s.add_argument("--from", dest="x_from", type=float, required=True, metavar="M", help="x [m]")
    s.add_argument("--to", dest="x_to", type=float, required=True, metavar="M", help="x [m]")
    s.add_argument("--seed", type=int, default=0, help="seed of the phases (default 0)")
    s.add_argument(
        "--wavelengths",
        type=float,
        nargs=2,
        default=(1.0, 120.0),
        metavar=("MIN", "MAX"),
        help="band of wavelengths [m] (default 1 120)",
    )
    s.add_argument(
        "--step", type=float, default=None, metavar="M", help="output spacing [m] (default λ/32)"
    )
    s.add_argument("--out", required=True, metavar="FILE.csv", help="the CSV file to write")
    s.set_defaults(func=run_sample)


def _register_show(isub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    s = isub.add_parser(
        "show",
        help="σ over bands and a PSD check figure of a profile",
        description="Range, spacing and σ over wavelength bands of a profile CSV "
        "(x_m,elevation_mm); with -o an SVG figure of the elevation and its PSD.",
    )
    s.add_argument("profile", metavar="FILE.csv", help="a profile (x_m,elevation_mm)")
    s.add_argument("--spectrum", default=None, help="compare with this spectrum")
    s.add_argument(
        "--bands",
        type=float,
        nargs="+",
        default=None,
        metavar="M",
        help="bands as MIN MAX pairs [m] (default 1 120 3 25 25 70)",
    )
    s.add_argument("-o", "--output", default=None, metavar="FIG.svg", help="write the figure")
    s.set_defaults(func=run_show)


# --------------------------------------------------------------------------------- spectra
def run_spectra(args: argparse.Namespace) -> int:
    from bridgecheck.irregularity.spectra import Spectrum, preset_names

    rows = []
    for name in preset_names():
        s = Spectrum.preset(name)
        lo, hi = s.band_m
        inside = lo <= 1.0 and hi >= 120.0
        rows.append(
            (
                name,
                f"{lo:g}–{hi:g}",
                f"{s.rms_m(s.band_m) * 1e3:.3f}",
                f"{s.rms_m((1.0, 120.0)) * 1e3:.3f}" if inside else "-",
                s.confidence,
                s.title,
            )
        )
    print("One-sided PSD S(Ω) in m²/(rad/m); σ² = ∫S dΩ over the band.")
    print_table(("name", "band_m", "sigma_mm", "sigma_1_120_mm", "conf.", "spectrum"), rows)
    return 0


# ---------------------------------------------------------------------------------- sample
def run_sample(args: argparse.Namespace) -> int:
    import numpy as np

    from bridgecheck.irregularity.sampling import check_seed, sample
    from bridgecheck.irregularity.spectra import Spectrum, check_band
    from bridgecheck.runtime.files import check_target, write_text_atomic

    spec = Spectrum.preset(args.spectrum, field_name="--spectrum")
    band = check_band(spec, args.wavelengths, "--wavelengths")
    seed = check_seed(args.seed, "--seed")
    x_from = v.number("--from", args.x_from, unit="m")
    x_to = v.number("--to", args.x_to, unit="m")
    if x_to <= x_from:
        raise InputError("--to", args.x_to, f"greater than --from = {x_from:g} m")
    if x_to - x_from > MAX_RANGE_M:
        raise InputError("--to", args.x_to, f"a range of at most {MAX_RANGE_M:g} m")
    step = None
    if args.step is not None:
        step = v.positive("--step", args.step, unit="m", maximum=band[0] / 4)
    target = check_target("--out", args.out)
    prof = sample(spec, x_from, x_to, band, seed)
    x = prof.x_m if step is None else np.arange(x_from, prof.x_max_m + 1e-9, step)
    notes = (
        f"bridgecheck irregularity sample: {prof.label}; one-sided PSD in m²/(rad/m)",
        (
            f"target sigma over the band {prof.info['target_rms_m'] * 1e3:.4f} mm; "
            f"{prof.info['n_terms']} harmonics, period {prof.info['period_m']:.1f} m"
        ),
    )
    write_text_atomic("--out", target, prof.to_csv(x, notes))
    rms = float(np.std(prof.elevation_m(x)))
    print(
        f"wrote {target}: {x.size} points, x {x[0]:g}…{x[-1]:g} m, {prof.label}, "
        f"σ of the sample {rms * 1e3:.3f} mm (spectrum: {prof.info['target_rms_m'] * 1e3:.3f} mm)"
    )
    return 0


# ------------------------------------------------------------------------------------ show
def _bands(raw: list[float] | None) -> list[tuple[float, float]]:
    if raw is None:
        return list(DEFAULT_BANDS)
    if len(raw) % 2:
        raise InputError("--bands", raw, "pairs of wavelengths MIN MAX [m]")
    out = []
    for i in range(0, len(raw), 2):
        lo = v.positive(f"--bands[{i}]", raw[i], unit="m")
        hi = v.positive(f"--bands[{i + 1}]", raw[i + 1], unit="m")
        if hi <= lo:
            raise InputError(f"--bands[{i + 1}]", raw[i + 1], f"greater than {lo:g} m")
        out.append((lo, hi))
    return out


def run_show(args: argparse.Namespace) -> int:
    import numpy as np

    from bridgecheck.irregularity.profile import Profile
    from bridgecheck.irregularity.spectra import Spectrum
    from bridgecheck.runtime.files import check_target, write_text_atomic

    bands = _bands(args.bands)
    spec = None
    if args.spectrum is not None:
        spec = Spectrum.preset(args.spectrum, field_name="--spectrum")
    target = None if args.output is None else check_target("--output", args.output)
    prof = Profile.from_csv(args.profile)
    spacing = np.diff(prof.x_m)
    print(
        f"{args.profile}: {prof.x_m.size} points, x {prof.x_min_m:g}…{prof.x_max_m:g} m, "
        f"spacing {spacing.min():g}…{spacing.max():g} m, "
        f"σ {np.std(prof.elevations_m) * 1e3:.3f} mm, max |r| "
        f"{np.abs(prof.elevations_m).max() * 1e3:.3f} mm"
    )
    rows = [_band_row(prof, spec, b) for b in bands]
    print_table(("band_m", "sigma_mm", "spectrum_sigma_mm", "note"), rows)
    if target is not None:
        from bridgecheck.irregularity.figures import profile_figure

        lam = [min(b[0] for b in bands), max(b[1] for b in bands)]
        write_text_atomic("--output", target, profile_figure(prof, spec, lam))
        print(f"wrote {target}")
    return 0


def _band_row(
    prof: Profile, spec: Spectrum | None, band: tuple[float, float]
) -> tuple[str, str, str, str]:
    from bridgecheck.irregularity.estimate import band_rms_m, resolvable

    ok, why = resolvable(prof, band)
    label = f"{band[0]:g}–{band[1]:g}"
    ref = "-"
    if spec is not None:
        lo, hi = spec.band_m
        if lo <= band[0] and band[1] <= hi:
            ref = f"{spec.rms_m(band) * 1e3:.3f}"
    if not ok:
        return label, "-", ref, why
    return label, f"{band_rms_m(prof, band) * 1e3:.3f}", ref, ""
