"""Assemble a resolved case into the arrays the Rust kernel takes (one dict, copied once).

case (validated dict) -> Model (rail basis, sleepers, pads, vehicle, contact) -> kernel spec
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass, field
from typing import Optional

import numpy as np

from ..case.checks import PROFILE_KEYS
from ..case.schema import check_key
from ..errors import CaseError, check_count, check_finite_number
from .contact_geometry import case_wheelsets, kernel_geometry_spec
from .excitation import WHEEL_DEFAULTS, profiles_for_vehicle
from .modal import W_Z, ModalBasis, rail_directions, rail_modal_basis, vertical_moment_shapes
from .rail import RailSection
from .residual import (
    BAND_BAYS,
    TAPER_BAYS,
    kernel_residual_spec,
    residual_moment_per_force,
    wrap_distance,
)
from .sleeper import apply_ballast_gaps, flexible_sleeper, rigid_sleeper
from .substructure import ModalSubstructure
from .vehicle import VehicleModel, build_vehicle, car_wheel_span_m, coordinate_unit

__all__ = [
    "Model",
    "build_model",
    "build_sleeper",
    "ModalResolutionWarning",
    "ballast_pressure_pa",
    "derived_channels",
]


class ModalResolutionWarning(UserWarning):
    """The rail's modes stop below a frequency the case's excitation drives: the answer is not
    converged in the modes.  The message names the key to raise."""


@dataclass
class Model:
    """Everything a run needs, as Python objects (see ``kernel_spec`` for the kernel's view)."""

    case: dict
    rail: RailSection
    basis: ModalBasis
    rails: int
    sleepers: list
    pad_stiffness: np.ndarray
    pad_damping: np.ndarray
    vehicle: VehicleModel
    contact: dict
    speed_m_per_s: float
    gravity_m_per_s2: float
    start_position_m: float
    rail_profiles: list
    wheel_profiles: list
    profile_notes: list
    vehicle_notes: list = field(default_factory=list)
    #: Record the force and the compression of every vertical unilateral support
    #: (``support_force_n``, ``support_compression_m``: (records, supports), the supports in
    #: ``vertical_supports`` order), for the settlement loop (docs/settlement.md).
    record_supports: bool = False
    #: What the kernel takes for ``rail.residual_flexibility`` (``residual_spec``), None
    #: without it: docs/residual-flexibility.md.
    residual: Optional[dict] = None
    #: Each wheel's contact geometry from the wheel and rail profiles
    #: (``contact_geometry.kernel_geometry_spec``), empty without profile keys:
    #: docs/wheel-rail-geometry.md, "In the dynamic model".
    contact_geometry: list = field(default_factory=list)

    def vertical_supports(self) -> list:
        """(sleeper, support index) of every vertical unilateral support, sleeper by sleeper."""
        out = []
        for j, s in enumerate(self.sleepers):
            sup = s.supports
            for k in np.flatnonzero((sup.direction == "vertical") & sup.unilateral):
                out.append((j, int(k)))
        return out

    @property
    def length_m(self) -> float:
        return self.basis.length_m

    @property
    def n_rail_modes(self) -> int:
        return self.basis.n_modes

    def rail_gravity_force(self) -> np.ndarray:
        """Modal force of the rail's weight per unit g: -m integral of Phi_z over the ring."""
        rigid = self.basis.harmonic == 0  # sine and cosine integrate to zero over the ring
        return np.where(
            rigid,
            -self.rail.mass_per_length_kg_per_m * self.length_m * self.basis.cos_coef[:, W_Z],
            0.0,
        )

    def kernel_spec(self, state=None, time_step_s=None, record_every=None) -> dict:
        run = self.case["run"]
        subs = []
        bay = self.case["track"]["bay_length_m"]
        for j, s in enumerate(self.sleepers):
            sup = s.supports
            n_q = s.n_q
            subs.append(
                {
                    "omega_rad_s": np.ascontiguousarray(s.omega_rad_s, dtype=float),
                    "damping_matrix": np.ascontiguousarray(s.damping_matrix, dtype=float),
                    "seat_x_m": np.ascontiguousarray(
                        (j + 0.5) * bay + s.seat_offset_x_m, dtype=float
                    ),
                    "seat_rail": np.ascontiguousarray(s.seat_rail, dtype=np.int64),
                    "seat_shapes": np.ascontiguousarray(s.seat_shapes, dtype=float),
                    "gravity_force": np.ascontiguousarray(s.gravity_force, dtype=float),
                    "support_compression": np.ascontiguousarray(
                        sup.compression_shapes.reshape(-1, n_q), dtype=float
                    ),
                    "support_stiffness_n_per_m": np.ascontiguousarray(sup.stiffness_n_per_m, float),
                    "support_damping_n_s_per_m": np.ascontiguousarray(sup.damping_n_s_per_m, float),
                    "support_gap_m": np.ascontiguousarray(sup.gap_m, dtype=float),
                    "support_unilateral": np.ascontiguousarray(sup.unilateral, dtype=float),
                }
            )
        v = self.vehicle
        n_dof = self.rails * self.n_rail_modes + sum(s.n_q for s in self.sleepers) + v.n
        if state is None:
            state = np.zeros(2 * n_dof)
        return {
            "rails": {
                "count": self.rails,
                "length_m": self.length_m,
                "harmonic": np.ascontiguousarray(self.basis.harmonic, dtype=np.int64),
                "cos_coef": np.ascontiguousarray(self.basis.cos_coef),
                "sin_coef": np.ascontiguousarray(self.basis.sin_coef),
                "omega_rad_s": np.ascontiguousarray(self.basis.omega_rad_s),
                "damping_ratio": np.ascontiguousarray(self.basis.damping_ratio),
                "gravity_force": self.rail_gravity_force(),
                "foot_below_axis_m": self.rail.foot_below_axis_m,
                "head_above_axis_m": self.rail.head_above_axis_m,
            },
            "substructures": subs,
            "pad": {"stiffness": self.pad_stiffness, "damping": self.pad_damping},
            "vehicle": {
                "mass": np.ascontiguousarray(v.mass, dtype=float),
                "damping": np.ascontiguousarray(v.damping, dtype=float),
                "stiffness": np.ascontiguousarray(v.stiffness, dtype=float),
                "static_force": v.static_force(self.gravity_m_per_s2),
                "wheel_rail": v.wheel_rail,
                "wheel_offset_x_m": v.wheel_offset_x_m,
                "wheel_attachment": np.ascontiguousarray(v.wheel_attachment, dtype=float),
                "yaw_angle_rad": v.yaw_angle_rad,
                "traction_creepage": v.traction_creepage,
            },
            "contact": self.contact,
            "speed_m_per_s": self.speed_m_per_s,
            "gravity_m_per_s2": self.gravity_m_per_s2,
            "start_position_m": self.start_position_m,
            "rail_profile": _profile_spec(self.rail_profiles),
            "wheel_profile": _profile_spec(self.wheel_profiles),
            "state": np.ascontiguousarray(state, dtype=float),
            "probes": probes(self)[0],
            **({} if self.residual is None else {"residual": self.residual}),
            **({"contact_geometry": self.contact_geometry} if self.contact_geometry else {}),
            "time_step_s": float(time_step_s if time_step_s is not None else run["time_step_s"]),
            "record_every": int(record_every if record_every is not None else run["record_every"]),
        }


def _profile_spec(profiles: list):
    """One profile table for every rail (wheel) when they share it, else one per rail (wheel)."""

    def one(p):
        return {"period_m": p.period_m, "samples": np.ascontiguousarray(p.samples_m, float)}

    if all(p is profiles[0] for p in profiles):
        return one(profiles[0])
    return [one(p) for p in profiles]


class TrainNoteWarning(UserWarning):
    """The ring stands for a train other than one of coupled cars (docs/trains.md)."""


def check_car_on_ring(vehicle: dict, length_m: float, bay_length_m: float) -> list:
    """The car's wheelsets must fit on the ring; a note when the ring is not one car long."""
    span = car_wheel_span_m(vehicle)
    if span >= length_m:
        bays = round(length_m / bay_length_m)
        raise CaseError(
            f"track.bays = {bays}: the ring of {length_m:g} m does not hold the car's wheelsets, "
            f"{span:g} m from first to last (bogie_spacing_m + wheelset_spacing_m): expected "
            f"at least {int(span // bay_length_m) + 1} bays of {bay_length_m:g} m"
        )
    car = float(vehicle["car_length_m"])
    if abs(length_m - car) <= bay_length_m:
        return []
    gap = length_m - car
    what = (
        f"cars {car:g} m long with {gap:g} m between one car's end and the next"
        if gap > 0
        else f"cars that overlap by {-gap:g} m (their wheelsets {length_m - span:g} m apart)"
    )
    note = (
        f"track: the ring is {length_m:g} m long and the car {car:g} m: the ring stands for an "
        f"infinite train of {what}, every car {length_m:g} m behind the one ahead"
    )
    warnings.warn(note, TrainNoteWarning, stacklevel=3)
    return [note]


def build_sleeper(case: dict, rails: int | None = None) -> ModalSubstructure:
    """The sleeper of a case (rigid or flexible), without gaps, with moment shapes at the
    sections that ``output.sleeper_moment`` asks for (and at the centre)."""
    s, b, t = case["sleeper"], case["ballast"], case["track"]
    rails = t["rails"] if rails is None else rails
    model = check_key("sleeper", "model", s["model"])
    ballast = {
        k: b[k]
        for k in (
            "vertical_stiffness_n_per_m",
            "vertical_damping_n_s_per_m",
            "lateral_stiffness_n_per_m",
            "lateral_damping_n_s_per_m",
            "longitudinal_stiffness_n_per_m",
            "longitudinal_damping_n_s_per_m",
        )
    }
    if model == "rigid":
        return rigid_sleeper(
            mass_kg=s["mass_kg"],
            roll_inertia_kg_m2=s["roll_inertia_kg_m2"],
            yaw_inertia_kg_m2=s["yaw_inertia_kg_m2"],
            rail_seat_half_distance_m=t["rail_seat_half_distance_m"],
            rails=rails,
            **ballast,
        )
    if rails == 1:
        raise CaseError(
            "sleeper.model = 'flexible' needs track.rails = 2 (the half-track takes "
            "rigid sleepers only)"
        )
    keys = (
        "length_m",
        "mass_kg",
        "youngs_modulus_pa",
        "poisson_ratio",
        "area_m2",
        "second_moment_m4",
        "shear_coefficient",
        "elements",
        "modes",
        "bed",
        "modal_damping_ratio",
        "yaw_inertia_kg_m2",
    )
    sections = sorted({0.0} | {float(p[1]) for p in moment_requests(case)})
    sleeper = flexible_sleeper(
        rail_seat_half_distance_m=t["rail_seat_half_distance_m"],
        moment_sections_m=sections,
        distribution=b["distribution"],
        zones_m=b.get("zones_m"),
        **{k: s[k] for k in keys},
        **ballast,
    )
    return sleeper


def moment_requests(case: dict) -> list:
    """``output.sleeper_moment`` as validated (sleeper, section_m) pairs."""
    requests = case["output"].get("sleeper_moment", [])
    bays = case["track"]["bays"]
    half = case["sleeper"]["length_m"] / 2.0
    if not isinstance(requests, list):
        raise CaseError(
            f"output.sleeper_moment = {requests!r}: expected a list of "
            "[sleeper index, section m] pairs"
        )
    pairs = []
    for i, pair in enumerate(requests):
        name = f"output.sleeper_moment[{i}]"
        if not (isinstance(pair, list) and len(pair) == 2):
            raise CaseError(f"{name} = {pair!r}: expected [sleeper index, section m]")
        j = check_count(f"{name} sleeper index", pair[0], low=0, high=bays - 1)
        s = check_finite_number(f"{name} section", pair[1], low=-half, high=half)
        pairs.append((j, s))
    if pairs and case["sleeper"]["model"] != "flexible":
        raise CaseError(
            "output.sleeper_moment needs sleeper.model = 'flexible' (a rigid "
            "sleeper has no bending moment)"
        )
    return pairs


def sleeper_list_output(case: dict, key: str) -> list:
    """``output.ballast_force`` / ``output.pad_force`` as validated sleeper indices."""
    value = case["output"].get(key, [])
    bays = case["track"]["bays"]
    if not isinstance(value, list):
        raise CaseError(f"output.{key} = {value!r}: expected a list of sleeper indices")
    return [check_count(f"output.{key}[{i}]", j, low=0, high=bays - 1) for i, j in enumerate(value)]


def rail_bending_sections(case: dict) -> list:
    """``output.rail_bending``, validated: ``(sleeper, x_m)`` of each rail section recorded, the
    seat of each listed sleeper then the mid-span after it."""
    sleepers = sleeper_list_output(case, "rail_bending")
    bay = case["track"]["bay_length_m"]
    return [(j, x) for j in sleepers for x in ((j + 0.5) * bay, (j + 1.0) * bay)]


def seat_layout(case: dict, sleepers: list) -> tuple[np.ndarray, np.ndarray]:
    """``(x_m, rail)`` of every seat, in the kernel's global seat order (sleeper by sleeper)."""
    bay = case["track"]["bay_length_m"]
    seat_x = np.concatenate(
        [(j + 0.5) * bay + np.asarray(s.seat_offset_x_m) for j, s in enumerate(sleepers)]
    )
    seat_rail = np.concatenate([np.asarray(s.seat_rail) for s in sleepers])
    return seat_x, seat_rail.astype(np.int64)


#: The hidden channel of the pad forces R's part of the rail moment reads (``derived_channels``
#: folds it into ``rail_moment_n_m`` and drops it).
_MOMENT_PADS = "_pad_forces_for_rail_moment"


def residual_moment_pads(model: "Model") -> tuple[list, np.ndarray]:
    """With R, the pad force components each recorded rail section needs for R's part of its
    moment: ``(probes, coefficients)``, ``coefficients`` (probes, sections * rails) in N m per
    N (or per N m), the sections and rails in ``rail_moment_n_m``'s order. The seats are those
    of the section's rail within R's reach; the components those R couples to the moment."""
    sections = rail_bending_sections(model.case)
    if model.residual is None or not sections:
        return [], np.zeros((0, len(sections) * model.rails))
    bay = model.case["track"]["bay_length_m"]
    seat_x, seat_rail = seat_layout(model.case, model.sleepers)
    reach = (BAND_BAYS + TAPER_BAYS) * bay
    z_foot = -model.rail.foot_below_axis_m
    probe_list: list[dict] = []
    columns: list[tuple[int, np.ndarray]] = []
    for s, (_, x) in enumerate(sections):
        for r in range(model.rails):
            seats = np.flatnonzero(seat_rail == r)
            d = wrap_distance(x - seat_x[seats], model.length_m)
            near = np.abs(d) < reach
            per_force = residual_moment_per_force(model.rail, model.basis, bay, d[near], z_foot)
            for seat, row in zip(seats[near], per_force):
                for component in np.flatnonzero(row != 0.0):
                    columns.append((s * model.rails + r, row[component]))
                    probe_list.append(
                        {"kind": "pad_force", "seat": int(seat), "component": int(component)}
                    )
    coefficients = np.zeros((len(probe_list), len(sections) * model.rails))
    for i, (column, value) in enumerate(columns):
        coefficients[i, column] = value
    return probe_list, coefficients


def residual_moment_of_heads(model: "Model", channels: dict) -> np.ndarray:
    """With R, its part of ``rail_moment_n_m`` (records, sections, rails) from the wheels'
    normal forces, which press each rail's head where its wheels stand (``contact_position_m``).
    The creep forces do not act through R, so they add nothing here."""
    sections = rail_bending_sections(model.case)
    normal, position = channels["normal_force_n"], channels["contact_position_m"]
    out = np.zeros((normal.shape[0], len(sections), model.rails))
    bay = model.case["track"]["bay_length_m"]
    reach = (BAND_BAYS + TAPER_BAYS) * bay
    z_head = model.rail.head_above_axis_m
    for s, (_, x) in enumerate(sections):
        for w, r in enumerate(model.vehicle.wheel_rail):
            d = wrap_distance(x - position[:, w], model.length_m)
            near = np.abs(d) < reach
            if near.any():
                per_force = residual_moment_per_force(model.rail, model.basis, bay, d[near], z_head)
                # the wheel presses the head down: the force on the rail is -N along z
                out[near, s, r] -= per_force[:, 2] * normal[near, w]
    return out


def probes(model: "Model") -> tuple[list, dict]:
    """Kernel probes for the outputs a case asks for, and how to split them into channels."""
    case = model.case
    probe_list: list[dict] = []
    layout: dict[str, tuple] = {}
    moments = moment_requests(case)
    if moments:
        start = len(probe_list)
        for j, s in moments:
            sub = model.sleepers[j]
            k = int(np.argmin(np.abs(sub.moment_sections_m - s)))
            probe_list.append(
                {
                    "kind": "sleeper_moment",
                    "sub": j,
                    "shape": np.ascontiguousarray(sub.moment_shapes[k], float),
                }
            )
        layout["sleeper_moment_n_m"] = (start, len(moments), None)
    ballast = sleeper_list_output(case, "ballast_force")
    if ballast:
        start = len(probe_list)
        for j in ballast:
            sub = model.sleepers[j]
            zeros = np.zeros(sub.n_q)
            bed = zeros if sub.bed_force_shape is None else sub.bed_force_shape
            rate = zeros if sub.bed_force_rate_shape is None else sub.bed_force_rate_shape
            probe_list.append(
                {
                    "kind": "ballast_force",
                    "sub": j,
                    "supports": np.asarray(sub.supports.indices("vertical"), np.int64),
                    "bed": np.ascontiguousarray(bed, float),
                    "bed_rate": np.ascontiguousarray(rate, float),
                }
            )
        layout["ballast_force_n"] = (start, len(ballast), None)
    pads = sleeper_list_output(case, "pad_force")
    if pads:
        start = len(probe_list)
        first_seat = np.cumsum([0] + [s.n_seats for s in model.sleepers])
        for j in pads:
            for seat in range(model.sleepers[j].n_seats):
                probe_list.append({"kind": "pad_force", "seat": int(first_seat[j] + seat)})
        layout["pad_force_n"] = (start, len(pads) * model.rails, (len(pads), model.rails))
    sections = rail_bending_sections(case)
    if sections:
        start = len(probe_list)
        shapes = vertical_moment_shapes(model.basis, model.rail, [x for _, x in sections])
        for shape in shapes:
            for r in range(model.rails):
                # the basis is one rail's; rail r's modes are its own block of the state
                probe_list.append(
                    {"kind": "rail_moment", "rail": r, "shape": np.ascontiguousarray(shape)}
                )
        layout["rail_moment_n_m"] = (
            start,
            len(sections) * model.rails,
            (len(sections), model.rails),
        )
        moment_pads, _ = residual_moment_pads(model)
        if moment_pads:
            layout[_MOMENT_PADS] = (len(probe_list), len(moment_pads), None)
            probe_list.extend(moment_pads)
    if model.record_supports:
        chosen = model.vertical_supports()
        start = len(probe_list)
        for j, k in chosen:
            zeros = np.zeros(model.sleepers[j].n_q)
            probe_list.append(
                {
                    "kind": "ballast_force",
                    "sub": j,
                    "supports": np.array([k], np.int64),
                    "bed": zeros,
                    "bed_rate": zeros,
                }
            )
        layout["support_force_n"] = (start, len(chosen), None)
        start = len(probe_list)
        for j, k in chosen:
            # the kernel's linear probe shape . q: here the support's compression row
            shape = model.sleepers[j].supports.compression_shapes[k]
            probe_list.append(
                {"kind": "sleeper_moment", "sub": j, "shape": np.ascontiguousarray(shape, float)}
            )
        layout["support_compression_m"] = (start, len(chosen), None)
    # output.vehicle: each coordinate and its acceleration, one channel each
    coordinates = model.vehicle.coordinates
    for i in vehicle_outputs(case, model.vehicle):
        name, unit = coordinates[i], coordinate_unit(coordinates[i])
        for kind, channel in (
            ("vehicle_displacement", f"{name}_{unit}"),
            ("vehicle_acceleration", f"{name}_acceleration_{unit}_per_s2"),
        ):
            layout[channel] = (len(probe_list), 1, ())
            probe_list.append({"kind": kind, "coordinate": int(i)})
    return probe_list, layout


def ballast_pressure_pa(ballast_force_n, bearing_area_m2: float):
    """The mean sleeper-ballast contact pressure (Pa, compressive positive): the ballast force
    under a sleeper over the area it bears on (``sleeper.bearing_area_m2``)."""
    return np.asarray(ballast_force_n, dtype=float) / float(bearing_area_m2)


def derived_channels(model: "Model", channels: dict) -> dict:
    """The channels computed from recorded ones, added to ``channels`` (one chunk's records):
    ``y_over_q`` from the track forces (with the profiles), ``ballast_pressure_pa`` from
    ``ballast_force_n``, the rail's foot and head stresses from ``rail_moment_n_m``."""
    if "track_lateral_force_n" in channels:
        y, q = channels["track_lateral_force_n"], channels["track_vertical_force_n"]
        channels["y_over_q"] = np.divide(y, q, out=np.zeros_like(y), where=q > 0.0)
    if "ballast_force_n" in channels:
        area = model.case["sleeper"]["bearing_area_m2"]
        channels["ballast_pressure_pa"] = ballast_pressure_pa(channels["ballast_force_n"], area)
    if model.residual is not None and "rail_moment_n_m" in channels:
        # R's part: the pads near each section and the wheels' normal forces through R
        _, coefficients = residual_moment_pads(model)
        pads = channels.pop(_MOMENT_PADS)
        moment = channels["rail_moment_n_m"]
        channels["rail_moment_n_m"] = (
            moment
            + (pads @ coefficients).reshape(moment.shape)
            + residual_moment_of_heads(model, channels)
        )
    if "rail_moment_n_m" in channels:
        foot, head = model.rail.bending_stress_pa(channels["rail_moment_n_m"])
        channels["rail_foot_stress_pa"], channels["rail_head_stress_pa"] = foot, head
    return channels


def _diag6(name: str, values) -> np.ndarray:
    if not isinstance(values, list) or len(values) != 6:
        raise CaseError(
            f"{name} = {values!r}: expected 6 numbers (x, y, z translations, then "
            "rotations about x, y, z)"
        )
    table, key = name.split(".")
    return np.diag(check_key(table, key, values))


def residual_spec(case, rail, basis, sleepers, pad_stiffness, pad_damping) -> Optional[dict]:
    """What the kernel takes for ``rail.residual_flexibility`` (None without it), the seats
    in the kernel's global order: docs/residual-flexibility.md."""
    if not rail.residual_flexibility:
        return None
    seat_x, seat_rail = seat_layout(case, sleepers)
    bay = case["track"]["bay_length_m"]
    return kernel_residual_spec(rail, basis, bay, seat_x, seat_rail, pad_stiffness, pad_damping)


def build_model(case: dict, substructures=None) -> Model:
    """Validate every value the run uses and build the model; no time stepping happens here.

    ``substructures``, when given, replaces the case's sleepers: a list of ``ModalSubstructure``
    (one per bay, the j-th centred at ``(j + 1/2) bay_length_m``, its seats at their offsets from
    there), for parts computed elsewhere (coupled sleepers, a slab, a bridge span).
    """
    geometry = contact_geometry_spec(case)
    run, track, contact = case["run"], case["track"], case["contact"]
    rail = RailSection(**case["rail"])
    rails = track["rails"]
    reach = BAND_BAYS + TAPER_BAYS
    if rail.residual_flexibility and track["bays"] <= 2 * reach:
        # R is tabulated over distances up to half the ring (railcyc.model.residual)
        raise CaseError(
            f"track.bays = {track['bays']}: expected more than {2 * reach:g} with "
            f"rail.residual_flexibility = true (R reaches {reach:g} bays either side of a load "
            "and must stay within half the ring; the standard preset has it, so a shorter "
            "ring needs rail.residual_flexibility = false)"
        )
    length = track["bays"] * track["bay_length_m"]
    basis = rail_modal_basis(rail, length, rail_directions(rails))
    # every [run] key against its declaration in the case schema
    for key in ("time_step_s", "record_every", "duration_s", "start"):
        check_key("run", key, run[key])
    speed = check_key("run", "speed_m_per_s", run["speed_m_per_s"])
    gravity = check_key("run", "gravity_m_per_s2", run["gravity_m_per_s2"])
    start = check_key("run", "start_position_m", run["start_position_m"])

    if substructures is None:
        sleeper = build_sleeper(case)
        sleepers = [sleeper] * track["bays"]
        gaps = case["ballast"].get("gap", [])
        if gaps:
            sleepers = apply_ballast_gaps(sleepers, gaps)
    else:
        sleepers = list(substructures)
        if len(sleepers) != track["bays"]:
            raise CaseError(
                f"substructures: {len(sleepers)} given, expected one per bay "
                f"(track.bays = {track['bays']})"
            )
        for j, sub in enumerate(sleepers):
            if not isinstance(sub, ModalSubstructure):
                raise CaseError(
                    f"substructures[{j}] = {type(sub).__name__}: expected a "
                    "railcyc.model.substructure.ModalSubstructure"
                )
            if np.any(sub.seat_rail >= rails):
                raise CaseError(
                    f"substructures[{j}].seat_rail = {sub.seat_rail.tolist()}: "
                    f"expected rail indices below track.rails = {rails}"
                )

    vehicle = build_vehicle(case["vehicle"], rails, track["rail_seat_half_distance_m"])
    vehicle_notes = []
    if case["vehicle"]["model"] == "car":
        vehicle_notes = check_car_on_ring(case["vehicle"], length, track["bay_length_m"])
    tangential = check_key("contact", "tangential", contact["tangential"])
    if rails == 1 and tangential != "none":
        raise CaseError(
            "contact.tangential = 'fastsim' is not available with track.rails = 1 "
            "(the half-track is vertical only): use 'none'"
        )
    if tangential == "fastsim" and speed <= 0.0:
        raise CaseError(
            f"run.speed_m_per_s = {speed!r}: expected > 0 with contact.tangential = "
            "'fastsim' (creepages divide by the speed)"
        )
    contact_spec = contact_settings(contact, rail, vehicle)
    rail_profiles, wheel_profiles = profiles_for_vehicle(case, vehicle.wheel_radius_m)
    vehicle_outputs(case, vehicle)
    check_modal_resolution(case, basis, speed, rail_profiles, wheel_profiles)
    check_key("output", "format", case["output"]["format"])
    moment_requests(case)
    rail_bending_sections(case)
    sleeper_list_output(case, "ballast_force")
    sleeper_list_output(case, "pad_force")
    pad_stiffness = _diag6("pad.stiffness", case["pad"]["stiffness"])
    pad_damping = _diag6("pad.damping", case["pad"]["damping"])
    return Model(
        case=case,
        rail=rail,
        basis=basis,
        rails=rails,
        sleepers=sleepers,
        pad_stiffness=pad_stiffness,
        pad_damping=pad_damping,
        vehicle=vehicle,
        contact=contact_spec,
        speed_m_per_s=speed,
        gravity_m_per_s2=gravity,
        start_position_m=start,
        rail_profiles=rail_profiles,
        wheel_profiles=wheel_profiles,
        profile_notes=_unique(
            note for p in list(rail_profiles) + list(wheel_profiles) for note in p.notes
        ),
        vehicle_notes=vehicle_notes,
        residual=residual_spec(case, rail, basis, sleepers, pad_stiffness, pad_damping),
        contact_geometry=geometry,
    )


def contact_geometry_spec(case: dict) -> list:
    """Every wheel's contact geometry for the kernel, in the kernel's wheel order, from the
    case's profile keys; empty without any (the cylindrical wheel on the crown).  Wheelsets
    on the same profiles share one table."""
    if all(case.get(table, {}).get(key) is None for table, key in PROFILE_KEYS):
        return []
    out: list = []
    tables: dict = {}
    for wheelset in case_wheelsets(case, "the dynamic model with profile keys"):
        key = (id(wheelset.wheel_left), id(wheelset.wheel_right))
        if key not in tables:
            tables[key] = kernel_geometry_spec(wheelset)
        out.extend(tables[key])
    return out


def _unique(items) -> list:
    return list(dict.fromkeys(items))


def vehicle_outputs(case: dict, vehicle: VehicleModel) -> list:
    """``output.vehicle`` as validated coordinate indices."""
    value = case["output"].get("vehicle", [])
    if not isinstance(value, list):
        raise CaseError(f"output.vehicle = {value!r}: expected a list of vehicle coordinate names")
    indices = []
    for i, name in enumerate(value):
        if name not in vehicle.coordinates:
            raise CaseError(
                f"output.vehicle[{i}] = {name!r}: expected a coordinate of vehicle.model = "
                f"{case['vehicle']['model']!r}: {', '.join(vehicle.coordinates)}"
            )
        indices.append(vehicle.coordinates.index(name))
    return indices


def check_modal_resolution(case, basis, speed_m_per_s, rail_profiles, wheel_profiles) -> list:
    """Warn (``ModalResolutionWarning``) for every excitation whose passing frequency lies above
    the highest vertical rail mode: a rail or wheel wavelength ``lambda`` passes at
    ``V / lambda``; a wheel flat of length ``l`` is an event of duration ``l / V``, resolved only
    by modes up to about ``V / l``.  Returns the messages."""
    vertical = basis.direction == "vertical"
    if speed_m_per_s <= 0.0 or not np.any(vertical):
        return []
    top_hz = float(basis.frequency_hz[vertical].max())
    # the key that sets the vertical modes (RailSection.cutoff_hz's order)
    raise_key = next(
        (
            f"rail.{key}"
            for key in ("max_frequency_vertical_hz", "max_frequency_hz")
            if case["rail"].get(key) is not None
        ),
        "rail.modes_vertical",
    )
    need = []  # (what, frequency Hz)
    rail_waves = [c.wavelength_m for p in rail_profiles for c in p.components]
    if rail_waves:
        need.append(
            (f"the rail's shortest wavelength {min(rail_waves) * 1e3:.4g} mm", min(rail_waves))
        )
    wheel_waves = [c.wavelength_m for p in wheel_profiles for c in p.components]
    if wheel_waves:
        need.append(
            (f"the wheel's shortest wavelength {min(wheel_waves) * 1e3:.4g} mm", min(wheel_waves))
        )
    for i, entry in enumerate(case["excitation"]["wheel"]):
        if entry.get("kind", WHEEL_DEFAULTS["kind"]) == "flat":
            length = float(entry.get("length_m", 0.05))
            need.append((f"excitation.wheel[{i}]: the flat of {length * 1e3:.4g} mm", length))
    messages = []
    for what, length_m in need:
        f_hz = speed_m_per_s / length_m
        if f_hz > top_hz:
            messages.append(
                f"{what} at {speed_m_per_s:g} m/s excites {f_hz:.0f} Hz, above the highest "
                f"vertical rail mode ({top_hz:.0f} Hz): raise {raise_key} to above {f_hz:.0f} Hz"
                if raise_key != "rail.modes_vertical"
                else f"{what} at {speed_m_per_s:g} m/s excites {f_hz:.0f} Hz, above the highest "
                f"vertical rail mode ({top_hz:.0f} Hz): raise {raise_key} (or set "
                f"rail.max_frequency_hz above {f_hz:.0f} Hz)"
            )
    import warnings

    for m in messages:
        warnings.warn(m, ModalResolutionWarning, stacklevel=3)
    return messages


def contact_settings(contact: dict, rail: RailSection, vehicle: VehicleModel) -> dict:
    """Hertz constant and reference ellipse at the static wheel load, FASTSIM settings."""
    from .contact import hertz

    wheel_load = vehicle.total_wheel_load_n / vehicle.n_wheels
    geometry = hertz(
        wheel_radius_m=float(vehicle.wheel_radius_m[0]),
        crown_radius_m=rail.crown_radius_m,
        youngs_modulus_pa=rail.youngs_modulus_pa,
        poisson_ratio=rail.poisson_ratio,
        normal_force_n=wheel_load,
    )
    k_h = check_key("contact", "hertz_constant_n_per_m1_5", contact["hertz_constant_n_per_m1_5"])
    if k_h == "auto":
        k_h = geometry["hertz_constant_n_per_m1_5"]
    grid = contact["fastsim_grid"]
    if not (isinstance(grid, list) and len(grid) == 2):
        raise CaseError(f"contact.fastsim_grid = {grid!r}: expected [strips, elements]")
    strips, elements = check_key("contact", "fastsim_grid", grid)
    return {
        "hertz_constant_n_per_m1_5": float(k_h),
        "reference_force_n": wheel_load,
        "semi_axis_rolling_ref_m": geometry["semi_axis_rolling_m"],
        "semi_axis_lateral_ref_m": geometry["semi_axis_lateral_m"],
        "tangential": contact["tangential"] == "fastsim",
        "fastsim_grid": (strips, elements),
        "traction_bound": check_key("contact", "traction_bound", contact["traction_bound"]),
        "shear_modulus_pa": rail.shear_modulus,
        "poisson_ratio": rail.poisson_ratio,
        "friction_coefficient": check_key(
            "contact", "friction_coefficient", contact["friction_coefficient"]
        ),
        # the rail modes the creep forces act on (docs/model.md section 7); none: every mode
        "creep_max_frequency_hz": math.inf
        if contact.get("creep_max_frequency_hz") is None
        else check_key("contact", "creep_max_frequency_hz", contact["creep_max_frequency_hz"]),
    }
