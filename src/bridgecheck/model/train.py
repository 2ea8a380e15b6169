"""Trains: axle positions and static axle loads, optionally built from 10-DOF rail vehicles.

Conventions
-----------
- ``positions_m[j]`` is the distance of axle j *behind the first axle* [m]; ``positions_m[0] == 0``
  and positions strictly increase (axle 0 enters the bridge first).
- ``loads_n[j]`` is the static axle load [N], downward positive.
- A :class:`Vehicle` is a planar (2-D) rail car as in the paper's §2.4 and Table 2: a car body
  (bounce, pitch), two bogies (bounce, pitch) and four wheelsets (bounce) — 10 DOF. Its
  suspension values are for the *whole car cross-section*, i.e. both sides summed: the primary
  spring ``k_p`` is per wheelset (two axle-box sides), the secondary ``k_s`` per bogie (two sides).
  Data files give per-side values and the loader doubles them.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np
from numpy.typing import NDArray

from bridgecheck.errors import InputError
from bridgecheck.model import validate as v
from bridgecheck.units import GRAVITY_M_S2, n_to_kn

CONFIDENCE_TAGS = ("H", "M", "L")


@dataclass(frozen=True)
class Vehicle:
    """A 10-DOF planar rail car (paper §2.4, Table 2).

    Attributes (SI; suspension values summed over both sides):
        name: vehicle type name.
        length_m: length over couplers L_V [m].
        bogie_spacing_m: distance between bogie pivots 2·l_c [m].
        wheelbase_m: axle spacing within a bogie 2·l_w [m].
        front_overhang_m: car front to its first axle [m]; ``None`` → symmetric car.
        body_mass_kg, body_pitch_inertia_kgm2: car body.
        bogie_mass_kg, bogie_pitch_inertia_kgm2: one bogie frame.
        wheelset_mass_kg: one wheelset.
        primary_stiffness_n_per_m, primary_damping_ns_per_m: per wheelset (both sides).
        secondary_stiffness_n_per_m, secondary_damping_ns_per_m: per bogie (both sides).
    """

    name: str
    length_m: float
    bogie_spacing_m: float
    wheelbase_m: float
    body_mass_kg: float
    body_pitch_inertia_kgm2: float
    bogie_mass_kg: float
    bogie_pitch_inertia_kgm2: float
    wheelset_mass_kg: float
    primary_stiffness_n_per_m: float
    primary_damping_ns_per_m: float
    secondary_stiffness_n_per_m: float
    secondary_damping_ns_per_m: float
    front_overhang_m: float | None = None

    def __post_init__(self) -> None:
        f = f"vehicle[{self.name}]"
        for name in (
            "length_m",
            "bogie_spacing_m",
            "wheelbase_m",
            "body_mass_kg",
            "body_pitch_inertia_kgm2",
            "bogie_mass_kg",
            "bogie_pitch_inertia_kgm2",
            "wheelset_mass_kg",
            "primary_stiffness_n_per_m",
            "secondary_stiffness_n_per_m",
        ):
            v.positive(f"{f}.{name}", getattr(self, name))
        for name in ("primary_damping_ns_per_m", "secondary_damping_ns_per_m"):
            v.non_negative(f"{f}.{name}", getattr(self, name))
        if self.wheelbase_m >= self.bogie_spacing_m:
            raise InputError(
                f"{f}.wheelbase_m",
                self.wheelbase_m,
                f"less than bogie_spacing_m = {self.bogie_spacing_m:g} m",
            )
        span = self.bogie_spacing_m + self.wheelbase_m
        if span > self.length_m + 1e-9:
            raise InputError(
                f"{f}.length_m",
                self.length_m,
                f"at least bogie_spacing_m + wheelbase_m = {span:g} m",
            )
        o = self.overhang_m
        if o < 0 or o + span > self.length_m + 1e-9:
            raise InputError(
                f"{f}.front_overhang_m",
                self.front_overhang_m,
                f"a number in [0, {self.length_m - span:g}] m",
            )

    @property
    def overhang_m(self) -> float:
        """Car front to first axle [m]."""
        if self.front_overhang_m is not None:
            return float(self.front_overhang_m)
        return 0.5 * (self.length_m - self.bogie_spacing_m - self.wheelbase_m)

    @property
    def total_mass_kg(self) -> float:
        """Body + 2 bogies + 4 wheelsets [kg]."""
        return self.body_mass_kg + 2.0 * self.bogie_mass_kg + 4.0 * self.wheelset_mass_kg

    @property
    def axle_offsets_m(self) -> NDArray[np.float64]:
        """Positions of the four axles behind the car front [m] (front bogie first)."""
        o, s, w = self.overhang_m, self.bogie_spacing_m, self.wheelbase_m
        return np.array([o, o + w, o + s, o + s + w])

    @property
    def static_axle_load_n(self) -> float:
        """Static load of each axle, total mass × g / 4 (body centred between bogies) [N]."""
        return self.total_mass_kg * GRAVITY_M_S2 / 4.0

    def scaled_mass(self, factor: float) -> Vehicle:
        """The same car with every mass and inertia multiplied by ``factor`` (paper Table 4)."""
        return replace(
            self,
            body_mass_kg=self.body_mass_kg * factor,
            body_pitch_inertia_kgm2=self.body_pitch_inertia_kgm2 * factor,
            bogie_mass_kg=self.bogie_mass_kg * factor,
            bogie_pitch_inertia_kgm2=self.bogie_pitch_inertia_kgm2 * factor,
            wheelset_mass_kg=self.wheelset_mass_kg * factor,
        )


@dataclass(frozen=True)
class AxleSuspension:
    """Per-axle parameters of the sprung-mass model (paper §2.3, eq. (8)–(12)).

    Arrays, one entry per axle: unsprung (wheel) mass M1, sprung mass M2, spring k1, damper c1.
    """

    unsprung_kg: NDArray[np.float64]
    sprung_kg: NDArray[np.float64]
    stiffness_n_per_m: NDArray[np.float64]
    damping_ns_per_m: NDArray[np.float64]


@dataclass(frozen=True)
class Train:
    """A train: ordered axles with static loads, optionally the vehicles that carry them.

    Attributes:
        name: library or user name.
        axle_positions_m: distance of each axle behind the first [m], strictly increasing, first 0.
        axle_loads_n: static axle loads [N].
        characteristic_length_m: regular spacing L_V used for resonance speeds (paper eq. (15)):
            car length for conventional trains, D for HSLM-A; ``None`` if the train has none.
        vehicles: the cars front to back (empty for trains given only as axle lists).
        axle_car: for each axle, the index of its car in ``vehicles`` (−1 when there are none).
        kind: ``"hslm-a"``, ``"hslm-b"``, ``"real"``, ``"paper"`` or ``"user"``.
        source: citation of the data.
        confidence: H / M / L tag of the data (high / medium / low, as in the standards files).
        notes: caveats shown in reports.
    """

    name: str
    axle_positions_m: tuple[float, ...]
    axle_loads_n: tuple[float, ...]
    characteristic_length_m: float | None = None
    vehicles: tuple[Vehicle, ...] = ()
    axle_car: tuple[int, ...] = ()
    kind: str = "user"
    source: str = ""
    confidence: str = "M"
    notes: str = ""
    max_speed_kmh: float | None = None
    meta: dict[str, object] = field(default_factory=dict, compare=False, hash=False)

    def __post_init__(self) -> None:
        f = f"train[{self.name}]"
        p = self.axle_positions_m
        q = self.axle_loads_n
        if len(p) == 0:
            raise InputError(f"{f}.axles", "[]", "at least one axle")
        if len(p) != len(q):
            raise InputError(f"{f}.axle_loads", len(q), f"one load per axle ({len(p)} axles)")
        for j, x in enumerate(p):
            v.number(f"{f}.axle[{j}].position_m", x, unit="m")
        for j, w in enumerate(q):
            v.positive(
                f"{f}.axle[{j}].load",
                w,
                unit="N",
                maximum=1.0e6,
                hint_max="an axle load above 1000 kN; is the value in N where kN was meant?",
            )
        if abs(p[0]) > 1e-12:
            raise InputError(
                f"{f}.axle[0].position_m", p[0], "0 (positions are measured from the first axle)"
            )
        for j in range(1, len(p)):
            if not p[j] > p[j - 1] + 1e-9:
                raise InputError(
                    f"{f}.axle[{j}].position_m",
                    p[j],
                    f"greater than the previous axle's {p[j - 1]:g} m "
                    "(axles in order from the front, no two at one place)",
                )
        if self.characteristic_length_m is not None:
            v.positive(f"{f}.characteristic_length_m", self.characteristic_length_m, unit="m")
        if self.vehicles and len(self.axle_car) != len(p):
            raise InputError(
                f"{f}.axle_car", len(self.axle_car), f"one car index per axle ({len(p)})"
            )
        if self.confidence not in CONFIDENCE_TAGS:
            raise InputError(f"{f}.confidence", self.confidence, "one of H, M, L")

    # ------------------------------------------------------------------ construction
    @classmethod
    def from_axles(cls, name: str, positions_m: object, loads_n: object, **kw: Any) -> Train:
        """Build from any positions (shifted so that the first axle is at 0) and loads [N]."""
        v.string("train.name", name)
        try:
            pos = np.asarray(positions_m, dtype=float)
        except (TypeError, ValueError):
            raise InputError(
                f"train[{name}].positions_m", positions_m, "a sequence of numbers (m)"
            ) from None
        if pos.ndim > 1:
            raise InputError(
                f"train[{name}].positions_m",
                f"an array of shape {pos.shape}",
                "a 1-D sequence of axle positions (m)",
            )
        pos = pos.ravel()
        if pos.size == 0:
            raise InputError(f"train[{name}].axles", "[]", "at least one axle")
        try:
            loads = np.broadcast_to(np.asarray(loads_n, dtype=float), pos.shape)
        except (TypeError, ValueError):
            raise InputError(
                f"train[{name}].loads_n",
                loads_n,
                f"one number or one load per axle ({pos.size} axles) in N",
            ) from None
        return cls(
            name=name,
            axle_positions_m=tuple(float(x) for x in pos - pos[0]),
            axle_loads_n=tuple(float(x) for x in loads),
            **kw,
        )

    @classmethod
    def from_vehicles(
        cls, name: str, vehicles: list[Vehicle] | tuple[Vehicle, ...], **kw: Any
    ) -> Train:
        """Couple cars front to back (car k's front at the sum of the lengths before it)."""
        if not vehicles:
            raise InputError(f"train[{name}].cars", 0, "at least one car")
        pos: list[float] = []
        loads: list[float] = []
        car: list[int] = []
        front = 0.0
        for k, veh in enumerate(vehicles):
            for off in veh.axle_offsets_m:
                pos.append(front + float(off))
                loads.append(veh.static_axle_load_n)
                car.append(k)
            front += veh.length_m
        first = pos[0]
        return cls(
            name=name,
            axle_positions_m=tuple(x - first for x in pos),
            axle_loads_n=tuple(loads),
            vehicles=tuple(vehicles),
            axle_car=tuple(car),
            **kw,
        )

    # ------------------------------------------------------------------ views
    @property
    def positions_m(self) -> NDArray[np.float64]:
        """Axle positions behind the first axle [m] (array copy)."""
        return np.array(self.axle_positions_m, dtype=float)

    @property
    def loads_n(self) -> NDArray[np.float64]:
        """Static axle loads [N] (array copy)."""
        return np.array(self.axle_loads_n, dtype=float)

    @property
    def masses_kg(self) -> NDArray[np.float64]:
        """Axle masses load / g [kg], used by the moving-mass model."""
        return self.loads_n / GRAVITY_M_S2

    @property
    def n_axles(self) -> int:
        return len(self.axle_positions_m)

    @property
    def length_m(self) -> float:
        """First to last axle [m]."""
        return float(self.axle_positions_m[-1])

    @property
    def total_load_n(self) -> float:
        return float(sum(self.axle_loads_n))

    @property
    def has_vehicle_data(self) -> bool:
        """True when every axle belongs to a 10-DOF vehicle (sprung-mass and VBI possible)."""
        return bool(self.vehicles) and all(c >= 0 for c in self.axle_car)

    def car_axles(self, car: int) -> NDArray[np.int64]:
        """Indices of the axles of car ``car`` (front to back)."""
        return np.flatnonzero(np.asarray(self.axle_car) == car)

    def suspension(self) -> AxleSuspension:
        """Sprung-mass defaults per axle: M1 = wheelset, M2 = car mass/4 − wheelset,
        k1, c1 = primary suspension of one wheelset (both sides)."""
        if not self.has_vehicle_data:
            raise InputError(
                f"train[{self.name}].vehicles",
                "(none)",
                "a train with vehicle data (masses and suspension) for the "
                "sprung-mass and VBI models",
                "HSLM and axle-list trains carry loads only",
            )
        veh = [self.vehicles[c] for c in self.axle_car]
        m1 = np.array([x.wheelset_mass_kg for x in veh])
        m2 = np.array([x.total_mass_kg / 4.0 - x.wheelset_mass_kg for x in veh])
        k = np.array([x.primary_stiffness_n_per_m for x in veh])
        c = np.array([x.primary_damping_ns_per_m for x in veh])
        return AxleSuspension(m1, m2, k, c)

    # ------------------------------------------------------------------ transforms
    def mirrored(self) -> Train:
        """The train run backwards (last axle first)."""
        p = self.positions_m
        newp = (p[-1] - p)[::-1]
        cars = tuple(reversed(self.axle_car))
        veh = self.vehicles
        if veh:
            n = len(veh)
            cars = tuple(n - 1 - c for c in cars)
            veh = tuple(reversed(veh))
        return replace(
            self,
            name=f"{self.name} (reversed)",
            axle_positions_m=tuple(float(x) for x in newp),
            axle_loads_n=tuple(reversed(self.axle_loads_n)),
            vehicles=veh,
            axle_car=cars,
        )

    def scaled_loads(self, factor: float) -> Train:
        """The same axles with every load multiplied by ``factor`` (vehicle data dropped)."""
        v.positive("factor", factor)
        return replace(
            self,
            axle_loads_n=tuple(x * factor for x in self.axle_loads_n),
            vehicles=(),
            axle_car=(),
        )

    def summary(self) -> dict[str, object]:
        """Plain summary for tables and reports."""
        return {
            "name": self.name,
            "kind": self.kind,
            "axles": self.n_axles,
            "length_m": round(self.length_m, 4),
            "total_load_kn": round(n_to_kn(self.total_load_n), 3),
            "max_axle_load_kn": round(n_to_kn(max(self.axle_loads_n)), 3),
            "characteristic_length_m": self.characteristic_length_m,
            "cars": len(self.vehicles),
            "vehicle_data": self.has_vehicle_data,
            "confidence": self.confidence,
            "source": self.source,
        }


def is_close(a: float, b: float, tol: float = 1e-9) -> bool:
    return math.isclose(a, b, rel_tol=tol, abs_tol=tol)
