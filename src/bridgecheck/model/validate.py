"""Small validators shared by every input path; each raises :class:`InputError` naming the field.

Also the one speed limit of bridgecheck (:data:`SPEED_LIMIT_KMH`), checked by :func:`speed_kmh` /
:func:`speed_m_s` wherever a speed enters: the project file, the CLI, the sweep and solve API.
"""

from __future__ import annotations

import difflib
import math
from collections.abc import Iterable, Mapping
from typing import Any

from bridgecheck.errors import InputError

#: The one speed limit of bridgecheck [km/h]: no passage is computed faster. 720 km/h = 200 m/s
#: is above the wheel-on-rail speed record (574.8 km/h, 2007) and above the highest speed a design
#: check asks for on any line bridgecheck models (EN 1991-2 6.4.6.2: 1.2 × a maximum line speed
#: of up to 600 km/h); a larger value is a unit error (m/s typed as km/h × 3.6, mm/s, m/h). It is
#: also the highest speed every train model accepts: the time-stepped models (moving mass,
#: sprung mass, VBI) were validated up to 200 m/s, the exact modal moving load beyond. Before,
#: the project loader allowed 1000 km/h, the sweeps 900 km/h, the modal solver 250 m/s and the
#: time-stepped core 200 m/s, so a project at 800 km/h loaded and then failed in a solver.
SPEED_LIMIT_KMH = 720.0
#: :data:`SPEED_LIMIT_KMH` in m/s (720 / 3.6 = 200, exact in binary floating point).
SPEED_LIMIT_M_S = 200.0


def number(field: str, value: Any, *, unit: str = "") -> float:
    """A finite real number (bools and strings refused)."""
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise InputError(field, value, f"a number{_u(unit)}")
    v = float(value)
    if not math.isfinite(v):
        raise InputError(field, value, f"a finite number{_u(unit)}")
    return v


def positive(
    field: str,
    value: Any,
    *,
    unit: str = "",
    maximum: float | None = None,
    hint_max: str | None = None,
    minimum: float | None = None,
    hint_min: str | None = None,
) -> float:
    """A finite number > 0, optionally within sanity limits [minimum, maximum]."""
    v = number(field, value, unit=unit)
    if v <= 0.0:
        raise InputError(field, value, f"a finite number > 0{_u(unit)}")
    if minimum is not None and v < minimum:
        hi = f", {maximum:g}]" if maximum is not None else ", ∞)"
        raise InputError(field, value, f"a number in [{minimum:g}{hi}{_u(unit)}", hint_min)
    if maximum is not None and v > maximum:
        raise InputError(field, value, f"a number in (0, {maximum:g}]{_u(unit)}", hint_max)
    return v


def speed_kmh(field: str, value: Any, *, hint: str | None = None) -> float:
    """A speed in km/h: finite, > 0 and at most :data:`SPEED_LIMIT_KMH`."""
    return positive(
        field,
        value,
        unit="km/h",
        maximum=SPEED_LIMIT_KMH,
        hint_max=hint or "is the speed in m/s·1000, mm/s or m/h?",
    )


def speed_m_s(field: str, value: Any, *, hint: str | None = None) -> float:
    """A speed in m/s: finite, > 0 and at most :data:`SPEED_LIMIT_M_S`."""
    return positive(
        field,
        value,
        unit="m/s",
        maximum=SPEED_LIMIT_M_S,
        hint_max=hint or f"{SPEED_LIMIT_KMH:g} km/h; is the speed in km/h where m/s was meant?",
    )


def non_negative(field: str, value: Any, *, unit: str = "") -> float:
    """A finite number >= 0."""
    v = number(field, value, unit=unit)
    if v < 0.0:
        raise InputError(field, value, f"a finite number >= 0{_u(unit)}")
    return v


def in_range(
    field: str,
    value: Any,
    lo: float,
    hi: float,
    *,
    unit: str = "",
    lo_open: bool = False,
    hi_open: bool = False,
) -> float:
    """A finite number within [lo, hi] (ends optionally open)."""
    v = number(field, value, unit=unit)
    bad = (v <= lo if lo_open else v < lo) or (v >= hi if hi_open else v > hi)
    if bad:
        lb = "(" if lo_open else "["
        rb = ")" if hi_open else "]"
        raise InputError(field, value, f"a number in {lb}{lo:g}, {hi:g}{rb}{_u(unit)}")
    return v


def integer(field: str, value: Any, lo: int, hi: int) -> int:
    """An integer in [lo, hi]."""
    if isinstance(value, bool) or not isinstance(value, int):
        if isinstance(value, float) and value.is_integer():
            value = int(value)
        else:
            raise InputError(field, value, f"an integer in [{lo}, {hi}]")
    if not lo <= value <= hi:
        raise InputError(field, value, f"an integer in [{lo}, {hi}]")
    return int(value)


def string(field: str, value: Any, *, choices: Iterable[str] | None = None) -> str:
    """A non-empty string, optionally one of ``choices`` (with a did-you-mean hint)."""
    if not isinstance(value, str) or not value.strip():
        allowed = (
            "a non-empty string" if choices is None else "one of " + ", ".join(sorted(choices))
        )
        raise InputError(field, value, allowed)
    if choices is not None:
        opts = list(choices)
        if value not in opts:
            raise InputError(field, value, "one of " + ", ".join(opts), did_you_mean(value, opts))
    return value


def did_you_mean(word: str, options: Iterable[str]) -> str | None:
    """A 'did you mean ...?' hint for a misspelt key or name, or None."""
    close = difflib.get_close_matches(word, list(options), n=1, cutoff=0.6)
    return f"did you mean {close[0]!r}?" if close else None


def known_keys(section: str, table: Mapping[str, Any], allowed: Iterable[str]) -> None:
    """Refuse keys that are not in ``allowed``, suggesting the closest one."""
    allowed = list(allowed)
    for key in table:
        if key not in allowed:
            raise InputError(
                f"{section}.{key}" if section else key,
                "(unknown key)",
                "one of " + ", ".join(allowed),
                did_you_mean(key, allowed),
            )


def table(field: str, value: Any) -> Mapping[str, Any]:
    """A TOML table."""
    if not isinstance(value, Mapping):
        raise InputError(field, value, "a table of key = value pairs")
    return value


def _u(unit: str) -> str:
    return f" ({unit})" if unit else ""
