"""The paper's case built by hand for the solver tests (independent of the library data files,
so a data-file error cannot hide a solver error): §3.1 bridge and the Table 2 car, per-side
suspension values × 2 for the planar model."""

from bridgecheck.model.bridge import Bridge
from bridgecheck.model.train import Train, Vehicle


def paper_bridge(**kw) -> Bridge:
    return Bridge.from_parameters(
        span_m=32.0, E_Pa=3.55e10, I_m4=11.092, first_frequency_hz=4.898, damping_ratio=0.02, **kw
    )


def crh3_car(**kw) -> Vehicle:
    d = dict(
        name="CRH3",
        length_m=26.3,
        bogie_spacing_m=18.0,
        wheelbase_m=2.5,
        body_mass_kg=42400,
        body_pitch_inertia_kgm2=2.74e6,
        bogie_mass_kg=3400,
        bogie_pitch_inertia_kgm2=6800,
        wheelset_mass_kg=2200,
        primary_stiffness_n_per_m=2.08e6,
        primary_damping_ns_per_m=8e4,
        secondary_stiffness_n_per_m=0.8e6,
        secondary_damping_ns_per_m=9e4,
    )
    d.update(kw)
    return Vehicle(**d)


def crh3(n: int, **car_kw) -> Train:
    return Train.from_vehicles(f"CRH3x{n}", [crh3_car(**car_kw)] * n, characteristic_length_m=26.3)
