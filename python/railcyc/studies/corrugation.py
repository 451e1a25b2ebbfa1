"""Rail corrugation growth by repeated passages (docs/corrugation.md).

The loop, per speed: build the case and solve its static start; put the case's rail roughness
on a uniform grid along each rail's ring; run ``settle_laps`` laps to a stationary lap; then
``iterations`` steps of ``passages_per_iteration`` passages N of an explicit Runge-Kutta
scheme (``scheme``: classical RK4 or Euler) for the profile's rate dr/dN.  The rate at a
profile is one lap of the kernel on it, laying FASTSIM's frictional work per unit area down on
the grid (``Simulation.start_wear`` / ``take_wear``): minus wear coefficient x work, without
its mean and its short harmonics (``wear_rate_m_per_passage``).  Each stage is such a lap on
the stage profile, continuing from the state the previous lap ended in.  Each iteration (the
profile and the kernel state after its last stage) is written to ``DIR/iterations/`` as it
completes, so an interrupted command run again on the same folder redoes the unfinished
iteration from the last one written and loses no other.
"""

from __future__ import annotations

import json
import math
import os
import warnings
from dataclasses import dataclass
from pathlib import Path
from typing import Callable, Optional, Sequence

import numpy as np

from ..case import check_corrugation_table, check_speed_list, resolve_case
from ..errors import CaseError
from ..model.assembly import ModalResolutionWarning
from ..model.excitation import (
    BAND_CENTRES_M,
    ISO3095_LIMIT,
    RailProfile,
    band_harmonics,
    third_octave_levels,
)
from ..model.modal import W_Z, pinned_pinned_hz
from ..run.lock import RunFolderLock
from ..run.progress import iteration_bar
from ..run.simulate import Simulation

__all__ = [
    "CorrugationSettings",
    "corrugation_settings",
    "band_levels_db",
    "growth_rates_db_per_1e6",
    "lap_steps",
    "accumulate_lap",
    "wear_rate_m_per_passage",
    "passage_step",
    "SCHEMES",
    "run_corrugation",
]

#: Steps per kernel call: bounds the records held at once and lets Ctrl-C in between.
CHUNK_STEPS = 20_000
#: Below this, the rail modes do not resolve the passing frequency V / min_wavelength_m: the
#: highest vertical rail mode must reach this multiple of it (the contact sees the track's
#: receptance there, which a modal sum converges to only well below its last mode).
MODAL_MARGIN = 2.0
#: Below this many time steps per passage of the shortest wavelength (V dt at most
#: min_wavelength_m / this), the step leaves the growth rates low: the work is sampled once a
#: step, and each step's deposit spreads over V dt. Measured on the growth bar's case
#: (docs/residual-flexibility.md, "The accuracy bars"): at 14 steps per 25.4 mm the growth at
#: the peak band is within 0.7 % of the converged step's, at 7 it is 4.9 % low.
STEPS_PER_WAVELENGTH = 14.0

#: Explicit Runge-Kutta tableaux in the passages N: (a, b), ``a[i - 1]`` the weights of the
#: earlier stages' rates in stage i's profile (stage 0 is the step's own profile), ``b`` the
#: weights of the step.  Classical RK4 (order 4) and Euler (order 1).
SCHEMES = {
    "rk4": (((0.5,), (0.0, 0.5), (0.0, 0.0, 1.0)), (1 / 6, 1 / 3, 1 / 3, 1 / 6)),
    "euler": ((), (1.0,)),
}


@dataclass(frozen=True)
class CorrugationSettings:
    """The ``[corrugation]`` table, checked (docs/case-format.md)."""

    iterations: int
    passages_per_iteration: float
    wear_coefficient_m3_per_j: float
    grid_spacing_m: float
    settle_laps: int
    min_wavelength_m: float
    max_wavelength_m: float
    speeds_m_per_s: tuple
    scheme: str

    @property
    def laps_per_iteration(self) -> int:
        """Kernel laps per iteration: one per stage of the scheme."""
        return len(SCHEMES[self.scheme][1])

    def cells(self, length_m: float) -> int:
        """Grid nodes per rail: the spacing rounded so that a whole number fits the ring."""
        return max(1, int(math.ceil(length_m / self.grid_spacing_m - 1e-9)))


def corrugation_settings(case: dict, speeds_m_per_s: Optional[Sequence[float]] = None):
    """Check the ``[corrugation]`` table and the case it runs on; CaseError names the key.

    ``speeds_m_per_s`` (the command line's ``--speeds``) replaces
    ``corrugation.speeds_m_per_s``; with neither, the case's ``run.speed_m_per_s``.
    """
    c = case["corrugation"]
    check_corrugation_table(c)
    iterations, passages = c["iterations"], c["passages_per_iteration"]
    coefficient, spacing = c["wear_coefficient_m3_per_j"], c["grid_spacing_m"]
    settle, shortest, longest = c["settle_laps"], c["min_wavelength_m"], c["max_wavelength_m"]
    if speeds_m_per_s is not None:
        name, speeds = "--speeds", list(speeds_m_per_s)
    elif c["speeds_m_per_s"]:
        name, speeds = "corrugation.speeds_m_per_s", list(c["speeds_m_per_s"])
    else:
        name, speeds = "run.speed_m_per_s", [case["run"]["speed_m_per_s"]]
    check_speed_list(name, speeds)
    if case["contact"]["tangential"] == "none":
        raise CaseError(
            "contact.tangential = 'none': corrugation needs the wear of tangential contact; "
            "expected 'fastsim' (with track.rails = 2)"
        )
    if case["contact"]["friction_coefficient"] <= 0.0:
        raise CaseError(
            f"contact.friction_coefficient = {case['contact']['friction_coefficient']!r}: "
            "expected a number > 0 (without friction nothing wears)"
        )
    if not case["excitation"]["rail"]:
        # a smooth rail starts every band at -inf dB: no growth rate could be fitted, so the
        # whole loop would be spent for nothing
        raise CaseError(
            "excitation.rail = []: corrugation grows from the rail's roughness, and a smooth "
            "rail has no level to grow from; expected at least one [[excitation.rail]] entry "
            "(kind 'iso3095', 'harmonic' or 'file')"
        )
    bay = case["track"]["bay_length_m"]
    length = case["track"]["bays"] * bay
    if length < longest:
        raise CaseError(
            f"corrugation.max_wavelength_m = {longest!r}: expected at most the ring length "
            f"{length:g} m"
        )
    return CorrugationSettings(
        iterations=iterations,
        passages_per_iteration=float(passages),
        wear_coefficient_m3_per_j=float(coefficient),
        grid_spacing_m=float(spacing),
        settle_laps=settle,
        min_wavelength_m=float(shortest),
        max_wavelength_m=float(longest),
        speeds_m_per_s=tuple(float(v) for v in speeds),
        scheme=c["scheme"],
    )


# ---------------------------------------------------------------------------------------------
# spectra


def bands(settings: CorrugationSettings, length_m: float) -> list:
    """The one-third-octave bands of docs/roughness.md between the settings' wavelengths that
    hold at least one ring harmonic: (index into ``ISO3095_LIMIT``, nominal wavelength m),
    shortest first."""
    out = []
    tolerance = 1e-9
    for b, ((nominal, _), centre) in enumerate(zip(ISO3095_LIMIT, BAND_CENTRES_M)):
        if not (
            settings.min_wavelength_m * (1 - tolerance)
            <= nominal
            <= settings.max_wavelength_m * (1 + tolerance)
        ):
            continue
        first, last = band_harmonics(length_m, centre)
        if first <= last:
            out.append((b, nominal))
    return sorted(out, key=lambda band: band[1])


def band_levels_db(profiles_m: np.ndarray, length_m: float, band_list: list) -> np.ndarray:
    """Roughness level of each band, dB re 1 µm (``excitation.third_octave_levels``), the
    mean square averaged over the rails; -inf for a smooth rail."""
    z = np.atleast_2d(np.asarray(profiles_m, dtype=float))
    mean_square = np.mean([10.0 ** (third_octave_levels(p, length_m)[1] / 10.0) for p in z], 0)
    picks = [b for b, _ in band_list]
    with np.errstate(divide="ignore"):
        return 10.0 * np.log10(mean_square[picks])


def growth_rates_db_per_1e6(levels_db: np.ndarray, passages_per_iteration: float) -> np.ndarray:
    """Least-squares slope of each band's level over the iterations, dB per 10^6 passages
    (levels_db: (iterations + 1, bands)); NaN where a band has no roughness."""
    levels = np.asarray(levels_db, dtype=float)
    passages = np.arange(levels.shape[0]) * passages_per_iteration / 1e6
    out = np.full(levels.shape[1], np.nan)
    for b in range(levels.shape[1]):
        y = levels[:, b]
        if np.all(np.isfinite(y)):
            out[b] = np.polyfit(passages, y, 1)[0]
    return out


# ---------------------------------------------------------------------------------------------
# the kernel side


def lap_steps(length_m: float, speed_m_per_s: float, time_step_s: float) -> int:
    """Steps of one lap, one passage of the vehicle over every rail point."""
    return max(1, int(round(length_m / (speed_m_per_s * time_step_s))))


def accumulate_lap(sim, steps: int, cells: int, chunk_steps: int = CHUNK_STEPS) -> tuple:
    """Run ``steps`` steps of the ``Simulation`` with the frictional work laid down on ``cells``
    nodes per rail: (work per area J/m^2 (rails, cells), the wheel records of the lap, each
    channel (n_t, wheels))."""
    from ..run.simulate import WHEEL_CHANNELS

    sim.start_wear(cells)
    chunks = []
    done = 0
    while done < steps:
        n = min(chunk_steps, steps - done)
        chunks.append(sim.run_steps(n))
        done += n
    work = sim.take_wear()
    n_w = sim.model.vehicle.n_wheels
    records = {
        name: np.concatenate([c[name] for c in chunks]) if chunks else np.zeros((0, n_w))
        for name in WHEEL_CHANNELS
    }
    return work, records


def wear_rate_m_per_passage(
    work_j_per_m2: np.ndarray, settings: CorrugationSettings, length_m: float
) -> np.ndarray:
    """Wear depth per passage (rails, cells), m: wear coefficient x work per area of one lap,
    without its mean (the uniform part does not corrugate) and without the ring harmonics
    shorter than half the shortest band: the patch filters those physically, and what is left
    of them is the step-by-step sampling of the deposit (docs/corrugation.md).  The profile's
    rate is dr/dN = minus this."""
    depth = settings.wear_coefficient_m3_per_j * work_j_per_m2
    spectrum = np.fft.rfft(depth, axis=1)
    harmonic = np.arange(spectrum.shape[1])
    spectrum[:, 0] = 0.0
    # a harmonic exactly at half the shortest band is kept whatever the round-off of the ring
    # length (3.6 m can arrive as 3.5999999999999996: 1e-9 is far above that, far below a step)
    highest = 2.0 * length_m / settings.min_wavelength_m * (1.0 + 1e-9)
    spectrum[:, harmonic > highest] = 0.0
    return np.fft.irfft(spectrum, n=depth.shape[1], axis=1)


def passage_step(
    profile_m: np.ndarray,
    rate: Callable[[np.ndarray], np.ndarray],
    passages: float,
    scheme: str,
) -> tuple:
    """One explicit Runge-Kutta step of dr/dN = rate(r) over ``passages`` passages with the
    tableau ``SCHEMES[scheme]``: (the profile after the step, the stage rates).

    ``rate`` is called once per stage, in order, on the stage profile
    ``r + passages * sum_j a_ij k_j`` (m); it returns dr/dN (m per passage, the profile's
    shape).  The step is ``r + passages * sum_i b_i k_i``."""
    a, b = SCHEMES[scheme]
    slopes: list = []
    for row in ((),) + a:
        stage = profile_m
        for weight, slope in zip(row, slopes):
            if weight:
                stage = stage + (passages * weight) * slope
        slopes.append(rate(stage))
    increment = sum(weight * slope for weight, slope in zip(b, slopes))
    return profile_m + passages * increment, slopes


def _set_profiles(sim: Simulation, profiles_m: np.ndarray) -> None:
    """Continue ``sim`` from its state on the rail profiles ``profiles_m`` (rails, cells)."""
    period = sim.model.length_m
    sim.set_rail_profiles(
        [
            RailProfile(samples_m=np.ascontiguousarray(p, dtype=float), period_m=period)
            for p in profiles_m
        ]
    )


def _check_resolution(sim: Simulation, settings: CorrugationSettings, speed: float) -> None:
    """Warn (``ModalResolutionWarning``) when the rail modes or the time step do not resolve
    the shortest wavelength at ``speed``, naming the keys that do."""
    basis = sim.model.basis
    vertical = basis.cos_coef[:, W_Z] ** 2 + basis.sin_coef[:, W_Z] ** 2 > 0
    top_hz = float(np.max(basis.omega_rad_s[vertical])) / (2 * math.pi)
    passing_hz = speed / settings.min_wavelength_m
    if top_hz < MODAL_MARGIN * passing_hz:
        warnings.warn(
            f"corrugation.min_wavelength_m = {settings.min_wavelength_m:g}: at {speed:g} m/s it "
            f"passes at {passing_hz:.0f} Hz, but the highest vertical rail mode is "
            f"{top_hz:.0f} Hz (below {MODAL_MARGIN:g} x {passing_hz:.0f} Hz): the short "
            "wavelengths are not resolved; raise rail.max_frequency_hz (or "
            "rail.max_frequency_vertical_hz, or the mode counts) or corrugation.min_wavelength_m",
            ModalResolutionWarning,
            stacklevel=3,
        )
    longest_step_s = settings.min_wavelength_m / (STEPS_PER_WAVELENGTH * speed)
    if sim.time_step_s > longest_step_s * (1.0 + 1e-9):
        warnings.warn(
            f"run.time_step_s = {sim.time_step_s:g}: at {speed:g} m/s the shortest wavelength "
            f"corrugation.min_wavelength_m = {settings.min_wavelength_m:g} passes in "
            f"{settings.min_wavelength_m / (speed * sim.time_step_s):.1f} steps, fewer than "
            f"{STEPS_PER_WAVELENGTH:g}, so the growth rates come out low; set run.time_step_s "
            f"to at most {longest_step_s:.3g} s",
            ModalResolutionWarning,
            stacklevel=3,
        )


# ---------------------------------------------------------------------------------------------
# the folder


def _save_npz(path: Path, **arrays) -> None:
    tmp = path.with_name("." + path.name + ".tmp.npz")
    np.savez(tmp, **arrays)
    os.replace(tmp, path)


def _iteration_path(folder: Path, speed_index: int, iteration: int) -> Path:
    return folder / "iterations" / f"speed_{speed_index:02d}_iteration_{iteration:04d}.npz"


def _fingerprint(case: dict, settings: CorrugationSettings) -> str:
    """What a resumed folder must match: the resolved case and the speeds."""
    return json.dumps(
        {"case": case, "speeds_m_per_s": list(settings.speeds_m_per_s)},
        sort_keys=True,
        default=str,
    )


def _differences(stored: dict, given: dict, shown: int = 3) -> str:
    """The first keys (dotted) in which the folder's case and the given one differ, with both
    values: what to change, or which key a newer railcyc added (absent in the folder)."""
    out = []

    def walk(a, b, key):
        if isinstance(a, dict) and isinstance(b, dict):
            for k in sorted(set(a) | set(b)):
                walk(a.get(k, _ABSENT), b.get(k, _ABSENT), f"{key}.{k}" if key else k)
        elif a != b:
            out.append(f"{key.removeprefix('case.')}: folder {_shown(a)}, this case {_shown(b)}")

    walk(stored, given, "")
    more = f" and {len(out) - shown} more" if len(out) > shown else ""
    return "; ".join(out[:shown]) + more


_ABSENT = object()


def _shown(value) -> str:
    return "absent" if value is _ABSENT else repr(value)


def _open_folder(folder: Path, case: dict, settings: CorrugationSettings) -> None:
    from ..run.runner import write_case

    marker = folder / "corrugation_case.json"
    fingerprint = _fingerprint(case, settings)
    if marker.exists():
        stored = marker.read_text()
        if stored != fingerprint:
            raise CaseError(
                f"--out {folder}: the folder holds a corrugation run of another case or speed "
                f"list ({_differences(json.loads(stored), json.loads(fingerprint))}); expected "
                "the same case to resume it, or a new folder"
            )
        return
    (folder / "iterations").mkdir(exist_ok=True)
    tmp = marker.with_name("." + marker.name + ".tmp")
    tmp.write_text(fingerprint)
    os.replace(tmp, marker)
    write_case(case, folder / "case.toml")


def _speed_case(case: dict, speed: float) -> dict:
    user = json.loads(json.dumps(case))
    user["run"]["speed_m_per_s"] = speed
    return resolve_case(user)


def _run_speed(folder: Path, j: int, case: dict, settings, bar) -> list:
    """Every iteration of speed j, from the last one on disk; returns their profiles."""
    speed = settings.speeds_m_per_s[j]
    done = sorted((folder / "iterations").glob(f"speed_{j:02d}_iteration_*.npz"))
    sim = None
    if done:
        last = np.load(done[-1])
        if len(done) > settings.iterations:
            return [np.load(p)["profile_m"] for p in done[: settings.iterations + 1]]
        sim = Simulation(_speed_case(case, speed), checkpoint=Simulation.checkpoint_from(last))
        profiles = last["profile_m"]
        start = len(done)
        _check_resolution(sim, settings, speed)
    else:
        sim = Simulation(_speed_case(case, speed))
        _check_resolution(sim, settings, speed)
        length = sim.model.length_m
        cells = settings.cells(length)
        x = np.arange(cells) * length / cells
        profiles = np.array([p.at(x) for p in sim.model.rail_profiles])
        _set_profiles(sim, profiles)
        steps = lap_steps(length, speed, sim.time_step_s) * settings.settle_laps
        done_steps = 0
        while done_steps < steps:
            n = min(CHUNK_STEPS, steps - done_steps)
            sim.run_steps(n)
            done_steps += n
        _write_iteration(folder, j, 0, sim, profiles, None)
        if bar is not None:
            bar.update(1)
        start = 1
    length = sim.model.length_m
    cells = profiles.shape[1]
    steps = lap_steps(length, speed, sim.time_step_s)
    # the current iteration's laps: (work, the wheel records of the first lap only)
    laps: list = []

    def rate(stage_profiles: np.ndarray) -> np.ndarray:
        # one lap on the stage profile, from the state the last lap ended in
        _set_profiles(sim, stage_profiles)
        work, records = accumulate_lap(sim, steps, cells)
        laps.append((work, None if laps else records))
        return -wear_rate_m_per_passage(work, settings, length)

    for k in range(start, settings.iterations + 1):
        laps.clear()
        profiles, _ = passage_step(profiles, rate, settings.passages_per_iteration, settings.scheme)
        # the work per area of the step: its stage works weighted as the step weights their
        # rates (the rate is linear in the work), so the step is -N k P(work) for both schemes
        weights = SCHEMES[settings.scheme][1]
        work = sum(weight * lap[0] for weight, lap in zip(weights, laps))
        _write_iteration(folder, j, k, sim, profiles, (work, laps[0][1]))
        if bar is not None:
            bar.update(1)
    return [
        np.load(_iteration_path(folder, j, k))["profile_m"] for k in range(settings.iterations + 1)
    ]


def _write_iteration(folder: Path, j: int, k: int, sim: Simulation, profiles, lap) -> None:
    from ..run.simulate import WHEEL_CHANNELS

    arrays = {"profile_m": profiles, **sim.checkpoint()}
    if lap is not None:
        work, records = lap
        arrays["work_per_area_j_per_m2"] = work
        for name in WHEEL_CHANNELS:
            arrays[f"lap_mean_{name}"] = records[name].mean(axis=0)
    _save_npz(_iteration_path(folder, j, k), **arrays)


def run_corrugation(
    case: dict,
    out_dir,
    speeds_m_per_s: Optional[Sequence[float]] = None,
    progress: bool = True,
    plot: bool = True,
) -> dict:
    """``railcyc corrugation``: run (or resume) the loop at every speed and write
    ``corrugation.csv``, ``roughness.npz``, ``summary.json`` and the figures into ``out_dir``.
    Every input is checked before any work; returns the summary."""
    from ..run.output import make_output_folder

    settings = corrugation_settings(case, speeds_m_per_s)
    for v in settings.speeds_m_per_s:
        _speed_case(case, v)  # every speed's case resolves before any work
    folder = make_output_folder(out_dir)
    with RunFolderLock(folder):
        _open_folder(folder, case, settings)
        total = len(settings.speeds_m_per_s) * (settings.iterations + 1)
        on_disk = len(list((folder / "iterations").glob("speed_*_iteration_*.npz")))
        bar = iteration_bar("corrugation", total, min(on_disk, total), progress)
        try:
            histories = [
                np.array(_run_speed(folder, j, case, settings, bar))
                for j in range(len(settings.speeds_m_per_s))
            ]
        finally:
            if bar is not None:
                bar.close()
        return _write_outputs(folder, case, settings, histories, plot)


def _write_outputs(folder: Path, case: dict, settings, histories: list, plot: bool) -> dict:
    from ..model.rail import rail_section_from_case

    track = case["track"]
    length = track["bays"] * track["bay_length_m"]
    band_list = bands(settings, length)
    f_pp = pinned_pinned_hz(rail_section_from_case(case), track["bay_length_m"])
    cells = histories[0].shape[2]
    _save_npz(
        folder / "roughness.npz",
        x_m=np.arange(cells) * length / cells,
        speeds_m_per_s=np.array(settings.speeds_m_per_s),
        passages=np.arange(settings.iterations + 1) * settings.passages_per_iteration,
        profile_m=np.array(histories),
    )
    header = ["speed_m_per_s", "band_centre_wavelength_m", "initial_level_db"]
    header += [f"level_after_iteration_{k}_db" for k in range(1, settings.iterations + 1)]
    header += ["growth_rate_db_per_1e6_passages"]
    rows, runs = [], []
    curves = []
    for speed, history in zip(settings.speeds_m_per_s, histories):
        levels = np.array([band_levels_db(p, length, band_list) for p in history])
        rates = growth_rates_db_per_1e6(levels, settings.passages_per_iteration)
        curves.append((speed, levels, rates))
        for b, (_, nominal) in enumerate(band_list):
            rows.append([speed, nominal, *levels[:, b], rates[b]])
        finite = np.isfinite(rates)
        if finite.any():
            peak = int(np.nanargmax(rates))
            peak_wavelength = band_list[peak][1]
            peak_rate = float(rates[peak])
        else:
            peak_wavelength, peak_rate = None, None
        runs.append(
            {
                "speed_m_per_s": speed,
                "peak_growth_wavelength_m": peak_wavelength,
                "peak_growth_rate_db_per_1e6_passages": peak_rate,
                "passing_frequency_hz": None
                if peak_wavelength is None
                else speed / peak_wavelength,
                "pinned_pinned_wavelength_m": speed / f_pp,
            }
        )
    tmp = folder / ".corrugation.csv.tmp"
    with open(tmp, "w") as f:
        f.write(",".join(header) + "\n")
        for row in rows:
            f.write(",".join(f"{v:.10g}" for v in row) + "\n")
    os.replace(tmp, folder / "corrugation.csv")
    summary = {
        "speeds_m_per_s": list(settings.speeds_m_per_s),
        "peak_growth_wavelength_m": [r["peak_growth_wavelength_m"] for r in runs],
        "passing_frequency_hz": [r["passing_frequency_hz"] for r in runs],
        "pinned_pinned_hz": f_pp,
        "iterations": settings.iterations,
        "passages_per_iteration": settings.passages_per_iteration,
        "scheme": settings.scheme,
        "laps_per_iteration": settings.laps_per_iteration,
        "wear_coefficient_m3_per_j": settings.wear_coefficient_m3_per_j,
        "grid_spacing_m": length / cells,
        "runs": runs,
    }
    tmp = folder / ".summary.json.tmp"
    tmp.write_text(json.dumps(summary, indent=1) + "\n")
    os.replace(tmp, folder / "summary.json")
    if plot:
        _figures(folder, band_list, curves, settings, f_pp)
    return summary


def _figures(folder: Path, band_list, curves, settings, f_pp: float) -> None:
    import matplotlib.pyplot as plt

    for name, fig in corrugation_figures(band_list, curves, settings, f_pp).items():
        fig.savefig(folder / name, dpi=120)
        plt.close(fig)


def corrugation_figures(band_list, curves, settings, f_pp: float) -> dict:
    """``{file name: figure}``: the roughness spectra over the iterations, one panel per speed,
    and the growth rate per band.  Both run their wavelength axis the same way (short to long,
    left to right), and their titles fit however few panels there are."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import matplotlib.ticker

    wavelengths_mm = np.array([b[1] for b in band_list]) * 1e3
    ticks = wavelengths_mm[::2]

    def plain_ticks(ax) -> None:
        # band wavelengths as plain numbers (the log axis' own labels collide)
        ax.set_xticks(ticks)
        ax.set_xticklabels([f"{t:g}" for t in ticks])
        ax.xaxis.set_minor_formatter(matplotlib.ticker.NullFormatter())
        ax.set_xlim(wavelengths_mm.min() / 1.1, wavelengths_mm.max() * 1.1)

    fig, axes = plt.subplots(
        1,
        len(curves),
        figsize=(max(6.4, 4.5 * len(curves)), 4.0),
        squeeze=False,
        sharey=True,
        layout="constrained",
    )
    for ax, (speed, levels, _) in zip(axes[0], curves):
        for k, level in enumerate(levels):
            passages = k * settings.passages_per_iteration
            ax.semilogx(wavelengths_mm, level, marker=".", label=f"{passages:.3g} passages")
        ax.axvline(speed / f_pp * 1e3, color="0.5", ls="--", lw=1)
        ax.set_title(f"{speed:g} m/s", fontsize=10)
        ax.set_xlabel("wavelength [mm]")
        plain_ticks(ax)
        ax.grid(True, which="both", alpha=0.3)
    axes[0][0].set_ylabel("roughness level [dB re 1 µm]")
    axes[0][-1].legend(fontsize=7)
    fig.suptitle(
        "Rail roughness spectra over the iterations\n(dashed: the pinned-pinned wavelength "
        f"V / {f_pp:.0f} Hz)",
        fontsize=10,
    )
    spectra = fig

    fig, ax = plt.subplots(figsize=(6.4, 4.0), layout="constrained")
    for i, (speed, _, rates) in enumerate(curves):
        colour = f"C{i}"
        ax.semilogx(wavelengths_mm, rates, marker="o", color=colour, label=f"{speed:g} m/s")
        ax.axvline(speed / f_pp * 1e3, color=colour, ls="--", lw=1)
    ax.axhline(0.0, color="k", lw=0.5)
    plain_ticks(ax)
    ax.set_xlabel("wavelength [mm]")
    ax.set_ylabel("growth rate [dB per 10^6 passages]")
    ax.set_title(
        f"Corrugation growth\n(dashed: the pinned-pinned wavelength V / {f_pp:.0f} Hz)",
        fontsize=10,
    )
    ax.grid(True, which="both", alpha=0.3)
    ax.legend()
    return {"roughness_spectra.png": spectra, "growth_rate.png": fig}
