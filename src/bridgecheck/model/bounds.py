"""``[bridge.bounds]``: lower and upper bounds of the bridge's mass, stiffness and damping.

EN 1991-2 6.4.6.3 [EN1991-2] asks for the dynamic analysis to be made with a lower and an upper
bound estimate of the mass (6.4.6.3.2: ballast density and depth, future track lifts), a
realistic range of stiffness (6.4.6.3.3) and the Table 6.6 damping (6.4.6.3.1). This module reads
and validates the section into a :class:`BridgeBounds`; the cases that are run are planned by
:mod:`bridgecheck.analysis.bounds`. Every key is documented in ``docs/project-file.md``.

Bounded inputs (at least one):

- ``mass_kg_per_m = [lo, hi]``, or the ballast form: ``ballast_share`` (the share of the nominal
  mass that is ballast) with optional ``ballast_density_kg_m3 = [lo, hi]``,
  ``ballast_nominal_density_kg_m3``, ``ballast_depth_deviation``, ``ballast_depth_m`` and
  ``track_lift_m`` (see :func:`ballast_mass_bounds`);
- ``EI_Nm2 = [lo, hi]`` or ``E_Pa = [lo, hi]`` (the latter with ``[bridge] E_Pa`` and ``I_m4``);
- ``damping_ratio = [lo, hi]``.

``first_frequency_hz = [lo, hi]`` is not a bounded input: it states the range of n0 the bounds
must respect (see :func:`check_first_frequency`).

Rules, each an :class:`~bridgecheck.errors.InputError` naming the field: a bound is a pair of
finite numbers in the range its ``[bridge]`` key allows with lower ≤ upper; the nominal
``[bridge]`` value lies within its bounds; the first frequency of every bound combination lies in
the stated ``first_frequency_hz`` range, widened by the 1 % mass–frequency tolerance of
``[bridge]``.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field, replace
from typing import Any

from bridgecheck.errors import InputError
from bridgecheck.model import validate as v
from bridgecheck.model.bridge import MASS_FREQUENCY_TOLERANCE, Bridge
from bridgecheck.rules.data import builtin_value, weakest
from bridgecheck.rules.results import DataValue
from bridgecheck.units import GRAVITY_M_S2

SECTION = "bridge.bounds"
MASS = "mass_kg_per_m"
EI = "EI_Nm2"
E = "E_Pa"
DAMPING = "damping_ratio"
FIRST_FREQUENCY = "first_frequency_hz"
BALLAST_KEYS = (
    "ballast_share",
    "ballast_density_kg_m3",
    "ballast_nominal_density_kg_m3",
    "ballast_depth_deviation",
    "ballast_depth_m",
    "track_lift_m",
)
KEYS = (MASS, EI, E, DAMPING, FIRST_FREQUENCY, *BALLAST_KEYS)
#: Standards keys of the defaults of the ballast form (EN 1991-2 6.4.6.3.2 → EN 1991-1-1 5.2.3).
DATA_KEYS = {
    "ballast_unit_weight": "en1991-2/mass_bounds.ballast_unit_weight",
    "ballast_depth_deviation": "en1991-2/mass_bounds.ballast_depth_deviation",
}
#: The sanity limits of each bounded key, as ``[bridge]`` allows them (unit, minimum, maximum).
_LIMITS: dict[str, tuple[str, float, float]] = {
    MASS: ("kg/m", 1.0, 1e7),
    EI: ("N·m²", 1e3, 1e16),
    E: ("Pa", 1e8, 1e13),
    DAMPING: ("fraction of critical, e.g. 0.02 for 2 %", 0.0, 0.2),
    FIRST_FREQUENCY: ("Hz", 0.05, 200.0),
    "ballast_density_kg_m3": ("kg/m³", 100.0, 1e4),
}
#: Relative slack of the nominal-within-bounds rule (round-off of a value copied from a print).
_CONTAIN_RTOL = 1e-12


@dataclass(frozen=True)
class Bound:
    """One bounded input of the bridge.

    Attributes:
        key: the project key (``mass_kg_per_m``, ``EI_Nm2``, ``E_Pa`` or ``damping_ratio``).
        lower, nominal, upper: its values, in the key's unit (SI).
        attribute: the :class:`~bridgecheck.model.bridge.Bridge` field it sets (``mass_kg_per_m``,
            ``ei_nm2`` or ``damping_ratio``).
        scale: key value × scale = the bridge field (``I_m4`` for ``E_Pa``, else 1).
        origin: how the bounds were given (for the report).
    """

    key: str
    lower: float
    nominal: float
    upper: float
    attribute: str
    scale: float = 1.0
    origin: str = "given"

    def bridge_value(self, value: float) -> float:
        """The bridge field for a value of the key (E·I for ``E_Pa``)."""
        return value * self.scale if self.scale != 1.0 else value


@dataclass(frozen=True)
class BridgeBounds:
    """The validated ``[bridge.bounds]`` section.

    Attributes:
        mass, stiffness, damping: the bounded inputs (None when not bounded).
        first_frequency_hz: the stated range of n0 the bounds must respect, or None.
        ballast: the numbers of the ballast form (share, density factors, depth factors), or {}.
        data_values: the standards values the bounds used (defaults of the ballast form).
    """

    mass: Bound | None = None
    stiffness: Bound | None = None
    damping: Bound | None = None
    first_frequency_hz: tuple[float, float] | None = None
    ballast: Mapping[str, float] = field(default_factory=dict)
    data_values: tuple[DataValue, ...] = ()

    @property
    def inputs(self) -> tuple[Bound, ...]:
        """The bounded inputs, in the order mass, stiffness, damping."""
        return tuple(b for b in (self.mass, self.stiffness, self.damping) if b is not None)

    @property
    def keys(self) -> tuple[str, ...]:
        return tuple(b.key for b in self.inputs)

    @property
    def confidence(self) -> str:
        """Weakest H/M/L tag of the standards values used (H when none)."""
        return weakest(d.confidence for d in self.data_values)


# ---------------------------------------------------------------------------------- reading
def bounds_from_table(raw: Any, bridge_table: Mapping[str, Any], bridge: Bridge) -> BridgeBounds:
    """Validate ``[bridge.bounds]`` against the nominal ``bridge`` (see the module rules)."""
    t = v.table(SECTION, raw)
    v.known_keys(SECTION, t, KEYS)
    data: list[DataValue] = []
    mass, ballast = _mass_bound(t, bridge, data)
    out = BridgeBounds(
        mass=mass,
        stiffness=_stiffness_bound(t, bridge_table, bridge),
        damping=_plain_bound(t, DAMPING, bridge.damping_ratio, "damping_ratio", "damping ratio"),
        first_frequency_hz=_pair(FIRST_FREQUENCY, t[FIRST_FREQUENCY])
        if FIRST_FREQUENCY in t
        else None,
        ballast=ballast,
        data_values=tuple(data),
    )
    if not out.inputs:
        raise InputError(
            SECTION,
            "(no bounded input)",
            "at least one of mass_kg_per_m (or ballast_share), EI_Nm2 or E_Pa, damping_ratio",
        )
    check_first_frequency(out, bridge)
    return out


def _field(key: str) -> str:
    return f"{SECTION}.{key}"


def _pair(key: str, raw: Any) -> tuple[float, float]:
    """``[lower, upper]``: two finite numbers within the key's limits, lower ≤ upper."""
    unit, lo_lim, hi_lim = _LIMITS[key]
    f = _field(key)
    if not isinstance(raw, list) or len(raw) != 2:
        raise InputError(f, raw, f"[lower, upper], two numbers ({unit})")
    lo, hi = (v.in_range(f, x, lo_lim, hi_lim, unit=unit) for x in raw)
    if lo > hi:
        raise InputError(f, raw, "[lower, upper] with lower ≤ upper", "the lower bound comes first")
    return lo, hi


def _contains(key: str, pair: tuple[float, float], nominal: float, what: str) -> None:
    """The nominal value lies within its bounds (relative slack :data:`_CONTAIN_RTOL`)."""
    lo, hi = pair
    if lo > nominal * (1 + _CONTAIN_RTOL) or hi < nominal * (1 - _CONTAIN_RTOL):
        unit = _LIMITS[key][0].split(",")[0]
        raise InputError(
            _field(key),
            list(pair),
            f"bounds that contain the nominal {what} {nominal:.7g} ({unit})",
            "a nominal value outside its own bounds",
        )


def _plain_bound(
    t: Mapping[str, Any], key: str, nominal: float, attribute: str, what: str
) -> Bound | None:
    if key not in t:
        return None
    pair = _pair(key, t[key])
    _contains(key, pair, nominal, what)
    return Bound(key=key, lower=pair[0], nominal=nominal, upper=pair[1], attribute=attribute)


def _stiffness_bound(
    t: Mapping[str, Any], bridge_table: Mapping[str, Any], bridge: Bridge
) -> Bound | None:
    """``EI_Nm2 = [lo, hi]``, or ``E_Pa = [lo, hi]`` applied to ``[bridge] I_m4``."""
    if EI in t and E in t:
        raise InputError(_field(E), t[E], "either EI_Nm2 or E_Pa bounds, not both")
    if EI in t:
        return _plain_bound(t, EI, bridge.ei_nm2, "ei_nm2", "bending stiffness EI")
    if E not in t:
        return None
    if "E_Pa" not in bridge_table or "I_m4" not in bridge_table:
        raise InputError(
            _field(E),
            t[E],
            "E_Pa bounds with [bridge] E_Pa and I_m4",
            "the bridge gives EI_Nm2: bound EI_Nm2 instead",
        )
    i_m4 = float(bridge_table["I_m4"])
    pair = _pair(E, t[E])
    nominal = float(bridge_table["E_Pa"])
    _contains(E, pair, nominal, "Young's modulus E")
    return Bound(E, pair[0], nominal, pair[1], attribute="ei_nm2", scale=i_m4)


# ---------------------------------------------------------------------------------- mass
def _mass_bound(
    t: Mapping[str, Any], bridge: Bridge, data: list[DataValue]
) -> tuple[Bound | None, dict[str, float]]:
    ballast_given = [k for k in BALLAST_KEYS if k in t]
    if MASS in t and ballast_given:
        raise InputError(
            _field(ballast_given[0]),
            t[ballast_given[0]],
            "either mass_kg_per_m = [lo, hi] or the ballast keys, not both",
        )
    if MASS in t:
        return _plain_bound(t, MASS, bridge.mass_kg_per_m, "mass_kg_per_m", "mass"), {}
    if not ballast_given:
        return None, {}
    if "ballast_share" not in t:
        raise InputError(
            _field("ballast_share"),
            None,
            "the share of the nominal mass that is ballast, in (0, 1), with "
            + ", ".join(ballast_given),
        )
    return ballast_mass_bounds(t, bridge.mass_kg_per_m, data)


def _builtin(name: str, data: list[DataValue]) -> float:
    sv = builtin_value(DATA_KEYS[name])
    data.append(sv.data_value())
    return float(sv.si)


def _ballast_density_factors(
    t: Mapping[str, Any], data: list[DataValue]
) -> tuple[float, float, float]:
    """(nominal density [kg/m³], lower factor, upper factor) of the ballast density."""
    if "ballast_density_kg_m3" not in t:
        return float("nan"), 1.0, 1.0
    key = "ballast_nominal_density_kg_m3"
    if key in t:
        lo_lim, hi_lim = _LIMITS["ballast_density_kg_m3"][1:]
        rho0 = v.in_range(_field(key), t[key], lo_lim, hi_lim, unit="kg/m³")
    else:
        rho0 = _builtin("ballast_unit_weight", data) / GRAVITY_M_S2
    pair = _pair("ballast_density_kg_m3", t["ballast_density_kg_m3"])
    _contains("ballast_density_kg_m3", pair, rho0, "ballast density")
    return rho0, pair[0] / rho0, pair[1] / rho0


def _ballast_depth_factors(t: Mapping[str, Any], data: list[DataValue]) -> tuple[float, float]:
    """(lower, upper) factor on the nominal ballast depth: 1 ∓ deviation, plus the track lift
    over the nominal depth on the upper one."""
    key = "ballast_depth_deviation"
    if key in t:
        dev = v.in_range(_field(key), t[key], 0.0, 1.0, hi_open=True, unit="fraction, e.g. 0.3")
    else:
        dev = _builtin("ballast_depth_deviation", data)
    lift = 0.0
    if "track_lift_m" in t:
        lift = v.in_range(_field("track_lift_m"), t["track_lift_m"], 0.0, 2.0, unit="m")
        if "ballast_depth_m" not in t:
            raise InputError(
                _field("ballast_depth_m"),
                None,
                "the nominal ballast depth (m), needed with track_lift_m",
            )
    depth = 1.0
    if "ballast_depth_m" in t:
        depth = v.positive(_field("ballast_depth_m"), t["ballast_depth_m"], unit="m", maximum=5.0)
    return 1.0 - dev, 1.0 + dev + lift / depth


def ballast_mass_bounds(
    t: Mapping[str, Any], nominal_kg_per_m: float, data: list[DataValue]
) -> tuple[Bound, dict[str, float]]:
    """Lower and upper bound masses from the ballast form (EN 1991-2 6.4.6.3.2).

    With s the ballast share of the nominal mass m̄, density factors ρ/ρ₀ and depth factors
    h/h₀ of the lower and upper estimates: ``m = m̄·(1 − s) + m̄·s·(ρ/ρ₀)·(h/h₀)``. Lower: the
    lower density bound and (1 − deviation) of the depth; upper: the upper density bound and
    (1 + deviation) of the depth plus the future track lift. Defaults: the nominal ballast unit
    weight and the ±30 % depth deviation of EN 1991-1-1 5.2.3 [EN1991-1-1] (standards values,
    tagged L); without density bounds only the depth varies.
    """
    share = v.in_range(
        _field("ballast_share"), t["ballast_share"], 0.0, 1.0, lo_open=True, hi_open=True
    )
    rho0, d_lo, d_hi = _ballast_density_factors(t, data)
    h_lo, h_hi = _ballast_depth_factors(t, data)
    m0 = nominal_kg_per_m
    lower = m0 * (1.0 - share) + m0 * share * d_lo * h_lo
    upper = m0 * (1.0 - share) + m0 * share * d_hi * h_hi
    numbers = {
        "share": share,
        **({"nominal_density_kg_m3": rho0} if "ballast_density_kg_m3" in t else {}),
        "density_factor_lower": d_lo,
        "density_factor_upper": d_hi,
        "depth_factor_lower": h_lo,
        "depth_factor_upper": h_hi,
    }
    origin = (
        f"ballast share {share:g} of the nominal mass; density × {d_lo:.4g} / {d_hi:.4g}, "
        f"depth × {h_lo:.4g} / {h_hi:.4g} (lower / upper)"
    )
    bound = Bound(MASS, lower, m0, upper, attribute="mass_kg_per_m", origin=origin)
    return bound, numbers


# ---------------------------------------------------------------------------------- checks
def bridge_with(
    bridge: Bridge, mass_kg_per_m: float, ei_nm2: float, damping_ratio: float
) -> Bridge:
    """``bridge`` with another mass, stiffness and damping (validated by :class:`Bridge`); the
    bridge itself when all three are its own (so the nominal case is the nominal bridge)."""
    if (mass_kg_per_m, ei_nm2, damping_ratio) == (
        bridge.mass_kg_per_m,
        bridge.ei_nm2,
        bridge.damping_ratio,
    ):
        return bridge
    return replace(bridge, mass_kg_per_m=mass_kg_per_m, ei_nm2=ei_nm2, damping_ratio=damping_ratio)


def _level_value(b: Bound | None, level: str, nominal: float) -> float:
    return nominal if b is None else b.bridge_value(getattr(b, level))


def corner_bridges(bounds: BridgeBounds, bridge: Bridge) -> tuple[Bridge, Bridge]:
    """(lowest-f1, highest-f1) bound combinations: f1 ∝ √(EI/m̄) is monotone in both, so the
    extremes are (upper mass, lower EI) and (lower mass, upper EI); damping at its lower bound."""
    zeta = _level_value(bounds.damping, "lower", bridge.damping_ratio)
    return (
        bridge_with(
            bridge,
            _level_value(bounds.mass, "upper", bridge.mass_kg_per_m),
            _level_value(bounds.stiffness, "lower", bridge.ei_nm2),
            zeta,
        ),
        bridge_with(
            bridge,
            _level_value(bounds.mass, "lower", bridge.mass_kg_per_m),
            _level_value(bounds.stiffness, "upper", bridge.ei_nm2),
            zeta,
        ),
    )


def check_first_frequency(bounds: BridgeBounds, bridge: Bridge) -> None:
    """Every bound combination's f1 lies within ``first_frequency_hz = [lo, hi]`` widened by
    ``MASS_FREQUENCY_TOLERANCE`` (1 %, the tolerance between a given mass and a given first
    frequency in ``[bridge]``); nothing to check without that range."""
    if bounds.first_frequency_hz is None:
        return
    lo, hi = bounds.first_frequency_hz
    slow, fast = (b.first_frequency_hz for b in corner_bridges(bounds, bridge))
    tol = MASS_FREQUENCY_TOLERANCE
    if slow < lo * (1 - tol) or fast > hi * (1 + tol):
        raise InputError(
            _field(FIRST_FREQUENCY),
            [lo, hi],
            f"a range containing f1 of every bound combination within {100 * tol:g} % "
            f"(the bounds give {slow:.4g} … {fast:.4g} Hz)",
            "narrow the mass or stiffness bounds, or state the range of n0 they imply",
        )
