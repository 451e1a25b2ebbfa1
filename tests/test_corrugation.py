"""Rail corrugation (docs/corrugation.md): the wear the kernel lays down against FASTSIM's
frictional power in closed form, the [corrugation] checks, the outputs and resume.

Every case is the two-rail model on a short ring (6 bays) with few rail modes, so that a lap is
a few thousand steps.
"""

import json
import math
import warnings

import numpy as np
import pytest

from railcyc.case import resolve_case
from railcyc.errors import CaseError
from railcyc.model import ModalResolutionWarning
from railcyc.model.contact import hertz
from railcyc.model.excitation import RailProfile
from railcyc.run.simulate import Simulation
from railcyc.studies.corrugation import (
    accumulate_lap,
    corrugation_settings,
    lap_steps,
    run_corrugation,
    wear_rate_m_per_passage,
)

BAYS = 6
CELLS = 3600  # 1 mm on the 3.6 m ring


#: A small roughness to grow from, for the runs of the loop (a smooth rail is refused).
ROUGH = {"rail": [{"kind": "harmonic", "wavelength_m": 0.04, "amplitude_m": 1e-7}]}


def small_case(**tables) -> dict:
    user = {
        "track": {"bays": BAYS},
        # without R: R reaches 3 bays either side of a load, more than half this short ring
        "rail": {
            "modes_vertical": 24,
            "modes_lateral": 8,
            "modes_torsion": 8,
            "residual_flexibility": False,
        },
        "corrugation": {"iterations": 2, "passages_per_iteration": 1e4},
        # the step of the standard preset before R: 24 modes on this ring reach 6.4 kHz, whose
        # stability bound is below the standard preset's step
        "run": {"time_step_s": 1.8e-5, "time_step_auto": True},
    }
    for table, values in tables.items():
        user.setdefault(table, {}).update(values)
    return resolve_case(user)


def steady_lap(traction_creepage: float):
    """A smooth rail at constant traction creepage: the work the kernel laid down over one lap
    and, step by step at the same (accepted) states, FASTSIM's frictional power in closed form
    laid down at the contact point."""
    case = small_case(vehicle={"traction_creepage": traction_creepage})
    sim = Simulation(case)
    length = sim.model.length_m
    speed = case["run"]["speed_m_per_s"]
    steps = lap_steps(length, speed, sim.time_step_s)
    sim.run_steps(steps)  # to a stationary lap
    rail, contact = case["rail"], case["contact"]
    ref = hertz(
        wheel_radius_m=case["vehicle"]["wheel_radius_m"],
        crown_radius_m=rail["crown_radius_m"],
        youngs_modulus_pa=rail["youngs_modulus_pa"],
        poisson_ratio=rail["poisson_ratio"],
        normal_force_n=1.0,
    )
    b1 = ref["semi_axis_lateral_m"]  # b = b1 N^(1/3)
    sim.start_wear(CELLS)
    h = sim.time_step_s
    rows = []
    for _ in range(steps):
        c = sim.contact()  # the contact at the accepted state
        rows.append(
            [
                c.contact_position_m[0],
                c.normal_force_n[0],
                c.longitudinal_force_n[0],
                c.lateral_force_n[0],
                c.spin_moment_n_m[0],
                c.longitudinal_creepage[0],
                c.lateral_creepage[0],
                c.spin_creepage_per_m[0],
            ]
        )
        sim.run_steps(1)
    work = sim.take_wear()
    x, n, fx, fy, mz, xi, eta, phi = np.array(rows).T
    width = 2.0 * b1 * n ** (1.0 / 3.0)
    mu = contact["friction_coefficient"]
    return {
        "work": work[0],
        "length": length,
        "x": x,
        "h": h,
        "speed": speed,
        "width": width,
        # FASTSIM's power without spin, -V (xi F_x + eta F_y) (docs/corrugation.md)
        "power": -speed * (xi * fx + eta * fy),
        "spin_power": np.abs(speed * phi * mz),
        "full_slip_power": mu * n * speed * np.hypot(xi, eta),
        "xi": xi,
        "force_ratio": np.hypot(fx, fy) / (mu * n),
    }


def lay_down(lap: dict, power: np.ndarray) -> np.ndarray:
    """The closed-form work per area laid at the contact point, on the kernel's grid."""
    grid = np.zeros(CELLS)
    u = np.mod(lap["x"], lap["length"]) / lap["length"] * CELLS
    i = np.floor(u).astype(int) % CELLS
    frac = u - np.floor(u)
    amount = power * lap["h"] / lap["width"]
    np.add.at(grid, i, amount * (1 - frac))
    np.add.at(grid, (i + 1) % CELLS, amount * frac)
    return grid / (lap["length"] / CELLS)


def smooth(values: np.ndarray, cells: int) -> np.ndarray:
    """Periodic moving average over `cells` nodes."""
    kernel = np.zeros_like(values)
    kernel[:cells] = 1.0 / cells
    return np.real(np.fft.ifft(np.fft.fft(values) * np.fft.fft(kernel)))


def steady_wear_measures(traction_creepage: float) -> dict:
    """What ``test_steady_wear_is_fastsims_frictional_power`` checks, measured (docs/corrugation.md
    quotes it through docs/corrugation_checks.py): the kernel's work per area over one lap
    against the closed form, as means over the ring and point by point after 50 mm smoothing."""
    lap = steady_lap(traction_creepage)
    work = lap["work"]
    closed = lay_down(lap, lap["power"])
    a, b = smooth(work, 50), smooth(closed, 50)
    full = lay_down(lap, lap["full_slip_power"])
    return {
        "creepage_over_traction": (-lap["xi"] / traction_creepage).tolist(),
        "spin_over_power": float(np.max(lap["spin_power"]) / np.min(lap["power"])),
        "mean_error": float(work.mean() / closed.mean() - 1.0),
        "smoothed_max_error": float(np.max(np.abs(a / b - 1.0))),
        "variation": float(np.ptp(b) / b.mean()),
        "force_ratio_min": float(np.min(lap["force_ratio"])),
        "force_ratio_max": float(np.max(lap["force_ratio"])),
        "full_slip_mean_error": float(work.mean() / full.mean() - 1.0),
    }


@pytest.mark.parametrize("traction_creepage", [2e-3, 5e-2])
def test_steady_wear_is_fastsims_frictional_power(traction_creepage):
    m = steady_wear_measures(traction_creepage)
    # the lap is stationary: the creepage holds (traction turns the wheel faster, xi < 0;
    # within 20 % of the traction creepage: the rail head's longitudinal motion adds to it)
    # and spin does no work worth counting
    assert np.all(np.abs(np.array(m["creepage_over_traction"]) - 1.0) < 0.2)
    assert m["spin_over_power"] < 1e-3
    # Mean over the ring: the work per area averaged across the patch width, per passage, is
    # the power over V times 2b. The element powers telescope to -V (xi F_x + eta F_y) to
    # second order in the element length (a strip model of the 20 x 20 march: 0.1 % parabolic
    # bound, measured here below 0.5 %), so 1 %.
    assert abs(m["mean_error"]) < 0.01
    # Point by point, after both are smoothed over 50 mm (the patch, 2a = 12 mm, spreads the
    # kernel's deposit; the closed form sits at the contact point): the sleeper-passage
    # variation of a few % is followed to 1 %.
    assert m["smoothed_max_error"] < 0.01
    assert m["variation"] > 0.005  # there is a variation to follow
    if traction_creepage > 0.01:
        # full slip (8 times Carter's saturation creepage): |F| = mu N and the work is mu N
        # times the slip velocity over the time the patch takes to pass, per unit width:
        # mu N |xi| / (2 b). The mid-point sum of p_z differs from N by 0.2 %, so 1 %.
        assert m["force_ratio_min"] > 0.99
        assert abs(m["full_slip_mean_error"]) < 0.01
    else:
        # partial slip: well below mu N
        assert m["force_ratio_max"] < 0.8


def test_wear_over_one_lap_covers_the_ring_once():
    # the work laid down over a lap equals sum P dt / (2 b) whatever the grid: halving the
    # spacing moves no work (round-off)
    case = small_case(vehicle={"traction_creepage": 2e-3})
    sim = Simulation(case)
    steps = lap_steps(sim.model.length_m, case["run"]["speed_m_per_s"], sim.time_step_s)
    start = sim.checkpoint()
    totals = []
    for cells in (1800, 3600):
        # both grids from the same state, on a smooth rail sampled on the grid
        sim = Simulation(case, checkpoint=start)
        smooth = RailProfile(samples_m=np.zeros(cells), period_m=sim.model.length_m)
        sim.set_rail_profiles([smooth, smooth])
        work, records = accumulate_lap(sim, steps, cells)
        totals.append(work.sum(axis=1) * sim.model.length_m / cells)
        assert records["normal_force_n"].shape[1] == 2
    np.testing.assert_allclose(totals[0], totals[1], rtol=1e-12)


@pytest.mark.parametrize(
    "tables, key",
    [
        ({"corrugation": {"wear_coefficient_m3_per_j": -1e-13}}, "wear_coefficient_m3_per_j"),
        ({"corrugation": {"iterations": 0}}, "corrugation.iterations"),
        ({"corrugation": {"passages_per_iteration": 0.0}}, "passages_per_iteration"),
        ({"corrugation": {"grid_spacing_m": 0.01}}, "corrugation.grid_spacing_m"),
        ({"corrugation": {"min_wavelength_m": 0.3}}, "corrugation.max_wavelength_m"),
        ({"corrugation": {"speeds_m_per_s": [30.0, -1.0]}}, "corrugation.speeds_m_per_s[1]"),
        ({"contact": {"tangential": "none"}}, "contact.tangential"),
        ({"contact": {"friction_coefficient": 0.0}}, "contact.friction_coefficient"),
        ({"excitation": {"rail": []}}, "excitation.rail"),
        ({"corrugation": {"scheme": "rk2"}}, "corrugation.scheme = 'rk2': expected one of"),
    ],
)
def test_bad_input_names_the_key_before_any_work(tables, key, tmp_path):
    # the [corrugation] keys alone are checked with the case, the rest before the loop starts
    with pytest.raises(CaseError, match=key.replace("[", r"\[").replace("]", r"\]")):
        case = small_case(**{"excitation": ROUGH, **tables})
        run_corrugation(case, tmp_path / "out", progress=False, plot=False)
    assert not (tmp_path / "out").exists()  # nothing was started


def test_a_rail_without_tangential_contact_is_refused():
    case = resolve_case({"track": {"rails": 1}})
    with pytest.raises(CaseError, match="contact.tangential"):
        corrugation_settings(case)


@pytest.mark.slow  # over ~10 s: CI runs it after the quick suite
@pytest.mark.parametrize("scheme", ["rk4", "euler"])
def test_outputs_and_resume_lose_no_iteration(scheme, tmp_path, monkeypatch):
    case = small_case(
        vehicle={"traction_creepage": 2e-3},
        corrugation={"min_wavelength_m": 0.025, "max_wavelength_m": 0.1, "scheme": scheme},
    )
    case["excitation"]["rail"] = [{"kind": "harmonic", "wavelength_m": 0.04, "amplitude_m": 1e-6}]
    case = resolve_case(case)
    full = tmp_path / "full"
    summary = run_corrugation(case, full, progress=False, plot=False)
    header = (full / "corrugation.csv").read_text().splitlines()[0].split(",")
    assert header[:3] == ["speed_m_per_s", "band_centre_wavelength_m", "initial_level_db"]
    assert header[-1] == "growth_rate_db_per_1e6_passages"
    assert len(header) == 3 + 2 + 1
    saved = json.loads((full / "summary.json").read_text())
    assert saved == json.loads(json.dumps(summary))
    laps = {"rk4": 4, "euler": 1}[scheme]
    assert (saved["scheme"], saved["laps_per_iteration"]) == (scheme, laps)
    assert saved["peak_growth_wavelength_m"][0] in (0.025, 0.0315, 0.04, 0.05, 0.063, 0.08, 0.1)
    f_pp = saved["pinned_pinned_hz"]
    assert saved["runs"][0]["pinned_pinned_wavelength_m"] == pytest.approx(40.0 / f_pp)
    rough = np.load(full / "roughness.npz")
    assert rough["profile_m"].shape[:3] == (1, 3, 2)
    # the profiles change by wear, without a mean
    assert np.abs(rough["profile_m"][0, 2] - rough["profile_m"][0, 0]).max() > 0
    assert abs(rough["profile_m"][0, 2].mean()) < 1e-12
    # the iteration's work is the one its step took off the profile (docs/case-format.md)
    first = np.load(full / "iterations" / "speed_00_iteration_0001.npz")
    settings = corrugation_settings(case)
    length = case["track"]["bays"] * case["track"]["bay_length_m"]
    depth = settings.passages_per_iteration * wear_rate_m_per_passage(
        first["work_per_area_j_per_m2"], settings, length
    )
    # round-off of the stage sums against one sum of the works: 1e-12 of the depth
    np.testing.assert_allclose(
        rough["profile_m"][0, 0] - rough["profile_m"][0, 1], depth, atol=1e-12 * np.ptp(depth)
    )
    # interrupted in the middle of the second iteration (RK4: its third stage), then run again:
    # the unfinished iteration is redone from the first one's state, and the profiles are the
    # uninterrupted run's to the last bit
    part = tmp_path / "part"
    calls = []

    def interrupted(*args, **kwargs):
        calls.append(1)
        if len(calls) == laps + 1 + laps // 2:
            raise KeyboardInterrupt
        return accumulate_lap(*args, **kwargs)

    monkeypatch.setattr("railcyc.studies.corrugation.accumulate_lap", interrupted)
    with pytest.raises(KeyboardInterrupt):
        run_corrugation(case, part, progress=False, plot=False)
    monkeypatch.undo()
    written = sorted(p.name for p in (part / "iterations").iterdir())
    assert written == ["speed_00_iteration_0000.npz", "speed_00_iteration_0001.npz"]
    run_corrugation(case, part, progress=False, plot=False)
    np.testing.assert_array_equal(np.load(part / "roughness.npz")["profile_m"], rough["profile_m"])
    # another case in the same folder is refused, the other scheme too
    other = resolve_case({**case, "corrugation": {**case["corrugation"], "iterations": 3}})
    with pytest.raises(CaseError, match=r"--out.*corrugation.iterations: folder 2, this case 3"):
        run_corrugation(other, part, progress=False, plot=False)
    swapped = {"rk4": "euler", "euler": "rk4"}[scheme]
    other = resolve_case({**case, "corrugation": {**case["corrugation"], "scheme": swapped}})
    with pytest.raises(CaseError, match=f"corrugation.scheme: folder '{scheme}'"):
        run_corrugation(other, part, progress=False, plot=False)


@pytest.mark.slow  # over ~10 s: CI runs it after the quick suite
def test_speed_list_gives_one_row_per_speed_and_band(tmp_path):
    case = small_case(
        vehicle={"traction_creepage": 2e-3},
        excitation=ROUGH,
        corrugation={
            "iterations": 1,
            "min_wavelength_m": 0.04,
            "max_wavelength_m": 0.05,
            "settle_laps": 0,
            "scheme": "euler",  # one lap per iteration: the rows do not depend on the scheme
        },
    )
    summary = run_corrugation(case, tmp_path / "o", [30.0, 45.0], progress=False, plot=True)
    assert summary["speeds_m_per_s"] == [30.0, 45.0]
    lines = (tmp_path / "o" / "corrugation.csv").read_text().splitlines()
    assert len(lines) == 1 + 2 * 2
    assert {line.split(",")[0] for line in lines[1:]} == {"30", "45"}
    for name in ("roughness_spectra.png", "growth_rate.png"):
        assert (tmp_path / "o" / name).stat().st_size > 0
    assert math.isclose(
        summary["runs"][1]["pinned_pinned_wavelength_m"]
        / summary["runs"][0]["pinned_pinned_wavelength_m"],
        1.5,
    )


def test_too_few_modes_for_the_shortest_band_warn(tmp_path):
    # 6 vertical modes on the 3.6 m ring stop near 300 Hz; 16 mm at 50 m/s pass at 3.1 kHz
    case = small_case(
        rail={"modes_vertical": 6},
        # a long wavelength, which the 6 modes resolve (the run's own check stays quiet)
        excitation={"rail": [{"kind": "harmonic", "wavelength_m": 0.2, "amplitude_m": 1e-7}]},
        corrugation={
            "iterations": 1,
            "settle_laps": 0,
            "min_wavelength_m": 0.016,
            "scheme": "euler",  # the warning comes before any lap
        },
    )
    with pytest.warns(ModalResolutionWarning, match="corrugation.min_wavelength_m"):
        run_corrugation(case, tmp_path / "o", [50.0], progress=False, plot=False)


def _growth_bar_resolution(user: dict):
    """railcyc corrugation's checks of the modes and the step on ``user`` (over the growth
    bar's case), for its shortest sinusoid at 40 m/s."""
    from railcyc.studies.convergence import GROWTH_CASE, merge_tables
    from railcyc.studies.corrugation import _check_resolution

    shortest = min(e["wavelength_m"] for e in GROWTH_CASE["excitation"]["rail"])
    over = merge_tables(user, {"corrugation": {"min_wavelength_m": shortest}})
    case = resolve_case(merge_tables(GROWTH_CASE, over))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)  # a step reduced for stability
        sim = Simulation(case)
    _check_resolution(sim, corrugation_settings(case), 40.0)
    return case


def test_the_growth_bar_runs_the_standard_as_a_corrugation_study_would():
    # the growth bar's standard run (GROWTH_CASE with GROWTH_RESOLUTION, R on) meets both of
    # railcyc corrugation's checks for its shortest sinusoid (25.4 mm) at 40 m/s: no warning
    from railcyc.studies.convergence import GROWTH_RESOLUTION

    with warnings.catch_warnings():
        warnings.simplefilter("error")
        case = _growth_bar_resolution(GROWTH_RESOLUTION)
    assert case["rail"]["residual_flexibility"]


def test_a_step_too_long_for_the_shortest_band_warns_naming_the_key():
    # the standard's own 9e-5 s at 40 m/s covers 3.6 mm of rail a step: 25.35 mm passes in 7.0
    # steps, fewer than the 14 that keep the growth within 1 % of the converged step's
    # (docs/residual-flexibility.md); the warning names run.time_step_s and the longest step
    # that resolves it, 25.35 mm / (14 x 40 m/s) = 4.53e-5 s
    from railcyc.studies.convergence import GROWTH_RESOLUTION

    modes_only = {"rail": GROWTH_RESOLUTION["rail"]}
    with pytest.warns(ModalResolutionWarning, match=r"run\.time_step_s = 9e-05: .* 4\.53e-05 s"):
        _growth_bar_resolution(modes_only)
