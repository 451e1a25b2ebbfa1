"""The case schema: every key of every TOML table of a case, declared once.

Each table is a typed model (pydantic): each key's type, unit, value in the ``paper`` preset
(the field's default) and in ``standard`` where that differs, allowed range, meaning and, for
keys that only some models read, which (``used_by``).  From these declarations come the checks
of ``resolve_case`` and of the model's constructors (``check_key``, with messages that name the
key, the value and what is allowed), the presets (``case.presets``), the key tables of
docs/case-format.md (``key_tables_markdown``) and the JSON Schema of case files
(``json_schema``, ``railcyc schema``).
"""

from __future__ import annotations

import json
import typing
from pathlib import Path
from typing import Any, Literal, Optional, Union

import annotated_types
from pydantic import BaseModel, ConfigDict, Field
from pydantic.fields import FieldInfo
from typing_extensions import Annotated

from ..errors import CaseError, check_bool, check_choice, check_count, check_finite_number

__all__ = [
    "CaseModel",
    "TABLES",
    "ARRAY_TABLES",
    "ENTRY_KINDS",
    "RAIL_KINDS",
    "WHEEL_KINDS",
    "check_key",
    "field_info",
    "json_schema",
    "json_schema_text",
    "SCHEMA_FILE",
    "key_tables_markdown",
    "array_tables_markdown",
]

_MISSING = object()


def key(
    paper: Any,
    *,
    standard: Any = _MISSING,
    unit: str = "",
    gt: Optional[float] = None,
    ge: Optional[float] = None,
    lt: Optional[float] = None,
    le: Optional[float] = None,
    note: str = "",
    preset_note: str = "",
    used_by: Optional[tuple[str, ...]] = None,
    meaning: str,
) -> Any:
    """One key: ``paper`` is its value in the paper preset (None: off unless given),
    ``standard`` its value in the standard preset where that differs; the range (``gt`` ...),
    ``note`` (what the range cannot say), ``used_by`` (the model choices that read it) and
    ``meaning`` go into the checks, the docs and the JSON Schema."""
    extra: dict[str, Any] = {"meaning": meaning}
    if unit:
        extra["unit"] = unit
    if note:
        extra["note"] = note
    if preset_note:
        extra["preset_note"] = preset_note
    if standard is not _MISSING:
        extra["standard"] = standard
    if used_by is not None:
        extra["used_by"] = list(used_by)
    if isinstance(paper, list):  # a fresh list for every case
        values = list(paper)
        return Field(
            default_factory=lambda: list(values),
            gt=gt,
            ge=ge,
            lt=lt,
            le=le,
            description=meaning,
            json_schema_extra=extra,
        )
    return Field(
        default=paper,
        gt=gt,
        ge=ge,
        lt=lt,
        le=le,
        description=meaning,
        json_schema_extra=extra,
    )


class _Table(BaseModel):
    # strict: a string is not a number, an integer not a bool; extra keys are refused
    # the validators are built on first use (``defer_build``): a run builds those of the tables
    # its case file holds, not all of them at import (0.2 s of start-up otherwise)
    model_config = ConfigDict(strict=True, extra="forbid", allow_inf_nan=False, defer_build=True)


NonNegative = Annotated[float, Field(ge=0.0)]
Positive = Annotated[float, Field(gt=0.0)]


class RunTable(_Table):
    """[run]"""

    speed_m_per_s: float = key(
        40.0,
        unit="m/s",
        ge=0.0,
        note="> 0 with FASTSIM",
        meaning="vehicle speed `V`",
    )
    duration_s: float = key(
        1.8,
        unit="s",
        ge=0.0,
        note="no upper limit",
        meaning="simulated time of `railcyc run` (`--duration` overrides it)",
    )
    time_step_s: float = key(
        2e-05,
        standard=9e-05,
        unit="s",
        gt=0.0,
        note="within 0.8 of the RK4 stability bound",
        meaning=(
            "the fixed RK4 step ([model.md](model.md) section 9); `standard`'s is the one"
            " its modes allow at 40 m/s (the creep forces' damping of a torsion mode bounds it;"
            " it gives way at lower speeds)"
        ),
    )
    time_step_auto: bool = key(
        True,
        preset_note="but `false` once you give `time_step_s`",
        meaning=(
            "let the step shrink, with a warning, where stability demands it; with "
            "`false` a step beyond the bound is refused, naming the bound and what sets "
            "it; the step used is in `summary.json`"
        ),
    )
    record_every: int = key(
        5,
        standard=1,
        ge=1,
        meaning=(
            'keep every k-th step in the outputs (the interval on each preset: "Outputs of a run")'
        ),
    )
    start_position_m: float = key(
        0.0,
        unit="m",
        meaning=(
            "the leading wheel's position on the ring at `t = 0` (`x = 0` is mid-bay, "
            "sleeper `j` at `(j + 1/2) bay_length_m`)"
        ),
    )
    start: Literal["quasi_static", "static", "rest"] = key(
        "static",
        standard="quasi_static",
        meaning=(
            '`"quasi_static"`: on the quasi-static trajectory, the static equilibrium\'s '
            "displacements (Newton, contact and gaps included) with the velocities `V "
            "dd_s/dx0` that carry them along with the vehicle (two more static solves), "
            "so the track and vehicle do not begin at rest under a load that moves; "
            '`"static"`: the same displacements with every velocity zero (the paper\'s '
            'start); `"rest"`: the undeformed state at rest ([model.md](model.md) section'
            " 9)"
        ),
    )
    gravity_m_per_s2: float = key(
        9.81,
        unit="m/s^2",
        ge=0.0,
        meaning=(
            "acts on every mass: rail, sleepers, vehicle; the wheel loads still add up to"
            " the axle load"
        ),
    )
    resource_limits: bool = key(
        True,
        meaning=(
            "refuse, before any work, a case whose estimated memory (the rail mode tables"
            " and the static start's matrices) exceeds 80 % of this machine's available "
            "memory (where the system reports it), naming `track.bays`, the rail modes "
            "and the estimate; and a run whose step the stability check cut ten times or "
            "more and that is then estimated to take over an hour; `false` runs them "
            "anyway (the long run still gets a warning with its estimate)"
        ),
    )


class TrackTable(_Table):
    """[track]"""

    bays: int = key(
        60,
        ge=1,
        meaning="sleeper bays on the ring, `N_b`; the ring is `L = bays * bay_length_m`",
    )
    bay_length_m: float = key(0.6, unit="m", gt=0.0, meaning="sleeper spacing `L_b`")
    rails: Literal[1, 2] = key(2, meaning="2: both rails; 1: the symmetric half-track (below)")
    rail_seat_half_distance_m: float = key(
        0.75,
        unit="m",
        gt=0.0,
        meaning="rail seats (and rail axes) at `y = +-` this from the track centre line",
    )
    rail_profile: Optional[Union[str, list[str]]] = key(
        None,
        note=(
            '`"60E1"` (built in), or the path of a `.prr` or two-column text file relative to '
            "the case file; one for both rails or `[left, right]`"
        ),
        meaning=(
            "the rail heads' transverse profile, for `railcyc geometry` only so far: every "
            "other command refuses it ([wheel-rail-geometry.md](wheel-rail-geometry.md))"
        ),
    )
    rail_inclination: Optional[Literal["1:20", "1:40", "none"]] = key(
        None,
        note='left out: `"1:40"`',
        meaning=(
            "the rails lean toward the track centre by this slope, `railcyc geometry` only "
            '(a profile file that is already inclined takes `"none"`)'
        ),
    )
    gauge_m: Optional[float] = key(
        None,
        unit="m",
        gt=1.0,
        lt=2.0,
        note="left out: 1.435",
        meaning=(
            "track gauge, between the rail heads' gauge faces 14 mm below the top of rail, "
            "`railcyc geometry` only"
        ),
    )


class RailTable(_Table):
    """[rail]"""

    youngs_modulus_pa: float = key(210000000000.0, unit="Pa", gt=0.0, meaning="`E`")
    poisson_ratio: float = key(0.3, gt=-1.0, lt=0.5, meaning="gives `G = E / (2 (1 + nu))`")
    shear_modulus_pa: Optional[float] = key(
        None,
        unit="Pa",
        gt=0.0,
        meaning="`G`; wins over `poisson_ratio`",
    )
    area_m2: float = key(0.00767, unit="m^2", gt=0.0, meaning="cross-section area `A`")
    mass_per_length_kg_per_m: float = key(60.2, unit="kg/m", gt=0.0, meaning="`m = rho A`")
    second_moment_vertical_m4: float = key(
        3.055e-05,
        unit="m^4",
        gt=0.0,
        meaning="second moment for vertical bending (about the horizontal axis)",
    )
    second_moment_lateral_m4: float = key(
        5.12e-06,
        unit="m^4",
        gt=0.0,
        meaning="second moment for lateral bending (about the vertical axis)",
    )
    shear_coefficient_vertical: float = key(
        0.4,
        gt=0.0,
        meaning="Timoshenko `kappa`, vertical bending",
    )
    shear_coefficient_lateral: float = key(
        0.4,
        gt=0.0,
        meaning="Timoshenko `kappa`, lateral bending",
    )
    torsion_constant_m4: float = key(
        2.2e-06,
        unit="m^4",
        gt=0.0,
        meaning="St Venant torsion constant `J`",
    )
    polar_moment_m4: float = key(
        3.567e-05,
        unit="m^4",
        gt=0.0,
        meaning="polar second moment `I_p` (rotary inertia in torsion `rho I_p`)",
    )
    foot_below_axis_m: float = key(
        0.081,
        unit="m",
        gt=0.0,
        meaning="rail foot, where the pad acts, below the axis",
    )
    head_above_axis_m: float = key(
        0.091,
        unit="m",
        gt=0.0,
        meaning="top of the head, where the wheel acts, above the axis",
    )
    crown_radius_m: float = key(
        0.3,
        unit="m",
        gt=0.0,
        meaning="rail head crown radius (Hertz contact)",
    )
    modal_damping_ratio: float = key(
        0.01,
        ge=0.0,
        lt=1.0,
        meaning="damping ratio of every rail mode",
    )
    modes_vertical: int = key(
        100,
        ge=0,
        meaning=(
            "vertical bending modes: the rigid mode plus pairs `n = 1 .. N/2` (100 gives "
            "101 modes); 0 leaves the direction out"
        ),
    )
    modes_lateral: int = key(100, ge=0, meaning="lateral bending modes, same rule")
    modes_torsion: int = key(100, ge=0, meaning="torsion modes, same rule")
    max_frequency_hz: Optional[float] = key(
        None,
        standard=2300.0,
        unit="Hz",
        gt=0.0,
        meaning=(
            "keep every pair below this frequency, in every direction, instead of the "
            "counts (use it to compare rings of different length)"
        ),
    )
    max_frequency_vertical_hz: Optional[float] = key(
        None,
        unit="Hz",
        gt=0.0,
        meaning=(
            "the vertical modes' own cut-off: wins over `max_frequency_hz` and "
            "`modes_vertical` for this direction"
        ),
    )
    max_frequency_lateral_hz: Optional[float] = key(
        None,
        standard=700.0,
        unit="Hz",
        gt=0.0,
        meaning="the lateral modes' own cut-off, same rule",
    )
    max_frequency_torsion_hz: Optional[float] = key(
        None,
        standard=550.0,
        unit="Hz",
        gt=0.0,
        meaning="the torsion modes' own cut-off, same rule",
    )
    shear_family: bool = key(
        False,
        meaning="also keep the thickness-shear partner of every kept bending harmonic",
    )
    residual_flexibility: bool = key(
        False,
        standard=True,
        meaning=(
            "add the truncated modes' static compliance R at the seats and the wheels' normal "
            "contact ([residual-flexibility.md](residual-flexibility.md)); the receptance "
            "then solves the assembled track (method 'direct')"
        ),
    )


class PadTable(_Table):
    """[pad]"""

    stiffness: list[NonNegative] = key(
        [40000000.0, 40000000.0, 300000000.0, 225000.0, 225000.0, 150000.0],
        unit="N/m and N m/rad",
        note="six values",
        meaning="diagonal of the pad stiffness `K_p`, per rail seat",
    )
    damping: list[NonNegative] = key(
        [10000.0, 10000.0, 30000.0, 0.0, 0.0, 0.0],
        unit="N s/m and N m s/rad",
        note="six values",
        meaning="diagonal of the pad damping `C_p`, per rail seat",
    )


class SleeperTable(_Table):
    """[sleeper]"""

    model: Literal["rigid", "flexible"] = key(
        "rigid",
        meaning=(
            "a rigid body, or Timoshenko finite elements bending vertically (rigid "
            "laterally, longitudinally and in yaw)"
        ),
    )
    mass_kg: float = key(294.0, unit="kg", gt=0.0, meaning="sleeper mass (both models)")
    bearing_area_m2: float = key(
        0.63,
        unit="m^2",
        gt=0.0,
        le=10.0,
        meaning=(
            "area through which the sleeper bears on the ballast (both models): the channel "
            "`ballast_pressure_pa` is the ballast force over it; 0.63 m^2 is the underside of "
            "a 2.6 m sleeper 0.24 m wide, the rectangle of `area_m2` and `second_moment_m4`"
        ),
    )
    roll_inertia_kg_m2: float = key(
        166.0,
        unit="kg m^2",
        gt=0.0,
        used_by=("rigid",),
        meaning="rigid sleeper: inertia about the track axis `x`, about its centre",
    )
    yaw_inertia_kg_m2: float = key(
        166.0,
        unit="kg m^2",
        gt=0.0,
        meaning="inertia about `z` (both models, with lateral dynamics)",
    )
    length_m: float = key(
        2.6,
        unit="m",
        gt=0.0,
        used_by=("flexible",),
        meaning="flexible only, as every key below: sleeper length",
    )
    youngs_modulus_pa: float = key(
        38000000000.0,
        unit="Pa",
        gt=0.0,
        used_by=("flexible",),
        meaning="`E` of the sleeper",
    )
    poisson_ratio: float = key(
        0.2,
        gt=-1.0,
        lt=0.5,
        used_by=("flexible",),
        meaning="gives `G = E / (2 (1 + nu))`",
    )
    area_m2: float = key(
        0.0452,
        unit="m^2",
        gt=0.0,
        used_by=("flexible",),
        meaning="uniform cross-section area (with `mass_kg` and `length_m` it gives the density)",
    )
    second_moment_m4: float = key(
        0.0001315,
        unit="m^4",
        gt=0.0,
        used_by=("flexible",),
        meaning="second moment for vertical bending",
    )
    shear_coefficient: float = key(
        0.845,
        gt=0.0,
        used_by=("flexible",),
        meaning=(
            "Timoshenko `kappa`; 0.845 is Cowper's `10 (1 + nu) / (12 + 11 nu)` for a "
            "rectangle at nu = 0.2: set it yourself when you change `poisson_ratio`"
        ),
    )
    elements: int = key(
        12,
        ge=1,
        used_by=("flexible",),
        meaning="equal beam elements along the sleeper; the rail seats need not be nodes",
    )
    modes: int = key(
        10,
        ge=1,
        note="at most the element model's degrees of freedom",
        used_by=("flexible",),
        meaning=(
            'bending modes kept, lowest first (with `bed = "springs"` they include the '
            "two rigid modes)"
        ),
    )
    bed: Literal["winkler", "springs"] = key(
        "winkler",
        used_by=("flexible",),
        meaning=(
            "ballast as a linear Winkler bed inside the modal model, or as unilateral "
            "springs at the nodes inside the zones (so that a flexible sleeper can have a"
            " gap)"
        ),
    )
    modal_damping_ratio: float = key(
        0.05,
        ge=0.0,
        lt=1.0,
        used_by=("flexible",),
        meaning=(
            'damping ratio of every sleeper mode; with `"winkler"` it stands for the '
            "ballast damping"
        ),
    )


class BallastTable(_Table):
    """[ballast]"""

    gap: list[GapEntry] = Field(default_factory=list, description="hanging sleepers")

    vertical_stiffness_n_per_m: float = key(
        100000000.0,
        unit="N/m",
        gt=0.0,
        meaning="vertical ballast stiffness; with a flexible sleeper, the total of its bed",
    )
    vertical_damping_n_s_per_m: float = key(
        120000.0,
        unit="N s/m",
        ge=0.0,
        meaning="vertical ballast damping (discrete supports)",
    )
    lateral_stiffness_n_per_m: float = key(
        40000000.0,
        unit="N/m",
        ge=0.0,
        meaning="lateral ballast stiffness (two rails)",
    )
    lateral_damping_n_s_per_m: float = key(
        40000.0,
        unit="N s/m",
        ge=0.0,
        meaning="lateral ballast damping",
    )
    longitudinal_stiffness_n_per_m: float = key(
        40000000.0,
        unit="N/m",
        ge=0.0,
        meaning="longitudinal ballast stiffness (two rails)",
    )
    longitudinal_damping_n_s_per_m: float = key(
        40000.0,
        unit="N s/m",
        ge=0.0,
        meaning="longitudinal ballast damping",
    )
    distribution: Literal["a", "b", "c", "d", "e", "f"] = key(
        "a",
        meaning=(
            "flexible sleepers: which parts of the sleeper the ballast supports, the zone"
            " types of [paper-case.md](paper-case.md); rigid sleepers ignore it"
        ),
    )
    zones_m: Optional[list[list[float]]] = key(
        None,
        unit="m from the sleeper centre",
        note=(
            "`[[start, end], ...]`, `0 <= start < end <= length_m / 2`, touching but not "
            "overlapping"
        ),
        meaning=(
            "flexible sleepers: your own supported zones on each half, mirrored onto the "
            "other; wins over `distribution`"
        ),
    )


class VehicleTable(_Table):
    """[vehicle]"""

    model: Literal["wheel", "quarter_car", "wheelset", "bogie", "car", "file"] = key(
        "wheelset",
        meaning=(
            "the vehicle; `wheel` and `quarter_car` put one such model on each rail; "
            "`car` is a car body on two bogie frames over four wheelsets; `file` reads "
            "the whole vehicle from `path`"
        ),
    )
    axle_load_n: float = key(
        200000.0,
        unit="N",
        gt=0.0,
        used_by=("wheel", "quarter_car", "wheelset", "bogie", "car"),
        meaning="the static wheel loads of an axle add up to it, with or without gravity",
    )
    wheel_radius_m: float = key(
        0.46,
        unit="m",
        gt=0.0,
        used_by=("wheel", "quarter_car", "wheelset", "bogie", "car"),
        meaning="rolling radius `R` (Hertz, wheel defects, spin)",
    )
    unsprung_mass_kg: float = key(
        1500.0,
        unit="kg",
        gt=0.0,
        used_by=("wheel", "quarter_car", "wheelset", "bogie", "car"),
        meaning="per wheelset (a `wheel` or `quarter_car` wheel has half)",
    )
    wheelset_roll_inertia_kg_m2: float = key(
        800.0,
        unit="kg m^2",
        gt=0.0,
        used_by=("wheelset", "bogie", "car"),
        meaning="wheelset and bogie: roll inertia",
    )
    wheelset_yaw_inertia_kg_m2: float = key(
        800.0,
        unit="kg m^2",
        gt=0.0,
        used_by=("wheelset", "bogie", "car"),
        meaning="wheelset and bogie: yaw inertia",
    )
    sprung_mass_kg: float = key(
        9444.0,
        unit="kg",
        gt=0.0,
        used_by=("quarter_car", "bogie"),
        meaning="per wheel: the quarter car's sprung mass; a bogie frame has four times it",
    )
    primary_stiffness_n_per_m: float = key(
        1200000.0,
        unit="N/m",
        ge=0.0,
        used_by=("quarter_car", "wheelset", "bogie", "car"),
        meaning="primary vertical stiffness, per wheel (axlebox)",
    )
    primary_damping_n_s_per_m: float = key(
        10000.0,
        unit="N s/m",
        ge=0.0,
        used_by=("quarter_car", "wheelset", "bogie", "car"),
        meaning="primary vertical damping, per axlebox",
    )
    primary_lateral_stiffness_n_per_m: float = key(
        6000000.0,
        unit="N/m",
        ge=0.0,
        used_by=("wheelset", "bogie", "car"),
        meaning="wheelset and bogie: lateral stiffness per axlebox, to the frame that runs at `V`",
    )
    primary_lateral_damping_n_s_per_m: float = key(
        5000.0,
        unit="N s/m",
        ge=0.0,
        used_by=("wheelset", "bogie", "car"),
        meaning="lateral damping per axlebox",
    )
    primary_longitudinal_stiffness_n_per_m: float = key(
        20000000.0,
        unit="N/m",
        ge=0.0,
        used_by=("wheelset", "bogie", "car"),
        meaning="longitudinal stiffness per axlebox (restrains yaw)",
    )
    primary_longitudinal_damping_n_s_per_m: float = key(
        5000.0,
        unit="N s/m",
        ge=0.0,
        used_by=("wheelset", "bogie", "car"),
        meaning="longitudinal damping per axlebox",
    )
    primary_half_spacing_m: float = key(
        1.0,
        unit="m",
        gt=0.0,
        used_by=("wheelset", "bogie", "car"),
        meaning="axleboxes at `y = +-` this",
    )
    yaw_angle_rad: float = key(
        0.0,
        unit="rad",
        ge=-0.1,
        le=0.1,
        used_by=("wheel", "quarter_car", "wheelset", "bogie", "car"),
        meaning=(
            "imposed angle of attack, held by the primary suspension; positive turns the "
            "heading to the left and gives `lateral_creepage = -yaw_angle_rad`"
        ),
    )
    traction_creepage: float = key(
        0.0,
        ge=-0.5,
        le=0.5,
        used_by=("wheel", "quarter_car", "wheelset", "bogie", "car"),
        meaning=(
            "`(Omega R - V) / V`: positive for traction, giving a forward force on the "
            "wheel; fastsim's `longitudinal_creepage` is its negative "
            "([model.md](model.md) section 7.1)"
        ),
    )
    wheelset_spacing_m: float = key(
        2.5,
        unit="m",
        gt=0.0,
        used_by=("bogie", "car"),
        meaning=(
            "bogie and car: the trailing wheelset of a bogie runs this far behind the "
            "leading one (the wheelbase); the leading wheelset's position is "
            "`run.start_position_m`"
        ),
    )
    car_body_mass_kg: float = key(
        32000.0,
        unit="kg",
        gt=0.0,
        used_by=("car",),
        meaning="car, as every key down to `car_length_m`: car body mass",
    )
    car_body_pitch_inertia_kg_m2: float = key(
        1970000.0,
        unit="kg m^2",
        gt=0.0,
        used_by=("car",),
        meaning="car body pitch inertia, about its centre",
    )
    car_body_roll_inertia_kg_m2: float = key(
        56800.0,
        unit="kg m^2",
        gt=0.0,
        used_by=("car",),
        meaning="car body roll inertia (two rails only)",
    )
    bogie_frame_mass_kg: float = key(
        2615.0,
        unit="kg",
        gt=0.0,
        used_by=("car",),
        meaning="mass of each bogie frame",
    )
    bogie_frame_pitch_inertia_kg_m2: float = key(
        1476.0,
        unit="kg m^2",
        gt=0.0,
        used_by=("car",),
        meaning="pitch inertia of each bogie frame",
    )
    bogie_frame_roll_inertia_kg_m2: float = key(
        1722.0,
        unit="kg m^2",
        gt=0.0,
        used_by=("car",),
        meaning="roll inertia of each bogie frame (two rails only)",
    )
    secondary_stiffness_n_per_m: float = key(
        430000.0,
        unit="N/m",
        ge=0.0,
        used_by=("car",),
        meaning="secondary vertical stiffness between a bogie and the body, per side",
    )
    secondary_damping_n_s_per_m: float = key(
        20000.0,
        unit="N s/m",
        ge=0.0,
        used_by=("car",),
        meaning="secondary vertical damping, per side",
    )
    secondary_half_spacing_m: float = key(
        1.0,
        unit="m",
        gt=0.0,
        used_by=("car",),
        meaning="secondary springs at `y = +-` this",
    )
    bogie_spacing_m: float = key(
        19.0,
        unit="m",
        gt=0.0,
        note="> `wheelset_spacing_m`, < the ring length minus `wheelset_spacing_m`",
        used_by=("car",),
        meaning="between the bogie centres",
    )
    car_length_m: float = key(
        25.0,
        unit="m",
        gt=0.0,
        note=">= `bogie_spacing_m + wheelset_spacing_m`",
        used_by=("car",),
        meaning=(
            "the car's length: only for the note when the ring is not one car long "
            "([trains.md](trains.md))"
        ),
    )
    wheel_profile: Optional[Union[str, list[str]]] = key(
        None,
        note=(
            '`"S1002"` (built in), or the path of a `.prw` or two-column text file relative to '
            "the case file; one for every wheel or a list, one per wheel"
        ),
        used_by=("wheelset", "bogie", "car"),
        meaning=(
            "the wheels' transverse profile, its taping line at the rolling radius "
            "`wheel_radius_m`, for `railcyc geometry` only so far: every other command "
            "refuses it ([wheel-rail-geometry.md](wheel-rail-geometry.md))"
        ),
    )
    flange_back_distance_m: Optional[float] = key(
        None,
        unit="m",
        gt=1.0,
        lt=2.0,
        note="left out: 1.360",
        used_by=("wheelset", "bogie", "car"),
        meaning=(
            "between the back faces of a wheelset's wheels; each taping line lies 70 mm "
            "outside its back face; `railcyc geometry` only"
        ),
    )
    path: Optional[str] = key(
        None,
        note="path of an `.npz`, relative to the case file",
        used_by=("file",),
        meaning=(
            '`model = "file"`: the vehicle\'s matrices and wheels (the arrays are listed '
            "in [trains.md](trains.md)); required with that model, and no other "
            "`[vehicle]` key is used"
        ),
    )


class ContactTable(_Table):
    """[contact]"""

    hertz_constant_n_per_m1_5: Union[Literal["auto"], Positive] = key(
        "auto",
        unit="N/m^1.5",
        meaning=(
            '`F_n = K_H delta^1.5`; `"auto"` computes it from Hertz theory (9.41e10 for the preset)'
        ),
    )
    friction_coefficient: float = key(0.3, ge=0.0, meaning="Coulomb friction `mu` in FASTSIM")
    tangential: Literal["fastsim", "none"] = key(
        "fastsim",
        meaning="tangential forces by FASTSIM, or none",
    )
    fastsim_grid: list[Annotated[int, Field(ge=1)]] = key(
        [20, 20],
        note="two integers: strips, elements",
        meaning="strips across the ellipse, elements along each strip",
    )
    traction_bound: Literal["parabolic", "elliptic"] = key(
        "parabolic",
        meaning="FASTSIM's traction bound: Kalker's parabolic pressure or the Hertz ellipsoid",
    )
    creep_max_frequency_hz: Optional[float] = key(
        None,
        standard=2500.0,
        unit="Hz",
        gt=0.0,
        meaning=(
            "the creep forces act on the rail modes up to this frequency only (every mode"
            " still carries the normal force); without it, on every mode. Above about `V "
            "/ a` (1 kHz at 40 m/s) the steady creep law no longer holds, and its damping"
            " on higher modes bounds the RK4 step ([model.md](model.md) section 7)"
        ),
    )


class OutputTable(_Table):
    """[output]"""

    format: Literal["npz", "netcdf"] = key(
        "npz",
        meaning="the series file: `series.npz` or `series.nc`",
    )
    sleeper_moment: Optional[list[list[float]]] = key(
        None,
        note="`[[sleeper, section_m], ...]`, section within `+-length_m / 2` of the centre",
        meaning=(
            "flexible sleepers: record the bending moment at these sections (nearest "
            "section of the model)"
        ),
    )
    ballast_force: Optional[list[int]] = key(
        None,
        note="`[sleeper, ...]`, indices 0 ... bays - 1",
        meaning="record the total vertical ballast force under these sleepers",
    )
    pad_force: Optional[list[int]] = key(
        None,
        note="`[sleeper, ...]`, indices 0 ... bays - 1",
        meaning="record the vertical pad force at both rail seats of these sleepers",
    )
    rail_bending: Optional[list[int]] = key(
        None,
        note="`[sleeper, ...]`, indices 0 ... bays - 1",
        meaning=(
            "record the rail's vertical bending moment and the bending stress at its foot and"
            " head over the seat of each of these sleepers and at the mid-span after it, on"
            " every rail"
        ),
    )
    vehicle: Optional[list[str]] = key(
        None,
        note=(
            "`[name, ...]`, coordinate names of the chosen vehicle (a wrong name is an error"
            " that lists them)"
        ),
        meaning=(
            "record these vehicle coordinates and their accelerations: channels `NAME_m` "
            "and `NAME_acceleration_m_per_s2` for a translation, `NAME_rad` and "
            "`NAME_acceleration_rad_per_s2` for a rotation (a name ending in `roll`, "
            "`pitch` or `yaw`)"
        ),
    )


class CorrugationTable(_Table):
    """[corrugation]"""

    iterations: int = key(
        4,
        ge=1,
        meaning=(
            "wear iterations after the settling laps (each one step of `scheme`: 4 laps "
            'with `"rk4"`, 1 with `"euler"`)'
        ),
    )
    passages_per_iteration: float = key(
        10000.0,
        gt=0.0,
        meaning=(
            "passages of the vehicle one iteration stands for: the step `dN` of the "
            '`scheme` in the passages (with `"euler"`, what its one simulated lap of wear'
            " is multiplied by)"
        ),
    )
    wear_coefficient_m3_per_j: float = key(
        6.8e-13,
        unit="m^3/J",
        ge=0.0,
        meaning=(
            "wear depth = coefficient x frictional work per unit area (the source is in "
            "[corrugation.md](corrugation.md))"
        ),
    )
    grid_spacing_m: float = key(
        0.0005,
        unit="m",
        gt=0.0,
        note="<= `min_wavelength_m` / 8",
        meaning=(
            "spacing of the wear grid (and of the rail profile the loop writes) along "
            "each rail's ring, rounded so that a whole number fits"
        ),
    )
    settle_laps: int = key(
        1,
        ge=0,
        meaning="laps run from the static start, without wear, before the first iteration",
    )
    min_wavelength_m: float = key(
        0.016,
        unit="m",
        gt=0.0,
        meaning=(
            "the shortest one-third-octave band reported; wear shorter than half of it is"
            " left out; a warning says when the highest vertical rail mode is below twice"
            " its passing frequency"
        ),
    )
    max_wavelength_m: float = key(
        0.2,
        unit="m",
        gt=0.0,
        note=">= `min_wavelength_m`, at most the ring length",
        meaning="the longest band reported",
    )
    speeds_m_per_s: list[Positive] = key(
        [],
        unit="m/s",
        note="all different",
        meaning=(
            "speeds to run, one loop each; empty: `run.speed_m_per_s`; `--speeds "
            "30,40,50` replaces it"
        ),
    )
    scheme: Literal["rk4", "euler"] = key(
        "rk4",
        meaning=(
            "the explicit Runge-Kutta scheme of each iteration's step in the passages: "
            '`"rk4"` the classical fourth-order one, one lap per stage (4 laps per '
            'iteration); `"euler"` first order, one lap per iteration (on the example '
            "study at 40 m/s its peak growth rate is 27 % low at the preset's 10^4 "
            "passages per iteration, RK4's 0.1 %, [corrugation.md](corrugation.md) "
            '"Convergence")'
        ),
    )


class SettlementTable(_Table):
    """[settlement]"""

    law: Literal["varandas", "guerin"] = key(
        "varandas",
        meaning=(
            'the settlement law ([settlement.md](settlement.md) "The laws"): Varandas\' law '
            "in the peak ballast force of each load cycle, with the history of the loads each "
            "support has seen; or a law of Guérin's form in the peak elastic deflection of "
            "the ballast"
        ),
    )
    iterations: int = key(
        4,
        ge=1,
        meaning=(
            "iterations after the settling laps, each written out as it completes: one step of "
            "`scheme` each, or with `step_tolerance_m` the adaptive steps its passages need"
        ),
    )
    passages_per_iteration: float = key(
        10000.0,
        gt=0.0,
        meaning=(
            "passages of the vehicle one iteration stands for (each axle passing is one load "
            "cycle of every support): the step, or with `step_tolerance_m` the longest step"
        ),
    )
    scheme: Literal["rk4", "euler"] = key(
        "rk4",
        meaning=('the explicit Runge-Kutta scheme of the step: `"rk4"` four stages, `"euler"` one'),
    )
    step_tolerance_m: Optional[float] = key(
        None,
        unit="m",
        gt=0.0,
        meaning=(
            'adaptive steps in the passages, with `scheme = "euler"`: the error of any '
            "support's gap that the steps of one iteration may add up to (a step is taken "
            "when its error estimate, half the "
            "difference between the law's flow under its loads at its start and at its end, "
            "is at most this times its share of `passages_per_iteration`); an iteration is "
            "then the output interval, `passages_per_iteration` the longest step. Left out: "
            "one step of `passages_per_iteration` per iteration "
            '([settlement.md](settlement.md) "The step in the passages")'
        ),
    )
    first_step_passages: Optional[float] = key(
        None,
        gt=0.0,
        meaning=(
            "with `step_tolerance_m`: the first step tried (left out: `passages_per_iteration`)"
        ),
    )
    min_step_passages: Optional[float] = key(
        None,
        gt=0.0,
        meaning=(
            "with `step_tolerance_m`: the shortest step; one this short is taken whatever its "
            "error estimate, and counted in `summary.json` (left out: 1 passage)"
        ),
    )
    settle_laps: int = key(
        1,
        ge=0,
        meaning=(
            "laps from the static start before the first measuring lap (the preset is what "
            '[settlement.md](settlement.md) "Laps to a stationary lap" measured)'
        ),
    )
    restage_laps: int = key(
        1,
        ge=0,
        meaning=(
            "laps run after each change of the gaps before the stage's measuring lap (each "
            "stage costs `restage_laps` + 1 laps; the preset is what "
            '[settlement.md](settlement.md) "Laps to a stationary lap" measured)'
        ),
    )
    varandas_alpha: float = key(
        0.6,
        ge=0.0,
        meaning=(
            "Varandas' load exponent: the settlement of a cycle grows as the load to the "
            "power `alpha + 1` (the preset is the open code ROSE's default, not checked "
            "against the paper: [settlement.md](settlement.md))"
        ),
    )
    varandas_beta: float = key(
        0.82,
        ge=0.0,
        lt=1.0,
        meaning=(
            "Varandas' memory exponent: the n-th cycle at a load settles by `n^-beta` of the "
            "first (ROSE's default)"
        ),
    )
    varandas_gamma_m: float = key(
        0.01,
        unit="m",
        ge=0.0,
        meaning=(
            "the settlement of `varandas_reference_cycles` cycles at "
            "`varandas_reference_force_n` on fresh ballast (ROSE's default)"
        ),
    )
    varandas_reference_force_n: float = key(
        50000.0,
        unit="N",
        gt=0.0,
        meaning=(
            "the reference load `F0`, per rail seat (the law sees each support's force as "
            "the force of one rail seat at its pressure; ROSE's default)"
        ),
    )
    varandas_reference_cycles: float = key(
        1000000.0,
        ge=1.0,
        meaning="the reference number of cycles `N0` (ROSE's default)",
    )
    varandas_levels: int = key(
        200,
        ge=1,
        meaning=(
            "force levels on which each support's load history is kept, up to twice the "
            "largest load of the first lap"
        ),
    )
    varandas_initial_cycles: float = key(
        0.0,
        ge=0.0,
        meaning=(
            "cycles the ballast has carried before the run, each at its support's load of "
            "the first lap (0: fresh ballast, as after tamping)"
        ),
    )
    guerin_rate_m_per_cycle: float = key(
        5.0e-8,
        unit="m",
        ge=0.0,
        meaning=(
            "settlement per load cycle at the reference deflection (**chosen** to settle "
            "the default track as Varandas' preset does, not a value from Guérin's paper: "
            "[settlement.md](settlement.md))"
        ),
    )
    guerin_reference_deflection_m: float = key(
        0.001,
        unit="m",
        gt=0.0,
        meaning="the deflection the rate is given at (**chosen**: a round value)",
    )
    guerin_exponent: float = key(
        1.0,
        ge=0.0,
        meaning="the power of the deflection (**chosen**, not a value from Guérin's paper)",
    )
    gap_threshold_m: float = key(
        0.002,
        unit="m",
        gt=0.0,
        meaning=("`summary.json` reports the passages until the largest gap first exceeds it"),
    )
    support: list["SupportFactorEntry"] = Field(
        default_factory=list, description="per-support coefficients"
    )


# Arrays of tables: their keys and types, and the docs' cells. The model checks the values
# (railcyc.model.excitation, the ballast and settlement models), whose defaults and ranges
# depend on the entry's kind, so a default and a range here are the docs' text.
# -------------------------------------------------------------------------------------------
def entry_key(
    json_type: Any, meaning: str, *, allowed: str, default: str = "-", kinds: str = "all"
) -> Any:
    """One key of an entry of an array of tables: its JSON type, its ``meaning``, the docs'
    ``allowed`` (unit / allowed) and ``default`` cells, and the ``kinds`` of entry that read it."""
    extra = {"type": json_type, "meaning": meaning, "allowed": allowed, "default_text": default}
    extra["kinds"] = kinds
    return Field(default=None, description=meaning, json_schema_extra=extra)


class GapEntry(_Table):
    """[[ballast.gap]]: one hanging sleeper."""

    sleeper: Any = entry_key(
        "integer",
        "which sleeper; sleeper `j` sits at `(j + 1/2) bay_length_m`",
        allowed="integer, 0 ... bays - 1",
    )
    gap_m: Any = entry_key(
        "number",
        "clearance between the sleeper and the ballast at the nominal position (nothing loaded,"
        " gravity off)",
        allowed="m, >= 0",
    )


class SupportFactorEntry(_Table):
    """[[settlement.support]]: a weak (or strong) spot."""

    sleeper: Any = entry_key("integer", "the sleeper", allowed="index 0 ... bays - 1")
    support: Any = entry_key(
        "integer",
        "the support; left out: every vertical support of the sleeper",
        allowed="index of one of the sleeper's vertical ballast supports (a rigid sleeper: 0 and"
        " 1 for its two rail seats; a flexible one on springs: its nodes in the zones, from one"
        " end)",
        default="all",
    )
    factor: Any = entry_key(
        "number", "the multiplier (0: ballast that does not settle)", allowed=">= 0"
    )


_PATH = "a path, relative to the case file"


#: The kinds of entry of [[excitation.rail]] and [[excitation.wheel]], and the kind an entry
#: without one takes (None: an entry must say which it is).
RAIL_KINDS = ("harmonic", "iso3095", "file")
WHEEL_KINDS = ("flat", "harmonic", "file")
ENTRY_KINDS: dict[tuple[str, str], tuple[tuple[str, ...], Optional[str]]] = {
    ("excitation", "rail"): (RAIL_KINDS, None),
    ("excitation", "wheel"): (WHEEL_KINDS, "flat"),
}


def _kinds_text(kinds: tuple) -> str:
    return ", ".join(f'`"{k}"`' for k in kinds)


class RailExcitationEntry(_Table):
    """[[excitation.rail]]: one rail irregularity."""

    kind: Any = entry_key(
        "string",
        "which profile (no default: a profile's keys mean nothing without its kind)",
        allowed=_kinds_text(RAIL_KINDS),
        default="required",
    )
    rail: Any = entry_key(
        ["integer", "string"],
        "the rail the entry acts on: 0 left, 1 right (in the direction of travel), or both alike",
        allowed='0, 1, `"both"` (0 only with `track.rails = 1`)',
        default='`"both"`',
    )
    wavelength_m: Any = entry_key(
        "number",
        "wavelength; moved to `L / round(L / lambda)` so that the ring holds a whole number,"
        " with a warning saying how far",
        allowed="m, > 0",
        default="0.0374",
        kinds="harmonic",
    )
    amplitude_m: Any = entry_key(
        "number",
        "amplitude `A` of `A sin(2 pi x / lambda + phase)`",
        allowed="m, >= 0",
        default="1.66e-6",
        kinds="harmonic",
    )
    phase_rad: Any = entry_key("number", "phase", allowed="rad", default="0.0", kinds="harmonic")
    seed: Any = entry_key(
        "integer",
        "seed of the random phases (the same seed gives the same profile)",
        allowed="integer >= 0",
        default="0",
        kinds="iso3095",
    )
    min_wavelength_m: Any = entry_key(
        "number",
        "leave out the bands with a nominal centre below this",
        allowed="m, > 0",
        kinds="iso3095",
    )
    max_wavelength_m: Any = entry_key(
        "number",
        "leave out the bands with a nominal centre above this",
        allowed="m, >= `min_wavelength_m`",
        kinds="iso3095",
    )
    components_per_band: Any = entry_key(
        "integer",
        "sine components per one-third-octave band",
        allowed="integer >= 1",
        default="- (every ring harmonic in the band)",
        kinds="iso3095",
    )
    path: Any = entry_key(
        "string",
        "two columns `x_m, z_m` (file format below)",
        allowed=_PATH,
        default="required",
        kinds="file",
    )


class WheelExcitationEntry(_Table):
    """[[excitation.wheel]]: one wheel defect."""

    kind: Any = entry_key(
        "string",
        "which defect",
        allowed=_kinds_text(WHEEL_KINDS),
        default=f'`"{ENTRY_KINDS[("excitation", "wheel")][1]}"`',
    )
    wheel: Any = entry_key(
        ["integer", "string"],
        'the wheel the entry acts on (wheels numbered as under "Channels" below), or every wheel'
        " alike",
        allowed='a wheel index 0 ... n_wheels - 1, `"all"`',
        default='`"all"`',
    )
    length_m: Any = entry_key(
        "number", "length of the flat", allowed="m, 0 < l < 2 pi R", default="0.05", kinds="flat"
    )
    depth_m: Any = entry_key(
        "number",
        "depth at its centre",
        allowed="m, 0 ... 0.01 R",
        default="0.0 (no flat)",
        kinds="flat",
    )
    position_m: Any = entry_key(
        "number",
        "rolled distance of the flat's centre",
        allowed="m",
        default="`pi R` (half a turn on)",
        kinds="flat",
    )
    order: Any = entry_key(
        "integer",
        "lobes per revolution (give this or `wavelength_m`)",
        allowed="integer >= 1",
        kinds="harmonic",
    )
    wavelength_m: Any = entry_key(
        "number",
        "wavelength along the tread, moved to a whole number per circumference with a warning",
        allowed="m, > 0",
        kinds="harmonic",
    )
    amplitude_m: Any = entry_key(
        "number",
        "amplitude `A` of `A cos(order s / R + phase)`",
        allowed="m, 0 ... 0.01 R",
        default="required",
        kinds="harmonic",
    )
    phase_rad: Any = entry_key("number", "phase", allowed="rad", default="0.0", kinds="harmonic")
    path: Any = entry_key(
        "string",
        "two columns `s_m, r_m` over the circumference",
        allowed=_PATH,
        default="required",
        kinds="file",
    )


class ExcitationTable(_Table):
    """[[excitation.rail]] and [[excitation.wheel]]"""

    rail: list[RailExcitationEntry] = Field(default_factory=list, description="rail irregularities")
    wheel: list[WheelExcitationEntry] = Field(default_factory=list, description="wheel defects")


#: The tables with keys of their own, in the order of docs/case-format.md.
TABLES: dict[str, type[_Table]] = {
    "run": RunTable,
    "track": TrackTable,
    "rail": RailTable,
    "pad": PadTable,
    "sleeper": SleeperTable,
    "ballast": BallastTable,
    "vehicle": VehicleTable,
    "contact": ContactTable,
    "output": OutputTable,
    "corrugation": CorrugationTable,
    "settlement": SettlementTable,
}
#: Arrays of tables: (table, key) -> the model of one entry.
ARRAY_TABLES: dict[tuple[str, str], type[_Table]] = {
    ("ballast", "gap"): GapEntry,
    ("settlement", "support"): SupportFactorEntry,
    ("excitation", "rail"): RailExcitationEntry,
    ("excitation", "wheel"): WheelExcitationEntry,
}


class CaseModel(_Table):
    """A whole case file (what the JSON Schema describes)."""

    model_config = ConfigDict(
        strict=True,
        extra="forbid",
        allow_inf_nan=False,
        defer_build=True,
        title="railcyc case file",
    )
    preset: Literal["standard", "paper"] = Field(
        default="standard",
        description="the parameter set every key left out is taken from",
    )
    run: RunTable = Field(default_factory=RunTable)
    track: TrackTable = Field(default_factory=TrackTable)
    rail: RailTable = Field(default_factory=RailTable)
    pad: PadTable = Field(default_factory=PadTable)
    sleeper: SleeperTable = Field(default_factory=SleeperTable)
    ballast: BallastTable = Field(default_factory=BallastTable)
    vehicle: VehicleTable = Field(default_factory=VehicleTable)
    contact: ContactTable = Field(default_factory=ContactTable)
    output: OutputTable = Field(default_factory=OutputTable)
    corrugation: CorrugationTable = Field(default_factory=CorrugationTable)
    settlement: SettlementTable = Field(default_factory=SettlementTable)
    excitation: ExcitationTable = Field(default_factory=ExcitationTable)


def field_info(table: str, key: str) -> FieldInfo:
    return TABLES[table].model_fields[key]


def choices(table: str, key: str) -> tuple:
    """The values a choice key (a ``Literal``) may take, in their declared order."""
    return typing.get_args(field_info(table, key).annotation)


def extra(table: str, key: str) -> dict:
    """The key's declaration beyond its type: meaning, unit, note, standard, used_by."""
    value = field_info(table, key).json_schema_extra
    return value if isinstance(value, dict) else {}


# -------------------------------------------------------------------------------------------
# The checks: one value against its declaration, with today's messages
# -------------------------------------------------------------------------------------------
def _bounds(metadata) -> dict:
    out: dict = {}
    for m in metadata:
        if isinstance(m, annotated_types.Gt):
            out.update(low=float(typing.cast(float, m.gt)), low_inclusive=False)
        elif isinstance(m, annotated_types.Ge):
            out.update(low=float(typing.cast(float, m.ge)), low_inclusive=True)
        elif isinstance(m, annotated_types.Lt):
            out.update(high=float(typing.cast(float, m.lt)), high_inclusive=False)
        elif isinstance(m, annotated_types.Le):
            out.update(high=float(typing.cast(float, m.le)), high_inclusive=True)
    return out


def _split(annotation) -> tuple[Any, list]:
    """(bare type, constraints) of an ``Annotated[...]`` annotation."""
    if typing.get_origin(annotation) is Annotated:
        base, *meta = typing.get_args(annotation)
        metadata = []
        for m in meta:
            metadata.extend(m.metadata if isinstance(m, FieldInfo) else [m])
        return base, metadata
    return annotation, []


def describe(annotation, metadata=()) -> str:
    """What a value of this declaration may be, in the words of the error messages."""
    base, inner = _split(annotation)
    metadata = [*metadata, *inner]
    origin = typing.get_origin(base)
    if origin is Union:
        options = [a for a in typing.get_args(base) if a is not type(None)]
        return " or ".join(describe(a, metadata if len(options) == 1 else ()) for a in options)
    if origin is Literal:
        listed = ", ".join(repr(a) for a in typing.get_args(base))
        return f"one of {listed}" if len(typing.get_args(base)) > 1 else listed
    if origin is list:
        (item,) = typing.get_args(base)
        plural = describe(item).replace("a finite number", "finite numbers")
        return f"a list of {plural.replace('a string', 'strings')}"
    if base is bool:
        return "true or false"
    if base is int:
        b = _bounds(metadata)
        return f"an integer >= {int(b.get('low', 0))}" + (
            f" and <= {int(b['high'])}" if "high" in b else ""
        )
    if base is float:
        b = _bounds(metadata)
        parts = []
        if "low" in b:
            parts.append(f"{'>=' if b['low_inclusive'] else '>'} {b['low']:g}")
        if "high" in b:
            parts.append(f"{'<=' if b['high_inclusive'] else '<'} {b['high']:g}")
        return "a finite number" + (" " + " and ".join(parts) if parts else "")
    if base is str:
        return "a string"
    return "a value"


def _check(name: str, annotation, metadata, value) -> Any:
    base, inner = _split(annotation)
    metadata = [*metadata, *inner]
    origin = typing.get_origin(base)
    if origin is Union:
        options = [a for a in typing.get_args(base) if a is not type(None)]
        if value is None and len(options) < len(typing.get_args(base)):
            return None
        for option in options:
            try:
                return _check(name, option, metadata if len(options) == 1 else (), value)
            except CaseError:
                continue
        raise CaseError(f"{name} = {value!r}: expected {describe(annotation, metadata)}")
    if origin is Literal:
        if isinstance(value, bool) and not any(isinstance(a, bool) for a in typing.get_args(base)):
            raise CaseError(f"{name} = {value!r}: expected {describe(base)}")
        return check_choice(name, value, typing.get_args(base))
    if origin is list:
        if not isinstance(value, list):
            raise CaseError(f"{name} = {value!r}: expected {describe(annotation, metadata)}")
        (item,) = typing.get_args(base)
        return [_check(f"{name}[{i}]", item, (), v) for i, v in enumerate(value)]
    if base is bool:
        return check_bool(name, value)
    if base is int:
        b = _bounds(metadata)
        return check_count(name, value, low=int(b.get("low", 0)), high=b.get("high"))
    if base is float:
        return check_finite_number(name, value, **_bounds(metadata))
    if base is str:
        if not isinstance(value, str):
            raise CaseError(f"{name} = {value!r}: expected a string")
        return value
    return value


def check_key(table: str, key: str, value: Any, name: Optional[str] = None) -> Any:
    """``value`` checked against the declaration of ``table.key``: returned (a number as float,
    a count as int), or a CaseError naming the key (or ``name``, for the same quantity given
    elsewhere, say in a vehicle file), the value and what is allowed."""
    info = field_info(table, key)
    return _check(name or f"{table}.{key}", info.annotation, info.metadata, value)


def allowed_text(table: str, key: str) -> str:
    """The "unit / allowed" column of docs/case-format.md: the unit, the range, the note."""
    info = field_info(table, key)
    more = extra(table, key)
    base = info.annotation
    if typing.get_origin(base) is Union and type(None) in typing.get_args(base):
        options = [a for a in typing.get_args(base) if a is not type(None)]
        if len(options) > 1:  # a name or a list of names: the note says which
            return ", ".join(p for p in (more.get("unit", ""), more.get("note", "")) if p)
        (base,) = options
    bare, inner = _split(base)
    origin = typing.get_origin(bare)
    parts = [more.get("unit", "")]
    if origin is Literal:
        parts = [", ".join(f"`{_toml(a)}`" for a in typing.get_args(bare))]
        if more.get("unit"):
            parts.append(more["unit"])
    elif origin is Union:  # "auto" or a number
        literal, number = typing.get_args(bare)
        parts = [
            " or ".join([*(f"`{_toml(a)}`" for a in typing.get_args(literal)), more["unit"]]),
            _range(_split(number)[1]),
        ]
    elif origin is list:
        (item,) = typing.get_args(bare)
        item_bare, item_meta = _split(item)
        rng = _range(item_meta, integer=item_bare is int)
        parts.append(f"each {rng}" if rng else "")
    elif bare is bool:
        parts = ["true or false"]
    elif bare is int:
        parts.append("integer " + _range([*info.metadata, *inner], integer=True))
    elif bare is float:
        parts.append(_range([*info.metadata, *inner]) or "any")
    parts.append(more.get("note", ""))
    return ", ".join(p for p in parts if p)


def _range(metadata, integer: bool = False) -> str:
    b = _bounds(metadata)
    fmt = (lambda v: str(int(v))) if integer else (lambda v: f"{v:g}")
    parts = []
    if "low" in b:
        parts.append(f"{'>=' if b['low_inclusive'] else '>'} {fmt(b['low'])}")
    if "high" in b:
        parts.append(f"{'<=' if b['high_inclusive'] else '<'} {fmt(b['high'])}")
    return " and ".join(parts)


def _toml(value: Any) -> str:
    """A value as a case file writes it."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, str):
        return f'"{value}"'
    if isinstance(value, float):
        if value == 0.0 or 1e-3 <= abs(value) < 1e4:
            return repr(value)
        mantissa, exponent = f"{value:.12e}".split("e")
        mantissa = mantissa.rstrip("0")
        mantissa = mantissa + "0" if mantissa.endswith(".") else mantissa
        return f"{mantissa}e{int(exponent)}"
    if isinstance(value, list):
        return "[" + ", ".join(_toml(v) for v in value) + "]"
    return str(value)


def preset_text(table: str, key: str) -> str:
    """The "preset" column: the paper value, and the standard one where it differs."""
    info = field_info(table, key)
    paper = info.get_default(call_default_factory=True)
    more = extra(table, key)
    text = "-" if paper is None else _toml(paper)
    if isinstance(paper, (bool, str)) or paper == []:
        text = f"`{text}`"
    if "preset_note" in more:
        text += f", {more['preset_note']}"
    if "standard" in more:
        standard = _toml(more["standard"])
        if isinstance(more["standard"], str):
            standard = f"`{standard}`"
        text += f" (`standard`: {standard})"
    return text


def keys_of(table: str) -> list[str]:
    """The keys of ``[table]``, in their order, without its arrays of tables."""
    return [k for k in TABLES[table].model_fields if (table, k) not in ARRAY_TABLES]


def array_tables_markdown() -> dict[str, str]:
    """The key table of each ``[[table.key]]`` of docs/case-format.md, as the schema declares
    it (with a "kind" column where the entry's kind decides which keys it reads)."""
    out = {}
    for (table, name), model in ARRAY_TABLES.items():
        cells = {k: typing.cast(dict, f.json_schema_extra) for k, f in model.model_fields.items()}
        by_kind = any(c["kinds"] != "all" for c in cells.values())
        head = ["key", *(["kind"] if by_kind else []), "default", "unit / allowed", "meaning"]
        lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
        for key_name, c in cells.items():
            row = [f"`{key_name}`", *([c["kinds"]] if by_kind else [])]
            row += [c["default_text"], c["allowed"], c["meaning"]]
            lines.append("| " + " | ".join(row) + " |")
        out[f"{table}.{name}"] = "\n".join(lines) + "\n"
    return out


def key_tables_markdown() -> dict[str, str]:
    """The key table of each ``[table]`` of docs/case-format.md, as the schema declares it."""
    out = {}
    for table in TABLES:
        lines = ["| key | preset | unit / allowed | meaning |", "|---|---|---|---|"]
        for name in keys_of(table):
            cells = (f"`{name}`", preset_text(table, name), allowed_text(table, name))
            lines.append(f"| {' | '.join(cells)} | {extra(table, name)['meaning']} |")
        out[table] = "\n".join(lines) + "\n"
    return out


#: The JSON Schema shipped in the package (``railcyc schema`` writes the same text).
SCHEMA_FILE = Path(__file__).with_name("case.schema.json")


def json_schema_text() -> str:
    """``json_schema()`` as the shipped file holds it."""
    return json.dumps(json_schema(), indent=1, sort_keys=False) + "\n"


def json_schema() -> dict:
    """The JSON Schema of a case file (draft 2020-12), for editors and TOML language servers:
    every table and key with its type, range, default (the ``paper`` preset's; the
    ``standard`` preset's, where it differs, under ``standard``) and meaning."""
    schema = CaseModel.model_json_schema()
    schema["$schema"] = "https://json-schema.org/draft/2020-12/schema"
    schema["description"] = (
        "A railcyc case (docs/case-format.md). Defaults are the paper preset's; the standard "
        "preset, which an empty case takes, differs where a key says `standard`."
    )
    return schema
