"""Preset cars: the Hitachi large-type straddle monorail car (docs/theory.md §6.3), every
value with its unit and provenance.  A preset gives the constructor arguments of a
:class:`~monoslip.model.vehicle.Car`, which builds it (``Car.hitachi_large``)."""

from __future__ import annotations

from ..foundation import validate as check
from .vehicle_parts import AirSpring, Body, Tyre

# No complete published parameter set of this car is available: the values are assumed,
# chosen to be representative of the type (docs/theory.md §6.3).
_A = "assumed (representative of the Hitachi large type; no published parameter set)"
#: every value of the Hitachi large-type car: name -> (value, unit, provenance)
HITACHI_LARGE = {
    "length": (15.0, "m", f"{_A}: car pitch 15.0 m"),
    "bogie_spacing": (9.6, "m", f"{_A}: bogie centres 9.6 m apart"),
    "wheelbase": (1.5, "m", f"{_A}: running-tyre wheelbase"),
    "running_tyre_x": (0.20, "m", f"{_A}: running tyres ±0.20 m lateral"),
    "air_spring_x": (0.9, "m", f"{_A}: air springs ±0.9 m lateral"),
    "air_spring_y": (0.9, "m", f"{_A}: air springs 0.9 m above the running surface"),
    "guide_tyre_z": (1.25, "m", f"{_A}: guide tyres ±1.25 m fore and aft of the bogie centre"),
    "guide_tyre_y": (-0.35, "m", f"{_A}: guide tyres 0.35 m below the running surface"),
    "stabilizing_tyre_y": (-1.10, "m", f"{_A}: stabilizing tyres 1.10 m below it"),
    "stabilizing_tyre_z": (0.0, "m", "assumed: one per side at the bogie centre"),
    "envelope_half_width": (0.425, "m", "assumed: Hitachi large-type beam envelope 0.85 m wide"),
    "envelope_depth": (1.6, "m", "assumed: beam envelope 1.6 m total depth"),
    "body_mass_AW0": (18000.0, "kg", f"{_A}: car body tare"),
    "passengers_AW2": (13800.0, "kg", f"{_A}: 230 passengers x 60 kg"),
    "standing_density_ratio_AW3": (
        1.5,
        "-",
        "assumed: crush load AW3 at 9 standing passengers/m^2 against 6/m^2 at AW2 "
        "(the usual AW2/AW3 densities of metro design loads), i.e. 1.5 x the AW2 passengers; "
        "no axle-load cap applied (AW3 is an overload check: 12.4 t per axle)",
    ),
    "body_roll_inertia_AW2": (4.5e4, "kg m^2", f"{_A}: at AW2"),
    "body_pitch_inertia_AW2": (6.0e5, "kg m^2", f"{_A}: at AW2"),
    "body_yaw_inertia_AW2": (6.0e5, "kg m^2", f"{_A}: at AW2"),
    "body_inertia_scaling": (1.0, "-", "assumed: body inertias scale with body mass off AW2"),
    "body_cg_y": (2.0, "m", f"{_A}: car-body CG 2.0 m above the running surface"),
    "bogie_mass": (5500.0, "kg", _A),
    "bogie_roll_inertia": (3.0e3, "kg m^2", _A),
    "bogie_pitch_inertia": (5.0e3, "kg m^2", _A),
    "bogie_yaw_inertia": (6.0e3, "kg m^2", _A),
    "bogie_cg_y": (0.2, "m", f"{_A}: bogie CG 0.2 m above the running surface"),
    "air_spring_k_vertical": (4.0e5, "N/m", f"{_A}: per spring"),
    "air_spring_c_vertical": (2.0e4, "N s/m", f"{_A}: per spring"),
    "air_spring_k_lateral": (1.5e5, "N/m", f"{_A}: per spring"),
    "air_spring_c_lateral": (1.5e4, "N s/m", f"{_A}: per spring"),
    "air_spring_k_longitudinal": (
        0.0,
        "N/m",
        "assumed 0: no longitudinal suspension value is available; surge couples only "
        "through this stiffness and couplers, so it is a free (zero-frequency) motion "
        "on a rigid track",
    ),
    "air_spring_c_longitudinal": (0.0, "N s/m", "assumed 0 (see air_spring_k_longitudinal)"),
    "running_tyre_k": (1.5e6, "N/m", _A),
    "running_tyre_c": (3.0e3, "N s/m", _A),
    "side_tyre_k": (1.0e6, "N/m", f"{_A}: guide and stabilizing tyres"),
    "side_tyre_c": (2.0e3, "N s/m", f"{_A}: guide and stabilizing tyres"),
    "side_tyre_preload": (1.0e4, "N", f"{_A}: guide and stabilizing pre-load 10 kN"),
}


def hitachi_large(load: str) -> dict:
    """Constructor arguments of the Hitachi large-type car at passenger load ``load``
    ({"AW0", "AW2", "AW3"}, see ``Car.hitachi_large``), ``provenance`` included."""
    check.choice("load", load, ("AW0", "AW2", "AW3"))
    P = {k: v[0] for k, v in HITACHI_LARGE.items()}
    prov = dict(HITACHI_LARGE)
    m_aw2 = P["body_mass_AW0"] + P["passengers_AW2"]
    if load == "AW0":
        m_body = P["body_mass_AW0"]
    elif load == "AW2":
        m_body = m_aw2
    else:
        m_body = P["body_mass_AW0"] + P["standing_density_ratio_AW3"] * P["passengers_AW2"]
    prov["body_mass"] = (
        m_body,
        "kg",
        {
            "AW0": "tare",
            "AW2": "tare + 230 x 60 kg",
            "AW3": "tare + 1.5 x 230 x 60 kg (9 instead of 6 standing passengers/m^2)",
        }[load],
    )
    scale = m_body / m_aw2
    body = Body(
        "body",
        m_body,
        (0.0, P["body_cg_y"], 0.0),
        roll_inertia=P["body_roll_inertia_AW2"] * scale,
        pitch_inertia=P["body_pitch_inertia_AW2"] * scale,
        yaw_inertia=P["body_yaw_inertia_AW2"] * scale,
    )
    half = 0.5 * P["bogie_spacing"]
    bogies = [
        Body(
            name,
            P["bogie_mass"],
            (0.0, P["bogie_cg_y"], zc),
            P["bogie_roll_inertia"],
            P["bogie_pitch_inertia"],
            P["bogie_yaw_inertia"],
        )
        for name, zc in (("bogie_front", half), ("bogie_rear", -half))
    ]
    springs, tyres = [], []
    for bi, zc in ((1, half), (2, -half)):
        springs += _air_springs(P, bi, zc)
        tyres += _tyres(P, bi, zc)
    return dict(
        bodies=(body, *bogies),
        air_springs=tuple(springs),
        tyres=tuple(tyres),
        length=P["length"],
        envelope_half_width=P["envelope_half_width"],
        envelope_depth=P["envelope_depth"],
        name=f"hitachi_large_{load}",
        provenance=prov,
    )


def _air_springs(P: dict, bi: int, zc: float) -> list[AirSpring]:
    """The two air springs (left, right) between the body and bogie ``bi`` at z = ``zc`` [m]."""
    return [
        AirSpring(
            bi,
            (side * P["air_spring_x"], P["air_spring_y"], zc),
            P["air_spring_k_vertical"],
            P["air_spring_c_vertical"],
            P["air_spring_k_lateral"],
            P["air_spring_c_lateral"],
            P["air_spring_k_longitudinal"],
            P["air_spring_c_longitudinal"],
        )
        for side in (1.0, -1.0)
    ]


def _tyres(P: dict, bi: int, zc: float) -> list[Tyre]:
    """The tyres of bogie ``bi`` at z = ``zc`` [m]: four running tyres on the running
    surface, four guide tyres and two stabilizing tyres on the sides of the beam envelope."""
    hw = P["envelope_half_width"]
    tyres = [
        Tyre(
            bi,
            "running",
            (side * P["running_tyre_x"], 0.0, zc + dz),
            P["running_tyre_k"],
            P["running_tyre_c"],
        )
        for dz in (0.5 * P["wheelbase"], -0.5 * P["wheelbase"])
        for side in (1.0, -1.0)
    ]
    side_tyre = dict(k=P["side_tyre_k"], c=P["side_tyre_c"], preload=P["side_tyre_preload"])
    tyres += [
        Tyre(bi, "guide", (side * hw, P["guide_tyre_y"], zc + dz), **side_tyre)
        for dz in (P["guide_tyre_z"], -P["guide_tyre_z"])
        for side in (1.0, -1.0)
    ]
    tyres += [
        Tyre(
            bi,
            "stabilizing",
            (side * hw, P["stabilizing_tyre_y"], zc + P["stabilizing_tyre_z"]),
            **side_tyre,
        )
        for side in (1.0, -1.0)
    ]
    return tyres
