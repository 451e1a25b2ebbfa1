"""The numbers and figures of docs/corrugation.md: the example study and the convergence of its
growth rates in the passages.

    python docs/corrugation_numbers.py [--out DIR] [--json OUT] [--figures DIR]

The example study is ``railcyc corrugation docs/corrugation_study.toml`` (30, 40 and 50 m/s,
the default ``scheme = "rk4"``), and the same with ``scheme = "euler"``.  The convergence runs
take its case at 40 m/s with each scheme at the example's 4 iterations of 10^4 passages and at
8 iterations of 5000 (the same 4 x 10^4 passages; RK4 at 5000 is the reference), and RK4 at
10^4 with half the time step the stability check picks.  Every convergence rate is the
least-squares slope over the levels at 0, 10^4, ... 4 x 10^4 passages (the finer runs' every
other iteration), so that the runs differ only in the integration, not in the points the slope
is fitted to.

Each run is a ``railcyc corrugation`` folder under DIR (``runs/corrugation-numbers``); run the
script again to resume an interrupted set (each folder resumes, and keeps the wall and CPU time
spent on it in ``timing.json``).  The runs go in two processes side by side (``GROUPS``).
``--json`` writes the numbers for docs/page_numbers.py, ``--figures`` copies the study's two
figures there.
"""

from __future__ import annotations

import argparse
import copy
import json
import shutil
import sys
import time
import warnings
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np

STUDY = Path(__file__).with_name("corrugation_study.toml")
#: the convergence runs' speed
SPEED_M_PER_S = 40.0
#: passages between the levels every convergence rate is fitted to
SPACING = 1.0e4
#: bands of this wavelength and longer are "the long bands" of the page
LONG_BAND_M = 0.063
#: the convergence runs: name -> (scheme, passages per iteration, time step factor)
CONVERGENCE = {
    "euler 4 x 1e4": ("euler", 1e4, 1.0),
    "rk4 4 x 1e4": ("rk4", 1e4, 1.0),
    "euler 8 x 5e3": ("euler", 5e3, 1.0),
    "rk4 8 x 5e3": ("rk4", 5e3, 1.0),
    "rk4 4 x 1e4, half time step": ("rk4", 1e4, 0.5),
}
REFERENCE = "rk4 8 x 5e3"
#: two worker processes of about the same number of laps
GROUPS = (
    ("study rk4", "rk4 8 x 5e3"),
    ("study euler", "euler 4 x 1e4", "rk4 4 x 1e4", "euler 8 x 5e3", "rk4 4 x 1e4, half time step"),
)
FIGURES = {
    "growth_rate.png": "corrugation_growth_rate.png",
    "roughness_spectra.png": "corrugation_roughness_spectra.png",
}


def _base() -> dict:
    from railcyc.case import load_case

    return load_case(STUDY)


def _study_case(scheme: str) -> dict:
    case = _base()
    case["corrugation"]["scheme"] = scheme
    return case


def _convergence_case(scheme: str, passages: float, step_factor: float) -> tuple:
    """The case and the speed list of a convergence run (its time step from the stability
    check at that speed, times ``step_factor``)."""
    case = _base()
    c = case["corrugation"]
    total = c["iterations"] * c["passages_per_iteration"]
    c["scheme"] = scheme
    c["passages_per_iteration"] = passages
    c["iterations"] = int(round(total / passages))
    c["speeds_m_per_s"] = []
    if step_factor != 1.0:
        case["run"]["time_step_s"] = _stable_time_step_s(case) * step_factor
        case["run"]["time_step_auto"] = False
    return case


def _stable_time_step_s(case: dict) -> float:
    """The time step the stability check picks for ``case`` at SPEED_M_PER_S."""
    from railcyc.case import resolve_case
    from railcyc.run.simulate import Simulation

    speed_case = copy.deepcopy(case)
    speed_case["run"]["speed_m_per_s"] = SPEED_M_PER_S
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # the step reduced by creep damping: what is asked
        return float(Simulation(resolve_case(speed_case)).time_step_s)


def _folder(name: str) -> str:
    return name.replace(" ", "_").replace(",", "")


def _run(name: str, out: Path) -> None:
    from railcyc.studies.corrugation import run_corrugation

    if name.startswith("study "):
        case, speeds = _study_case(name.split()[1]), None
    else:
        case, speeds = _convergence_case(*CONVERGENCE[name]), [SPEED_M_PER_S]
    folder = out / _folder(name)
    timing_path = folder / "timing.json"
    timing = json.loads(timing_path.read_text()) if timing_path.exists() else {}
    if timing.get("done"):
        return
    wall, cpu = time.perf_counter(), time.process_time()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # the creep-damping time step notes, as the command
        run_corrugation(case, folder, speeds, progress=False, plot=name.startswith("study "))
    timing = {
        "wall_s": timing.get("wall_s", 0.0) + time.perf_counter() - wall,
        "cpu_s": timing.get("cpu_s", 0.0) + time.process_time() - cpu,
        "done": True,
    }
    timing_path.write_text(json.dumps(timing) + "\n")


def _run_group(names: tuple, out: str) -> None:
    for name in names:
        _run(name, Path(out))


def _levels(folder: Path) -> dict:
    """``{speed: (band wavelengths, levels (iterations + 1, bands))}`` of a run's csv."""
    out: dict = {}
    lines = (folder / "corrugation.csv").read_text().splitlines()
    for row in lines[1:]:
        values = [float(v) for v in row.split(",")]
        bands, levels = out.setdefault(values[0], ([], []))
        bands.append(values[1])
        levels.append(values[2:-1])
    return {v: (np.array(b), np.array(lv).T) for v, (b, lv) in out.items()}


def _time_step_s(folder: Path, speed_index: int) -> float:
    """The time step a speed ran with, from its last iteration's kernel state."""
    last = sorted((folder / "iterations").glob(f"speed_{speed_index:02d}_iteration_*.npz"))[-1]
    with np.load(last) as state:
        return float(state["time_step_s"])


def study_numbers(folder: Path) -> dict:
    from railcyc.studies.corrugation import growth_rates_db_per_1e6

    summary = json.loads((folder / "summary.json").read_text())
    timing = json.loads((folder / "timing.json").read_text())
    levels = _levels(folder)
    speeds = []
    for j, (speed, run) in enumerate(zip(summary["speeds_m_per_s"], summary["runs"])):
        bands, lv = levels[speed]
        rates = growth_rates_db_per_1e6(lv, summary["passages_per_iteration"])
        peak = int(np.nanargmax(rates))
        speeds.append(
            {
                "speed_m_per_s": speed,
                "peak_band_m": run["peak_growth_wavelength_m"],
                "passing_frequency_hz": run["passing_frequency_hz"],
                "peak_rate_db_per_1e6": run["peak_growth_rate_db_per_1e6_passages"],
                "pinned_pinned_wavelength_m": run["pinned_pinned_wavelength_m"],
                "time_step_s": _time_step_s(folder, j),
                "peak_increments_db": np.diff(lv[:, peak]).tolist(),
                "peak_growth_db": float(lv[-1, peak] - lv[0, peak]),
                "largest_long_band_rate_db_per_1e6": float(
                    np.nanmax(rates[bands >= LONG_BAND_M - 1e-9])
                ),
            }
        )
    return {
        "speeds": speeds,
        "pinned_pinned_hz": summary["pinned_pinned_hz"],
        "iterations": summary["iterations"],
        "passages_per_iteration": summary["passages_per_iteration"],
        "wear_laps_per_speed": summary["iterations"] * summary["laps_per_iteration"],
        "wall_s": timing["wall_s"],
        "cpu_s": timing["cpu_s"],
    }


def convergence_numbers(folder: Path, name: str) -> dict:
    from railcyc.studies.corrugation import growth_rates_db_per_1e6

    summary = json.loads((folder / "summary.json").read_text())
    timing = json.loads((folder / "timing.json").read_text())
    bands, lv = _levels(folder)[SPEED_M_PER_S]
    stride = int(round(SPACING / summary["passages_per_iteration"]))
    rates = growth_rates_db_per_1e6(lv[::stride], SPACING)
    return {
        "bands_m": bands.tolist(),
        "rates_db_per_1e6": rates.tolist(),
        "wear_laps": summary["iterations"] * summary["laps_per_iteration"],
        "time_step_s": _time_step_s(folder, 0),
        "cpu_s": timing["cpu_s"],
    }


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default="runs/corrugation-numbers", help="the runs' folder")
    parser.add_argument("--json", help="also write the numbers here (docs/page_numbers.py)")
    parser.add_argument("--figures", help="also copy the figures here (docs/page_numbers.py)")
    args = parser.parse_args(argv)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    with ProcessPoolExecutor(max_workers=len(GROUPS)) as pool:
        list(pool.map(_run_group, GROUPS, [str(out)] * len(GROUPS)))
    output = {
        "case": STUDY.name,
        "study": study_numbers(out / _folder("study rk4")),
        "study_euler": study_numbers(out / _folder("study euler")),
        "convergence": {n: convergence_numbers(out / _folder(n), n) for n in CONVERGENCE},
    }
    text = json.dumps(output, indent=1)
    print(text)
    if args.json:
        Path(args.json).write_text(text + "\n")
    if args.figures:
        for name, target in FIGURES.items():
            shutil.copyfile(out / _folder("study rk4") / name, Path(args.figures) / target)
    return 0


def _mm(wavelength_m: float) -> str:
    return f"{wavelength_m * 1e3:g} mm"


def _rate(value: float) -> str:
    return f"{value:.1f}"


def render_blocks(output: dict) -> dict:
    """The tables and sentences docs/corrugation.md quotes (docs/page_numbers.py fills them
    in)."""
    conv = output["convergence"]
    ref = conv[REFERENCE]
    bands = ref["bands_m"]
    ref_rates = np.array(ref["rates_db_per_1e6"])
    peak = int(np.nanargmax(ref_rates))
    names = list(CONVERGENCE)
    labels = {
        "euler 4 x 1e4": "Euler 4 x 10^4",
        "rk4 4 x 1e4": "RK4 4 x 10^4 (default)",
        "euler 8 x 5e3": "Euler 8 x 5000",
        "rk4 8 x 5e3": "RK4 8 x 5000 (reference)",
        "rk4 4 x 1e4, half time step": "RK4 4 x 10^4, half time step "
        f"({conv['rk4 4 x 1e4, half time step']['time_step_s']:.2g} s)",
    }
    rows = ["| band | " + " | ".join(labels[n] for n in names) + " |"]
    rows.append("|---" * (len(names) + 1) + "|")
    for b, band in enumerate(bands):
        rows.append(
            f"| {_mm(band)} | "
            + " | ".join(_rate(conv[n]["rates_db_per_1e6"][b]) for n in names)
            + " |"
        )
    rows.append(
        "| laps | "
        + " | ".join(
            f"{conv[n]['wear_laps']}" + (" (of twice the steps)" if "half" in n else "")
            for n in names
        )
        + " |"
    )

    def off(n: str, against: str = REFERENCE) -> float:
        return (conv[n]["rates_db_per_1e6"][peak] / conv[against]["rates_db_per_1e6"][peak]) - 1

    cells = []
    for n in names:
        if n == REFERENCE:
            cells.append("")
        elif "half" in n:
            cells.append(f"{off(n, 'rk4 4 x 1e4') * 100:+.1f} % against RK4 4 x 10^4")
        else:
            cells.append(f"{off(n) * 100:+.1f} %")
    rows.append(
        f"| at the peak ({_mm(bands[peak])}) against the reference | " + " | ".join(cells) + " |"
    )

    def largest(n: str, against: str) -> float:
        a = np.array(conv[n]["rates_db_per_1e6"])
        return float(np.nanmax(np.abs(a - np.array(conv[against]["rates_db_per_1e6"]))))

    rk4, euler = conv["rk4 4 x 1e4"], conv["euler 4 x 1e4"]
    half = conv["rk4 4 x 1e4, half time step"]
    next_band = min(peak + 1, len(bands) - 1)
    long_bands = np.array(bands) >= LONG_BAND_M - 1e-9
    schemes = np.array([conv[n]["rates_db_per_1e6"] for n in names])[:, long_bands]
    half_rel = np.abs(np.array(half["rates_db_per_1e6"]) / np.array(rk4["rates_db_per_1e6"]) - 1)
    worst_half = int(
        np.nanargmax(np.abs(np.array(half["rates_db_per_1e6"]) - np.array(rk4["rates_db_per_1e6"])))
    )
    convergence = (
        "RK4 at 10^4 passages per iteration is converged in the passages: halving the step "
        f"moves no rate by more than {largest('rk4 4 x 1e4', REFERENCE):.1f} dB per 10^6 "
        f"passages ({abs(off('rk4 4 x 1e4')) * 100:.1f} % at the peak). Euler at the same step "
        f"is {-off('euler 4 x 1e4') * 100:.0f} % low at the peak "
        f"({euler['rates_db_per_1e6'][peak]:.0f} against {ref_rates[peak]:.0f} dB per 10^6 "
        f"passages at {_mm(bands[peak])}) and "
        f"{-(euler['rates_db_per_1e6'][next_band] / ref_rates[next_band] - 1) * 100:.0f} % low "
        f"at {_mm(bands[next_band])}; halving its step halves that only roughly "
        f"({-off('euler 8 x 5e3') * 100:.0f} % low at 5000), since `lambda dN` is not small. "
        f"Where the growth is slow (the bands of {_mm(LONG_BAND_M)} and longer, within "
        f"{np.nanmax(np.abs(ref_rates[long_bands])):.0f} dB per 10^6 passages of zero) the "
        f"schemes differ by at most {np.nanmax(np.ptp(schemes, axis=0)):.0f} dB per 10^6 "
        "passages"
        + (
            ", and the peak band is the same in all runs."
            if all(int(np.nanargmax(conv[n]["rates_db_per_1e6"])) == peak for n in names)
            else "."
        )
        + "\n\nThe time step is converged too: halving it moves the peak rate by "
        f"{abs(off('rk4 4 x 1e4, half time step', 'rk4 4 x 1e4')) * 100:.1f} % and no rate by "
        f"more than {largest('rk4 4 x 1e4, half time step', 'rk4 4 x 1e4'):.1f} dB per 10^6 "
        f"passages ({half_rel[worst_half] * 100:.0f} % at {_mm(bands[worst_half])})."
    )
    cpu = sum(conv[n]["cpu_s"] for n in names)
    prov = output.get("provenance", {})
    measured = (
        f" ({prov['machine']}, {prov['date']}, load average {prov['load_average']:g} at the "
        "end, two runs side by side)"
        if prov
        else ""
    )
    convergence_cost = (
        f"The five runs of the table took {cpu / 60:.0f} min of CPU together{measured}; one "
        f"lap of the example's case at {SPEED_M_PER_S:g} m/s took about "
        f"{rk4['cpu_s'] / (rk4['wear_laps'] + 1):.0f} s of CPU (a run's CPU time, its start "
        "included, over its wear laps and its settling lap)."
    )

    study, study_euler = output["study"], output["study_euler"]
    table = [
        "| speed | peak growth band | passing frequency | growth rate there | pinned-pinned "
        "wavelength `V / f_pp` |",
        "|---|---|---|---|---|",
    ]
    for s in study["speeds"]:
        table.append(
            f"| {s['speed_m_per_s']:g} m/s | {_mm(s['peak_band_m'])} | "
            f"{s['passing_frequency_hz']:.0f} Hz | {s['peak_rate_db_per_1e6']:.0f} dB per 10^6 "
            f"passages | {s['pinned_pinned_wavelength_m'] * 1e3:.1f} mm |"
        )
    euler_peaks = [s["peak_rate_db_per_1e6"] for s in study_euler["speeds"]]
    lower = [1 - e / s["peak_rate_db_per_1e6"] for e, s in zip(euler_peaks, study["speeds"])]
    steps = ", ".join(
        f"{s['time_step_s']:.2g} s at {s['speed_m_per_s']:g} m/s" for s in study["speeds"]
    )
    if len({s["time_step_s"] for s in study["speeds"]}) == 1:
        why = "the case's `run.time_step_s` at every speed, which the corrugation checks ask for"
    else:
        why = "the stability check shortens the case's step where the creep damping asks for it"
    cost = (
        f"The time steps are {steps} ({why}). The whole study took "
        f"{study['wall_s'] / 60:.1f} min of wall time ({study['cpu_s'] / 60:.1f} min of "
        f'CPU){measured}; with `scheme = "euler"` ({study_euler["wear_laps_per_speed"]} wear '
        f"laps per speed) it took {study_euler['cpu_s'] / 60:.1f} min of CPU, and its peak "
        f"rates are {min(lower) * 100:.0f} to {max(lower) * 100:.0f} % lower ("
        + ", ".join(f"{e:.0f}" for e in euler_peaks)
        + " dB per 10^6 passages)."
    )
    freqs = [s["passing_frequency_hz"] for s in study["speeds"]]
    growth = [s["peak_growth_db"] for s in study["speeds"]]
    increments = "; ".join(
        ", ".join(f"{d:.1f}" for d in s["peak_increments_db"])
        + f" dB at {_mm(s['peak_band_m'])} and {s['speed_m_per_s']:g} m/s"
        for s in study["speeds"]
    )
    findings = (
        "The peak wavelength grows in proportion to the speed: a fixed-frequency mechanism, at "
        f"{min(freqs) / 1e3:.2f} to {max(freqs) / 1e3:.2f} kHz, against the pinned-pinned "
        f"frequency of {study['pinned_pinned_hz'] / 1e3:.2f} kHz (one-third-octave bands are "
        f"23 % wide). Wavelengths of {_mm(LONG_BAND_M)} and longer grow slowly if at all (at "
        f"most {max(s['largest_long_band_rate_db_per_1e6'] for s in study['speeds']):.0f} dB "
        f"per 10^6 passages). Over {study['iterations'] * study['passages_per_iteration']:.0f} "
        f"passages the peak band grows by {min(growth):.0f} to {max(growth):.0f} dB, beyond a "
        "small amplitude: the rates are least-squares slopes over iterations whose increments "
        f"are not constant ({increments})."
    )
    return {
        "convergence_table": "\n".join(rows),
        "convergence": convergence,
        "convergence_cost": convergence_cost,
        "study_table": "\n".join(table),
        "study_cost": cost,
        "study_findings": findings,
    }


if __name__ == "__main__":
    sys.exit(main())
