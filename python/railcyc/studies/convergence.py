"""The quantities railcyc's validation compares across modal contents and against the
references of :mod:`railcyc.studies.references`: the static head response through the assembled
linear track, and the contact forces of a wheel passing a hanging sleeper.

docs/validation.md reports them; the tests hold them to their bars.
"""

from __future__ import annotations

import warnings
from typing import Optional, Sequence

import numpy as np

from railcyc.case import resolve_case
from railcyc.model import build_model
from railcyc.run.simulate import Simulation
from railcyc.studies.corrugation import accumulate_lap, lap_steps
from railcyc.studies.receptance import assemble_linear_track
from railcyc.studies.references import section_matrix

__all__ = [
    "GROWTH_CASE",
    "GROWTH_RESOLUTION",
    "POINT_PAD_CASE",
    "REFERENCE_MODELS",
    "hanging_sleeper_extremes",
    "hanging_sleeper_window",
    "highest_harmonics",
    "mean_creep_forces",
    "merge_tables",
    "modal_head_responses",
    "modes_only_standard",
    "reference_keys",
    "sleeper_passing_harmonics",
    "small_sinusoid_growth",
    "standard_bars",
]

#: the hanging-sleeper window's speed: the paper's 40 m/s
SPEED_M_PER_S = 40.0


def modal_head_responses(case: dict, loads) -> list:
    """The same through railcyc's assembled linear track (its rail modes), for every
    ``(x_load_m, force)`` of ``loads`` (one factorisation)."""
    import scipy.linalg

    track = assemble_linear_track(case)
    model, k, n_r = track["model"], track["stiffness"], track["n_rail_modes"]
    lu = scipy.linalg.lu_factor(k)
    out = []
    for x_load_m, force in loads:
        phi, _ = model.basis.shapes([x_load_m])
        a_modes = section_matrix(model.rail.head_above_axis_m) @ phi[0].T  # (6, n_r)
        f = np.zeros(k.shape[0])
        row, value = (1, 1.0e4) if force == "lateral" else (2, -1.0e5)
        f[:n_r] = a_modes[row] * value
        q = scipy.linalg.lu_solve(lu, f)[:n_r]
        motion = a_modes @ q
        out.append({"lateral_m": motion[1], "vertical_m": motion[2], "roll_rad": phi[0][:, 2] @ q})
    return out


def hanging_sleeper_extremes(user: dict) -> tuple:
    """Max and min contact force over the static load as the wheel passes a sleeper hanging
    1 mm above its ballast at 40 m/s, from two bays before to three after (the window of
    ``railcyc paper convergence``); static start five bays before the sleeper."""
    return hanging_sleeper_window(user)[0]["normal_force_n"]


def hanging_sleeper_window(user: dict) -> tuple:
    """The run of ``hanging_sleeper_extremes``: (max, min) over the static normal load of every
    force channel of wheel 0 in the window, and the time step the run took."""
    bays = user["track"]["bays"]
    bay_m = resolve_case(user)["track"]["bay_length_m"]
    j = bays // 2
    x_sleeper = (j + 0.5) * bay_m
    user = {k: dict(v) if isinstance(v, dict) else v for k, v in user.items()}
    user["run"] = {  # the run keys given (a step, record_every) over the window's
        "record_every": 5,
        **user.get("run", {}),
        "speed_m_per_s": SPEED_M_PER_S,
        "start_position_m": x_sleeper - 5 * bay_m,
    }
    user["ballast"] = {"gap": [{"sleeper": j, "gap_m": 1e-3}]}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)  # a shorter step for the larger bases
        sim = Simulation(resolve_case(user))
    out = sim.run(10 * bay_m / SPEED_M_PER_S)
    t = out["time_s"] - 5 * bay_m / SPEED_M_PER_S
    window = (t >= -2 * bay_m / SPEED_M_PER_S) & (t <= 3 * bay_m / SPEED_M_PER_S)
    static = float(sim.static_contact.normal_force_n[0])
    extremes = {}
    for channel in ("normal_force_n", "longitudinal_force_n", "lateral_force_n"):
        force = out[channel][window, 0] / static
        extremes[channel] = (float(force.max()), float(force.min()))
    return extremes, sim.time_step_s


def highest_harmonics(case_user: dict) -> dict:
    """The highest retained harmonic (wavenumber index) of the rail modes, per direction."""
    basis = build_model(resolve_case(case_user)).basis
    return {d: int(basis.harmonic[basis.direction == d].max()) for d in set(basis.direction)}


#: The smooth half-track of the sleeper-passing bar (docs/residual-flexibility.md,
#: "The accuracy bars"): 40 bays of 0.6 m, a pad of 200 MN/m and 28 kN s/m, a half sleeper
#: of 177.5 kg on 40 MN/m and 47 kN s/m (the half-track halves the sleeper's mass and its
#: ballast), a 592 kg wheel carrying 51.2 kN through a Hertz constant of 7.93e10 N/m^1.5,
#: 18 m/s, no rail damping.
POINT_PAD_CASE: dict = {
    "track": {"rails": 1, "bays": 40, "bay_length_m": 0.6},
    "pad": {
        "stiffness": [40e6, 40e6, 200e6, 225e3, 225e3, 150e3],
        "damping": [10e3, 10e3, 28e3, 0.0, 0.0, 0.0],
    },
    "sleeper": {"mass_kg": 355.0},
    "ballast": {"vertical_stiffness_n_per_m": 80e6, "vertical_damping_n_s_per_m": 94e3},
    "vehicle": {"model": "wheel", "unsprung_mass_kg": 1184.0, "axle_load_n": 102.4e3},
    "contact": {"hertz_constant_n_per_m1_5": 7.93e10},
    "rail": {"modal_damping_ratio": 0.0},
    "run": {"speed_m_per_s": 18.0, "start_position_m": 0.0, "record_every": 1},
}


def modes_only_standard(user: dict) -> dict:
    """``user`` on the standard preset's modes-only content before R (docs/validation.md,
    "Convergence of the standard preset"): every mode below 20 kHz (laterally below 4 kHz)
    unless the case gives counts or a cut-off of its own, no R, and the step of 1.8e-5 s those
    modes allowed (shortened where stability demands); a ``paper`` case is left as it is."""
    if user.get("preset", "standard") == "paper":
        return user
    rail = dict(user.get("rail", {}))
    if not any(k.startswith("modes_") for k in rail) and "max_frequency_hz" not in rail:
        rail["max_frequency_hz"] = 20000.0
        rail.setdefault("max_frequency_lateral_hz", 4000.0)
    rail.setdefault("residual_flexibility", False)
    run = {"time_step_s": 1.8e-5, "time_step_auto": True, "record_every": 5, **user.get("run", {})}
    return {**user, "rail": rail, "run": run}


def merge_tables(user: dict, over: dict) -> dict:
    """``user`` with the tables of ``over`` merged key by key over its own."""
    out = {k: dict(v) if isinstance(v, dict) else v for k, v in user.items()}
    for table, values in over.items():
        out[table] = {**out.get(table, {}), **values}
    return out


def _simulation(user: dict) -> Simulation:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)  # a shorter step for the larger bases
        return Simulation(resolve_case(user))


def sleeper_passing_harmonics(user: dict, bays: int = 11, from_m: float = 3.0) -> tuple:
    """Amplitudes (N) of the contact force's harmonics k = 1..8 of the bay over ``bays`` whole
    bays from ``from_m`` of travel, and the force's range over them (N), on wheel 0."""
    sim = _simulation(user)
    speed = sim.model.speed_m_per_s
    bay_m = sim.model.case["track"]["bay_length_m"]
    out = sim.run((from_m + bays * bay_m + 0.4) / speed)
    x = out["time_s"] * speed
    sel = (x >= from_m) & (x < from_m + bays * bay_m)
    xs, force = x[sel], out["normal_force_n"][sel, 0]
    amps = [2.0 * abs(np.mean(force * np.exp(-2j * np.pi * k * xs / bay_m))) for k in range(1, 9)]
    return [float(a) for a in amps], float(force.max() - force.min())


def mean_creep_forces(user: dict, duration_s: float = 0.1, from_s: float = 0.03) -> tuple:
    """The mean longitudinal and lateral creep forces (N) on wheel 0 after ``from_s``."""
    out = _simulation(user).run(duration_s)
    sel = out["time_s"] > from_s
    return tuple(float(out[c][sel, 0].mean()) for c in ("longitudinal_force_n", "lateral_force_n"))


#: dB per 10^6 passages of a growth rate per passage: 10^6 20 / ln 10
DB_PER_1E6 = 1e6 * 20.0 / np.log(10.0)


def small_sinusoid_growth(user: dict, cells: int = 36000) -> dict:
    """Small-amplitude corrugation growth (docs/corrugation.md, "Checks"): the rail sinusoids
    of ``user`` (its ``excitation.rail``, each a whole number of waves on the ring, small enough
    that every response is linear); after a lap to a stationary state, one lap with the wear
    accumulator on ``cells`` nodes gives per sinusoid the complex ratio Q of the work per area
    laid on rail 0 to the roughness (J/m^2 per m). The profile changes per passage by -k Q r
    (k the wear coefficient, ``corrugation.wear_coefficient_m3_per_j``), so the growth in dB
    per 10^6 passages is -k Re(Q) 10^6 20 / ln 10. Returns the wavelengths (mm), Q's real and
    imaginary parts, the growth, and wheel 0's operating creepage and normal force."""
    sim = _simulation(user)
    case = sim.model.case
    length_m = case["track"]["bays"] * case["track"]["bay_length_m"]
    harmonics = [int(round(length_m / e["wavelength_m"])) for e in case["excitation"]["rail"]]
    steps = lap_steps(length_m, sim.model.speed_m_per_s, sim.time_step_s)
    sim.run_steps(steps)  # to a stationary lap
    contact = sim.contact()
    work, _ = accumulate_lap(sim, steps, cells)
    x = np.arange(cells) * length_m / cells
    rough = np.fft.rfft(sim.model.rail_profiles[0].at(x))
    laid = np.fft.rfft(work[0])
    q = np.array([laid[m] / rough[m] for m in harmonics])
    wear = case["corrugation"]["wear_coefficient_m3_per_j"]
    return {
        "wavelength_mm": [1e3 * length_m / m for m in harmonics],
        "q_real": q.real.tolist(),
        "q_imag": q.imag.tolist(),
        "growth_db_per_1e6": (-wear * q.real * DB_PER_1E6).tolist(),
        "creepage": float(-contact.longitudinal_creepage[0]),
        "normal_force_n": float(contact.normal_force_n[0]),
    }


#: The corrugation growth bar's ring: 30 bays (18 m; the rail waves at 1-1.6 kHz decay long
#: before they come round), a wheelset driven at a creepage of 2e-3 at 40 m/s, and three 20 nm
#: rail sinusoids at 38.3 mm (near the pinned-pinned wavelength at 40 m/s, in the corrugation
#: study's peak band), 30.5 mm and 25.4 mm: ring harmonics 470, 590 and 710, off the bay's
#: harmonics (multiples of 30), so the sleeper-passing force's own wear, which does not depend
#: on the roughness, is not read as the roughness's.
_GROWTH_RING_M = 30 * 0.6
_GROWTH_HARMONICS = (470, 590, 710)
GROWTH_CASE: dict = {
    "track": {"bays": 30},
    "vehicle": {"traction_creepage": 2e-3},
    "run": {"speed_m_per_s": 40.0},
    "excitation": {
        "rail": [
            {"kind": "harmonic", "wavelength_m": _GROWTH_RING_M / m, "amplitude_m": 2e-8}
            for m in _GROWTH_HARMONICS
        ]
    },
}

#: What ``railcyc corrugation``'s checks (``railcyc.studies.corrugation``) ask of the standard
#: preset on ``GROWTH_CASE``: vertical rail modes to twice the passing frequency of the
#: shortest sinusoid (25.4 mm at 40 m/s passes at 1578 Hz: modes to 3.3 kHz, against the
#: preset's 2.3 kHz) and a step of at most 1/14 of its passage (4.5e-5 s, against the preset's
#: 9e-5 s). The growth bar holds the standard preset as a corrugation study runs it.
GROWTH_RESOLUTION: dict = {
    "rail": {"max_frequency_vertical_hz": 3300.0},
    "run": {"time_step_s": 4.5e-5},
}

#: The bars' cases (docs/residual-flexibility.md, "The accuracy bars"):
#: the hanging-sleeper impact on one rail and on two, straight and at a 2 mrad angle of attack
#: (a lateral creep force of a fifth of the load; 20 bays: with a frequency cut-off the
#: ring length is converged to 1e-4 of the load, docs/validation.md), the smooth point-pad
#: half-track, a yawed (2 mrad) and a driven (creepage 2e-3) wheelset on 20 bays at 40 m/s, and
#: the small-amplitude corrugation growth of ``GROWTH_CASE``.
_TANGENTIAL: dict = {
    "track": {"rails": 2, "bays": 20},
    "run": {"speed_m_per_s": 40.0, "record_every": 5},
}
BAR_CASES: dict[str, dict] = {
    "impact_1_rail": {"track": {"rails": 1, "bays": 20}, "run": {"record_every": 1}},
    "impact_2_rails": {"track": {"rails": 2, "bays": 20}, "run": {"record_every": 1}},
    "impact_2_rails_yawed": {
        "track": {"rails": 2, "bays": 20},
        "vehicle": {"yaw_angle_rad": 2e-3},
        "run": {"record_every": 1},
    },
    "sleeper_passing": POINT_PAD_CASE,
    "yawed": merge_tables(_TANGENTIAL, {"vehicle": {"yaw_angle_rad": 2e-3}}),
    "driven": merge_tables(_TANGENTIAL, {"vehicle": {"traction_creepage": 2e-3}}),
    "corrugation_growth": GROWTH_CASE,
}


def reference_keys(name: str, user: dict) -> dict:
    """The tables of a reference model on the bar case ``user`` (over the standard preset):
    ``"modes_40khz"``, every mode below 40 kHz of both Timoshenko families and of torsion,
    without R; ``"modes_4x_r"``, four times the standard preset's harmonics in every
    direction, with R. Both at a step of at most 1e-5 s (the stability bound's, if smaller),
    so that neither carries the standard preset's step error."""
    run = {"time_step_s": 1e-5, "time_step_auto": True}
    if name == "modes_40khz":
        rail = {"max_frequency_hz": 40000.0, "shear_family": True, "residual_flexibility": False}
        return {"rail": rail, "run": run}
    if name == "modes_4x_r":
        n = highest_harmonics(user)
        # "N modes" = the rigid mode + pairs 1..N/2: four times the harmonics
        rail = {**{f"modes_{d}": 8 * h for d, h in n.items()}, "residual_flexibility": True}
        return {"rail": rail, "run": run}
    raise ValueError(f"reference {name!r}: expected one of {', '.join(REFERENCE_MODELS)}")


#: The two reference models of the bars, by the name ``reference_keys`` takes.
REFERENCE_MODELS = {
    "modes_40khz": "every mode below 40 kHz (both bending families and torsion), without R",
    "modes_4x_r": "four times the standard preset's harmonics in every direction, with R",
}


def standard_bars(reference: Optional[str] = None, only: Optional[Sequence[str]] = None) -> dict:
    """Every time-domain bar's quantities of the standard preset (``reference`` None) or of a
    reference model on the bars' cases: the impact extremes over the static load ``[max,
    min]``, the sleeper-passing harmonics and range (N), the mean creep forces (N), and the
    small sinusoids' corrugation growth (``small_sinusoid_growth``)."""
    out: dict = {}
    for name, case in BAR_CASES.items():
        if only is not None and name not in only:
            continue
        if reference is not None:
            user = merge_tables(case, reference_keys(reference, case))
        elif name == "corrugation_growth":
            user = merge_tables(case, GROWTH_RESOLUTION)
        else:
            user = case
        if name == "impact_2_rails_yawed":
            window = hanging_sleeper_window(user)[0]
            out[name] = {c: list(window[c]) for c in ("normal_force_n", "lateral_force_n")}
        elif name.startswith("impact"):
            out[name] = list(hanging_sleeper_extremes(user))
        elif name == "sleeper_passing":
            amps, span = sleeper_passing_harmonics(user)
            out[name] = {"harmonics_n": amps, "range_n": span}
        elif name == "yawed":
            out[name] = {"lateral_force_n": mean_creep_forces(user)[1]}
        elif name == "corrugation_growth":
            out[name] = small_sinusoid_growth(user)
        else:
            out[name] = {"longitudinal_force_n": mean_creep_forces(user)[0]}
    return out
