"""The kernel with the residual flexibility R (``rail.residual_flexibility = true``): the
measurements of docs/residual-flexibility.md, "In the kernel".

    nice python docs/residual_kernel.py            # static, impact, harmonics and cost
    nice python docs/residual_kernel.py harmonics  # one of them

1. The static start (wheelset, gravity on, 20 bays) against the modes alone below 40 kHz.
2. The hanging-sleeper impact (1 mm, 40 m/s, the window of tests/test_standard_preset.py):
   the half-track on 60 bays and the two-rail track on 20, the paper's modes + R against the
   standard preset's modes alone and its 2x and 4x harmonics (the modes-only references).
3. The sleeper-passing harmonics k = 1..8 of the contact force on a smooth half-track (the
   `paper` preset's track and wheel, 40 bays, 18 m/s), over 11 bays from 3 m of travel, against
   the modes alone below 40 kHz.
4. The mean tangential forces of a yawed (2 mrad) and of a driven (creepage 2e-3) wheelset on
   20 bays at 40 m/s, from 0.03 s to 0.1 s, against the standard preset with and without R.
5. The cost per simulated second: the paper's modes + R against the paper's modes alone and the
   standard preset, alternating runs of the same case.

In 2-4 "the standard preset" is its modes-only content before R
(``railcyc.studies.convergence.modes_only_standard``: every mode below 20 kHz, 4 kHz laterally),
the reference those tables were measured against; the preset itself is now that of 6.
6. ``references``: the references of the standard preset's accuracy bars, computed once and
   stored in tests/data/standard_references.json (a few minutes): every bar case of
   ``railcyc.studies.convergence.BAR_CASES`` with every mode below 40 kHz (no R) and with four
   times the standard preset's harmonics plus R. ``bars`` runs the standard preset on the same
   cases and prints it against both (seconds); tests/test_standard_bars.py holds it to the
   bars.

    nice python docs/residual_kernel.py references   # rewrites the stored references
    nice python docs/residual_kernel.py references corrugation_growth  # that case alone
    nice python docs/residual_kernel.py bars
"""

from __future__ import annotations

import datetime
import json
import platform
import sys
import time
import warnings
from pathlib import Path

import numpy as np

from railcyc.case import resolve_case
from railcyc.run.simulate import Simulation
from railcyc.studies.convergence import (
    BAR_CASES,
    REFERENCE_MODELS,
    hanging_sleeper_extremes,
    highest_harmonics,
    mean_creep_forces,
    merge_tables,
    modes_only_standard,
    sleeper_passing_harmonics,
    standard_bars,
)

REFERENCES = Path(__file__).resolve().parents[1] / "tests" / "data" / "standard_references.json"

BAY_M = 0.6


def _static_rail_displacement(rail: dict, x_m: float) -> float:
    """The rail head's vertical displacement at wheel 0 after the static start of the paper's
    case on 20 bays with the wheelset at ``x_m`` and the ``[rail]`` keys ``rail``."""
    user = {"preset": "paper", "track": {"bays": 20}, "run": {"start_position_m": x_m}}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)
        sim = Simulation(resolve_case({**user, "rail": rail}), check_stability=False)
    return float(sim.static_contact.rail_displacement_at_contact_m[0])


def static_table() -> None:
    print("Static rail head displacement at the contact under the wheelset (gravity on, 20")
    print("bays), against the modes alone with every mode below 40 kHz:")
    print()
    paper = {"modes_vertical": 34, "modes_lateral": 34, "modes_torsion": 34}
    rows = {
        "paper's content, modes alone": paper,
        "paper's content + R": {**paper, "residual_flexibility": True},
        "standard preset": {"max_frequency_hz": 20000.0, "max_frequency_lateral_hz": 4000.0},
    }
    positions = {"over a sleeper": 10.5 * BAY_M, "mid-span": 10.0 * BAY_M}
    ref = {
        w: _static_rail_displacement({"max_frequency_hz": 40000.0}, x) for w, x in positions.items()
    }
    print("| model | " + " | ".join(positions) + " |")
    print("|---|---|---|")
    for name, rail in rows.items():
        cells = [
            f"{100 * (_static_rail_displacement(rail, x) / ref[w] - 1):+.3f} %"
            for w, x in positions.items()
        ]
        print(f"| {name} | " + " | ".join(cells) + " |", flush=True)
    print()


def impact_table() -> None:
    print("Hanging-sleeper impact (1 mm, 40 m/s): max and min contact force over the static load")
    print()
    print("| track | model | max / static | min / static | wall s |")
    print("|---|---|---|---|---|")
    for label, track in (
        ("1 rail, 60 bays", {"rails": 1, "bays": 60}),
        ("2 rails, 20 bays", {"rails": 2, "bays": 20}),
    ):
        standard = modes_only_standard({"track": track})
        n = highest_harmonics(standard)
        rows = [
            ("paper's modes", {"preset": "paper", "track": track}),
            (
                "paper's modes + R",
                {"preset": "paper", "track": track, "rail": {"residual_flexibility": True}},
            ),
            ("standard (modes alone)", standard),
            (
                "standard, 4x harmonics",
                {**standard, "rail": {f"modes_{d}": 8 * h for d, h in n.items()}},
            ),
        ]
        if track["bays"] == 20:  # the paper's content on 20 bays: its 60-bay cut-offs
            counts = {"modes_vertical": 34, "modes_lateral": 34, "modes_torsion": 34}
            rows[0] = (rows[0][0], {**rows[0][1], "rail": counts})
            rows[1] = (rows[1][0], {**rows[1][1], "rail": {**counts, "residual_flexibility": True}})
        for name, user in rows:
            t0 = time.perf_counter()
            mx, mn = hanging_sleeper_extremes(user)
            wall = time.perf_counter() - t0
            print(f"| {label} | {name} | {mx:.5f} | {mn:.5f} | {wall:.0f} |", flush=True)
    print()


def _sleeper_passing(user: dict, speed_m_per_s: float = 18.0) -> tuple:
    """Amplitudes (N) of the contact force's harmonics k = 1..8 of the bay over 11 whole bays
    from 3 m of travel, and the force's range over them (N), on 40 bays of one rail."""
    run = {"speed_m_per_s": speed_m_per_s, "record_every": 1, "start_position_m": 0.0}
    return sleeper_passing_harmonics(
        merge_tables(user, {"track": {"rails": 1, "bays": 40}, "run": run})
    )


def harmonics_table() -> None:
    print("Sleeper-passing harmonics of the contact force, smooth half-track (paper's track and")
    print("wheel, 40 bays, 18 m/s), amplitudes in N over 11 bays from 3 m:")
    print()
    rows = {
        "paper's modes": {"preset": "paper"},
        "paper's modes + R": {"preset": "paper", "rail": {"residual_flexibility": True}},
        "standard (modes alone)": modes_only_standard({}),
        "standard + R": modes_only_standard({"rail": {"residual_flexibility": True}}),
        "modes below 40 kHz": modes_only_standard({"rail": {"max_frequency_hz": 40000.0}}),
    }
    print("| model | " + " | ".join(f"k={k}" for k in range(1, 9)) + " | range |")
    print("|---|" + "---|" * 9)
    for name, user in rows.items():
        amps, span = _sleeper_passing(user)
        cells = " | ".join(f"{a:.0f}" for a in amps)
        print(f"| {name} | {cells} | {span:.0f} |", flush=True)
    print()


def _mean_creep_forces(user: dict, vehicle: dict) -> tuple:
    run = {"speed_m_per_s": 40.0, "record_every": 5}
    over = {"track": {"rails": 2, "bays": 20}, "vehicle": vehicle, "run": run}
    return mean_creep_forces(merge_tables(user, over))


def tangential_table() -> None:
    print("Mean tangential forces on wheel 0 (N), 20 bays, 40 m/s, from 0.03 s to 0.1 s:")
    print()
    paper = {"modes_vertical": 34, "modes_lateral": 34, "modes_torsion": 34}
    rows = {
        "paper's content": {"preset": "paper", "rail": paper},
        "paper's content + R": {
            "preset": "paper",
            "rail": {**paper, "residual_flexibility": True},
        },
        "standard (modes alone)": modes_only_standard({}),
        "standard + R": modes_only_standard({"rail": {"residual_flexibility": True}}),
    }
    print("| model | yawed: lateral | driven: longitudinal |")
    print("|---|---|---|")
    for name, user in rows.items():
        lateral = _mean_creep_forces(user, {"yaw_angle_rad": 2e-3})[1]
        longitudinal = _mean_creep_forces(user, {"traction_creepage": 2e-3})[0]
        print(f"| {name} | {lateral:.0f} | {longitudinal:.0f} |", flush=True)
    print()


def cost_table(repeats: int = 3, duration_s: float = 0.05) -> None:
    print(f"Cost of the main job's case (wheelset, 60 bays, two rails), {duration_s} s simulated,")
    print(f"the fastest of {repeats} alternating runs, CPU seconds per simulated second:")
    print()
    cases = {
        "paper": {"preset": "paper"},
        "paper + R": {"preset": "paper", "rail": {"residual_flexibility": True}},
        "standard": {},
    }
    sims = {}
    for name, user in cases.items():
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", UserWarning)
            t0 = time.process_time()
            sims[name] = Simulation(resolve_case(user))
            sims[name + " build"] = time.process_time() - t0
    best = {name: np.inf for name in cases}
    for _ in range(repeats):
        for name in cases:
            t0 = time.process_time()
            sims[name].run(duration_s)
            best[name] = min(best[name], time.process_time() - t0)
    print("| case | step [s] | build CPU [s] | CPU per simulated s |")
    print("|---|---|---|---|")
    for name in cases:
        sim = sims[name]
        print(
            f"| {name} | {sim.time_step_s:g} | {sims[name + ' build']:.2f} | "
            f"{best[name] / duration_s:.2f} |"
        )
    print()


def write_references(only: list) -> None:
    """Every bar case with both reference models, stored with what made them; with case names
    ``only``, those cases alone, merged into the stored file (the other cases kept as stored)."""
    names = only or list(BAR_CASES)
    out: dict = json.loads(REFERENCES.read_text()) if only else {}
    out.update(
        {
            "command": "nice python docs/residual_kernel.py references",
            "made": datetime.date.today().isoformat(),
            "machine": f"{platform.machine()}, {platform.system()}",
            "models": REFERENCE_MODELS,
        }
    )
    # the 4x reference is four times these: a standard preset of other modes needs new ones
    harmonics = out.setdefault("standard_harmonics", {})
    harmonics.update({name: highest_harmonics(BAR_CASES[name]) for name in names})
    for name in REFERENCE_MODELS:
        t0 = time.perf_counter()
        out.setdefault(name, {}).update(standard_bars(name, only=names))
        print(f"{name}: {time.perf_counter() - t0:.0f} s wall", flush=True)
    REFERENCES.parent.mkdir(exist_ok=True)
    REFERENCES.write_text(json.dumps(out, indent=1) + "\n")
    print(f"wrote {REFERENCES}")


def _pair(value, refs) -> str:
    return ", ".join(f"{value - r:+.5f}" for r in refs)


def measure() -> dict:
    """The standard preset on every bar case, beside the stored references (a page_numbers
    source: docs/residual-flexibility.md, "The accuracy bars")."""
    stored = json.loads(REFERENCES.read_text())
    return {
        "standard": standard_bars(),
        "references": {name: stored[name] for name in REFERENCE_MODELS},
        "references_made": stored["made"],
    }


def render_blocks(output: dict) -> dict:
    std, refs = output["standard"], list(output["references"].values())
    rows = [
        "| bar | standard | modes below 40 kHz | 4x modes + R | standard minus each |",
        "|---|---|---|---|---|",
    ]
    labels = {"impact_1_rail": "impact, 1 rail", "impact_2_rails": "impact, 2 rails"}
    for name, label in labels.items():
        for i, what in enumerate(("max", "min")):
            v, r = std[name][i], [ref[name][i] for ref in refs]
            rows.append(
                f"| {label}: {what} / static | {v:.5f} | {r[0]:.5f} | {r[1]:.5f} | {_pair(v, r)} |"
            )
    yawed = "impact_2_rails_yawed"
    for channel, label in (("normal_force_n", "normal"), ("lateral_force_n", "lateral")):
        for i, what in enumerate(("max", "min")):
            v, r = std[yawed][channel][i], [ref[yawed][channel][i] for ref in refs]
            rows.append(
                f"| impact, 2 rails, 2 mrad: {label} {what} / static | {v:.5f} | {r[0]:.5f} | "
                f"{r[1]:.5f} | {_pair(v, r)} |"
            )
    harm = [std["sleeper_passing"]["harmonics_n"]] + [
        ref["sleeper_passing"]["harmonics_n"] for ref in refs
    ]
    for k in range(8):
        v, r = harm[0][k], [h[k] for h in harm[1:]]
        rel = ", ".join(f"{100 * (v / x - 1):+.1f} %" for x in r)
        rows.append(
            f"| sleeper passing: k = {k + 1} [N] | {v:.1f} | {r[0]:.1f} | {r[1]:.1f} | {rel} |"
        )
    span = [std["sleeper_passing"]["range_n"]] + [ref["sleeper_passing"]["range_n"] for ref in refs]
    rel = ", ".join(f"{100 * (span[0] / x - 1):+.1f} %" for x in span[1:])
    rows.append(
        f"| sleeper passing: range [N] | {span[0]:.0f} | {span[1]:.0f} | {span[2]:.0f} | {rel} |"
    )
    for name, channel, label in (
        ("yawed", "lateral_force_n", "yawed 2 mrad: mean lateral force [N]"),
        ("driven", "longitudinal_force_n", "driven 2e-3: mean longitudinal force [N]"),
    ):
        v, r = std[name][channel], [ref[name][channel] for ref in refs]
        rel = ", ".join(f"{100 * (v / x - 1):+.2f} %" for x in r)
        rows.append(f"| {label} | {v:.0f} | {r[0]:.0f} | {r[1]:.0f} | {rel} |")
    growth = [std["corrugation_growth"]] + [ref["corrugation_growth"] for ref in refs]
    for i, wavelength in enumerate(growth[0]["wavelength_mm"]):
        v, r = growth[0]["growth_db_per_1e6"][i], [g["growth_db_per_1e6"][i] for g in growth[1:]]
        rel = ", ".join(f"{100 * (v / x - 1):+.1f} %" for x in r)
        rows.append(
            f"| corrugation growth, {wavelength:.1f} mm [dB per 10^6 passages] | {v:.1f} | "
            f"{r[0]:.1f} | {r[1]:.1f} | {rel} |"
        )
    return {"bars": "\n".join(rows)}


def bars_table() -> None:
    """The standard preset on every bar case against the stored references."""
    print(render_blocks(measure())["bars"])
    print()


if __name__ == "__main__" and "--json" in sys.argv:
    sys.path.insert(0, str(Path(__file__).resolve().parent))
    from page_numbers import script_main  # docs/, this script's folder

    script_main(__doc__, measure, render_blocks)
elif __name__ == "__main__":
    which = sys.argv[1:] or ["static", "impact", "harmonics", "tangential", "cost"]
    t0 = time.perf_counter()
    if "static" in which:
        static_table()
    if "impact" in which:
        impact_table()
    if "harmonics" in which:
        harmonics_table()
    if "tangential" in which:
        tangential_table()
    if "cost" in which:
        cost_table()
    if "references" in which:
        write_references([name for name in which if name in BAR_CASES])
    if "bars" in which:
        bars_table()
    print(f"wall {time.perf_counter() - t0:.0f} s")
