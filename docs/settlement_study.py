"""The example study of docs/settlement.md: a 1 mm void under sleeper 30 of the default track
under a car at two speeds, against the uniform track, and the law's sensitivity to its
coefficients.

    python docs/settlement_study.py [--out DIR] [--json OUT] [--figures DIR]

Each run is a ``railcyc settlement`` folder under DIR (``runs/settlement-study``; run the
script again to resume an interrupted study: the runs done are read back, the unfinished one
continues from its last iteration).  The runs go in three processes side by side (``GROUPS``).  The
script prints the numbers docs/settlement.md quotes (``--json`` writes them, for
docs/page_numbers.py) and draws ``settlement_void.png``, ``settlement_sensitivity.png`` and
``settlement_study_along_track.png`` into DIR (``--figures`` copies them there).
"""

from __future__ import annotations

import argparse
import json
import shutil
import sys
import time
import warnings
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np
import tomllib

STUDY = Path(__file__).with_name("settlement_study.toml")
VOID = 30  # the voided sleeper (settlement_study.toml)
FAR = 0  # the sleeper farthest from it on the 60-bay ring
SPEEDS_M_PER_S = (30.0, 40.0)
#: the speed of the sensitivity runs
BASE_M_PER_S = 40.0
#: (name, label, the [settlement] keys changed) of the sensitivity runs: Euler steps with no
#: settling laps between stages, which give the sensitivity (set against "void_euler", the
#: preset in the same scheme), not the accuracy
SENSITIVITY = (
    ("void_euler", "preset (Euler)", {}),
    ("gamma_half", "gamma / 2", {"varandas_gamma_m": 0.005}),
    ("beta_0.75", "beta = 0.75", {"varandas_beta": 0.75}),
    ("alpha_0.8", "alpha = 0.8", {"varandas_alpha": 0.8}),
)
CHEAP = {"scheme": "euler", "restage_laps": 0}
#: Euler steps of the finer runs
STEPS = 5
#: The adaptive run at BASE_M_PER_S (docs/settlement.md, "Adaptive steps"): Euler steps whose
#: error estimate adds up to at most ADAPTIVE_TOLERANCE_M of any support's gap per output
#: interval (the STEPS intervals of the finer runs), from a first step of a hundredth of one,
#: none shorter than half of that
ADAPTIVE_TOLERANCE_M = 5e-5
ADAPTIVE = {
    "scheme": "euler",
    "iterations": STEPS,
    "passages_per_iteration": 1e5 / STEPS,
    "step_tolerance_m": ADAPTIVE_TOLERANCE_M,
    "first_step_passages": 1e5 / STEPS / 100,
    "min_step_passages": 1e5 / STEPS / 200,
}
FIGURES = ("settlement_void.png", "settlement_sensitivity.png", "settlement_study_along_track.png")


def case_for(speed: float, void: bool, **settlement) -> dict:
    from railcyc.case import resolve_case

    user = tomllib.loads(STUDY.read_text())
    user["run"]["speed_m_per_s"] = speed
    if not void:
        del user["ballast"]
    user["settlement"].update(settlement)
    return resolve_case(user)


def all_runs() -> dict:
    """Every run of the study: {folder name: case}."""
    runs = {}
    for speed in SPEEDS_M_PER_S:
        runs[f"void_{speed:g}"] = case_for(speed, True)
        # the uniform track: no gap opens, so its loads do not change and one Euler step per
        # iteration is the law's exact flow (docs/settlement.md); no settling laps needed
        runs[f"uniform_{speed:g}"] = case_for(speed, False, **CHEAP)
    for name, _, change in SENSITIVITY:
        runs[f"{name}_{BASE_M_PER_S:g}"] = case_for(BASE_M_PER_S, True, **change, **CHEAP)
    for speed in SPEEDS_M_PER_S:
        # the same passages in STEPS Euler steps, each with its settling lap: how far the one
        # step of the void runs is from a finer one
        runs[f"void_steps_{speed:g}"] = case_for(
            speed, True, scheme="euler", iterations=STEPS, passages_per_iteration=1e5 / STEPS
        )
    runs[f"void_adaptive_{BASE_M_PER_S:g}"] = case_for(BASE_M_PER_S, True, **ADAPTIVE)
    return runs


#: The runs of each process, side by side; the longest, the void at 30 m/s (a lap of 4/3 the
#: steps of one at 40 m/s), alone
GROUPS = (
    ("void_40", "void_euler_40", "void_steps_40"),
    ("void_30", "void_steps_30"),
    ("uniform_40", "uniform_30", "gamma_half_40", "beta_0.75_40", "alpha_0.8_40"),
    ("void_adaptive_40",),
)


def _share_start(name: str, speed: float, out: Path) -> None:
    """A sensitivity run, or a finer one, starts as the void at its speed does: the same case
    up to the law's coefficients and the steps, which the start (the settling lap, the first
    measuring lap and the law's initial history) does not depend on. So its iteration 0 is a
    copy of the void's, the same to the bit, waited for if that is not written yet."""
    mine = out / name / "iterations"
    if mine.exists() and any(mine.iterdir()):
        return
    source = out / f"void_{speed:g}" / "iterations" / "iteration_0000.npz"
    while not source.exists():
        time.sleep(10.0)
    mine.mkdir(parents=True, exist_ok=True)
    shutil.copyfile(source, mine / source.name)


def _run_group(names: tuple, out: str) -> None:
    """The runs ``names``, one after the other (a worker process); each folder keeps the wall
    and CPU time spent on it in ``timing.json``, added up over resumed calls."""
    from railcyc.studies.settlement import run_settlement

    runs = all_runs()
    for name in names:
        folder = Path(out) / name
        if any(name == f"{s}_{BASE_M_PER_S:g}" for s, _, _ in SENSITIVITY):
            _share_start(name, BASE_M_PER_S, Path(out))
        elif name.startswith("void_steps_"):
            _share_start(name, float(name.rsplit("_", 1)[1]), Path(out))
        timing_path = folder / "timing.json"
        timing = json.loads(timing_path.read_text()) if timing_path.exists() else {}
        wall, cpu = time.perf_counter(), time.process_time()
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # the case's notes, as for railcyc run
            summary = run_settlement(runs[name], folder, progress=False, plot=True)
        if timing.get("iterations") != summary["iterations"]:  # this call did the work left
            timing = {
                "wall_s": timing.get("wall_s", 0.0) + time.perf_counter() - wall,
                "cpu_s": timing.get("cpu_s", 0.0) + time.process_time() - cpu,
                "iterations": summary["iterations"],
            }
            timing_path.write_text(json.dumps(timing) + "\n")


def sleeper_mean(data: dict, key: str) -> np.ndarray:
    """(iterations + 1, sleepers): the mean of ``key`` over each sleeper's supports."""
    sleeper = data["sleeper"]
    n = int(sleeper.max()) + 1
    return np.array(
        [np.bincount(sleeper, weights=v, minlength=n) / np.bincount(sleeper) for v in data[key]]
    )


def numbers(folder: Path) -> dict:
    data = dict(np.load(folder / "settlement.npz"))
    summary = json.loads((folder / "summary.json").read_text())
    timing = json.loads((folder / "timing.json").read_text())
    level = sleeper_mean(data, "settlement_m")
    gap = sleeper_mean(data, "gap_m")
    force = sleeper_mean(data, "peak_force_n")
    near = [VOID - 1, VOID + 1]
    return {
        "passages": data["passages"].tolist(),
        "void_gap_mm": (gap[:, VOID] * 1e3).tolist(),
        "neighbour_settlement_mm": (level[:, near].mean(axis=1) * 1e3).tolist(),
        "far_settlement_mm": (level[:, FAR] * 1e3).tolist(),
        "void_peak_force_kn": (force[:, VOID] / 1e3).tolist(),
        "neighbour_peak_force_kn": (force[:, near].mean(axis=1) / 1e3).tolist(),
        "far_peak_force_kn": (force[:, FAR] / 1e3).tolist(),
        "hanging_sleepers": data["hanging_sleepers"].tolist(),
        "level_std_mm": (data["level_std_m"] * 1e3).tolist(),
        "laps_per_iteration": summary["laps_per_iteration"],
        "iterations": summary["iterations"],
        # the measuring and settling laps of the steps (an adaptive run: of every step tried)
        "laps": summary.get("laps", summary["laps_per_iteration"] * summary["iterations"]),
        "steps": summary.get("steps", summary["iterations"]),
        "refused_steps": summary.get("refused_steps", 0),
        "wall_s": timing["wall_s"],
        "cpu_s": timing["cpu_s"],
    }


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default="runs/settlement-study", help="the runs' folder")
    parser.add_argument("--json", help="also write the numbers here (docs/page_numbers.py)")
    parser.add_argument("--figures", help="also copy the figures here (docs/page_numbers.py)")
    args = parser.parse_args(argv)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    with ProcessPoolExecutor(max_workers=len(GROUPS)) as pool:
        list(pool.map(_run_group, GROUPS, [str(out)] * len(GROUPS)))
    output = {
        "case": STUDY.name,
        "void_sleeper": VOID,
        "far_sleeper": FAR,
        "base_speed_m_per_s": BASE_M_PER_S,
        "runs": {name: numbers(out / name) for name in all_runs()},
    }
    _figures(out, output)
    text = json.dumps(output, indent=1)
    print(text)
    if args.json:
        Path(args.json).write_text(text + "\n")
    if args.figures:
        for name in FIGURES:
            shutil.copyfile(out / name, Path(args.figures) / name)
    return 0


def _figures(out: Path, output: dict) -> None:
    from railcyc.plot import new_figure, save_figure

    runs = output["runs"]
    fig, ax = new_figure()
    for i, v in enumerate(SPEEDS_M_PER_S):
        lines = (
            ("void", "void_gap_mm", "o-", "gap, one RK4 step"),
            ("void_steps", "void_gap_mm", "x-", f"gap, {STEPS} Euler steps"),
            ("void", "neighbour_settlement_mm", "s--", "settlement of its neighbours"),
            ("void", "far_settlement_mm", "^:", "settlement far from it"),
            ("uniform", "far_settlement_mm", "-", "settlement of the uniform track"),
        )
        if v == BASE_M_PER_S:
            lines += (("void_adaptive", "void_gap_mm", "d-", "gap, adaptive Euler steps"),)
        for run, key, style, label in lines:
            r = runs[f"{run}_{v:g}"]
            ax.plot(r["passages"], r[key], style, color=f"C{i}", label=f"{label}, {v:g} m/s")
    save_figure(
        fig,
        ax,
        out / "settlement_void.png",
        "passages of the car",
        "gap under sleeper 30, settlement [mm]",
        "A 1 mm void under sleeper 30 of the default track under a car",
    )

    fig, ax = new_figure()
    for name, label, _ in SENSITIVITY:
        r = runs[f"{name}_{BASE_M_PER_S:g}"]
        ax.plot(r["passages"], r["void_gap_mm"], "o-", label=label)
    save_figure(
        fig,
        ax,
        out / "settlement_sensitivity.png",
        "passages of the car",
        "gap under sleeper 30 [mm]",
        f"The void's gap against the law's coefficients ({BASE_M_PER_S:g} m/s, Euler steps)",
    )
    shutil.copyfile(
        out / f"void_{BASE_M_PER_S:g}" / "settlement_along_track.png",
        out / "settlement_study_along_track.png",
    )


def _row(name: str, r: dict, k: int) -> str:
    return (
        f"| {name} | {r['passages'][k]:.0f} | {r['void_gap_mm'][k]:.3f} | "
        f"{r['neighbour_settlement_mm'][k]:.3f} | {r['far_settlement_mm'][k]:.3f} | "
        f"{r['void_peak_force_kn'][k]:.1f} | "
        f"{r['neighbour_peak_force_kn'][k]:.1f} | {r['far_peak_force_kn'][k]:.1f} | "
        f"{r['hanging_sleepers'][k]} |"
    )


HEADER = (
    "| run | passages | gap under sleeper 30 (mm) | settlement of sleepers 29 and 31 (mm) | "
    "settlement of sleeper 0 (mm) | peak ballast force, 30 (kN) | peak ballast force, 29 and "
    "31 (kN) | peak ballast force, 0 (kN) | hanging sleepers |\n"
    "|---|---|---|---|---|---|---|---|---|"
)


def render_blocks(output: dict) -> dict:
    """The tables docs/settlement.md quotes (docs/page_numbers.py fills them in)."""
    runs = output["runs"]
    rows = []
    for v in SPEEDS_M_PER_S:
        for kind, label in (
            ("void", "void, one RK4 step"),
            ("void_steps", f"void, {STEPS} Euler steps"),
            ("void_adaptive", f"void, adaptive Euler steps ({ADAPTIVE_TOLERANCE_M:g} m)"),
            ("uniform", "uniform"),
        ):
            if f"{kind}_{v:g}" not in runs:
                continue
            r = runs[f"{kind}_{v:g}"]
            rows += [_row(f"{label}, {v:g} m/s", r, k) for k in range(len(r["passages"]))]
    sensitivity = [HEADER]
    for name, label, _ in SENSITIVITY:
        r = runs[f"{name}_{BASE_M_PER_S:g}"]
        sensitivity.append(_row(label, r, len(r["passages"]) - 1))
    cost = (
        "| run | steps (refused) | laps | wall (s) | CPU (s) | CPU per lap (s) |\n"
        "|---|---|---|---|---|---|\n"
        + "\n".join(
            f"| {name} | {r['steps']} ({r['refused_steps']}) | {r['laps']} | "
            f"{r['wall_s']:.0f} | {r['cpu_s']:.0f} | {r['cpu_s'] / r['laps']:.1f} |"
            for name, r in runs.items()
        )
    )
    run = output.get("provenance", {})
    if run:
        cost += (
            f"\n\nMeasured {run['date']} on {run['machine']} (load average "
            f"{run['load_average']:g} at the end; the runs in {len(GROUPS)} processes side by "
            "side)."
        )
    base = f"{BASE_M_PER_S:g}"
    one, fine, euler, adaptive = (
        runs[f"{k}_{base}"] for k in ("void", "void_steps", "void_euler", "void_adaptive")
    )
    ratio = [
        runs[f"void_steps_{v:g}"]["neighbour_settlement_mm"][-1]
        / runs[f"uniform_{v:g}"]["far_settlement_mm"][-1]
        for v in SPEEDS_M_PER_S
    ]
    findings = (
        f"At {base} m/s the void's gap after {fine['passages'][-1]:.0f} passages is "
        f"{one['void_gap_mm'][-1]:.2f} mm by one RK4 step, {euler['void_gap_mm'][-1]:.2f} mm by "
        f"one Euler step and {fine['void_gap_mm'][-1]:.2f} mm by {STEPS} Euler steps (from "
        f"{fine['void_gap_mm'][0]:.2f} mm); adaptive Euler steps (at most "
        f"{ADAPTIVE_TOLERANCE_M * 1e6:g} um of estimated error per {fine['passages'][1]:.0f} "
        f"passages) give {adaptive['void_gap_mm'][-1]:.2f} mm in {adaptive['steps']} steps "
        f"({adaptive['refused_steps']} refused, {adaptive['laps']} laps). By the {STEPS} steps "
        "its neighbours settle "
        + " and ".join(f"{r:.2f}" for r in ratio)
        + " times as far as the uniform track at "
        + " and ".join(f"{v:g}" for v in SPEEDS_M_PER_S)
        + " m/s, which settles by "
        + " and ".join(
            f"{runs[f'uniform_{v:g}']['far_settlement_mm'][-1]:.3f}" for v in SPEEDS_M_PER_S
        )
        + " mm."
    )
    return {
        "findings": findings,
        "runs": HEADER + "\n" + "\n".join(rows),
        "sensitivity": "\n".join(sensitivity),
        "cost": cost,
    }


if __name__ == "__main__":
    sys.exit(main())
