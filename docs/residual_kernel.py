"""The kernel with the residual flexibility R (``rail.residual_flexibility = true``): the
measurements of docs/residual-flexibility.md, "In the kernel" and "The accuracy bars". A fast
source of docs/page_numbers.py (its blocks are the tables of both parts, with their findings):

    python docs/page_numbers.py regenerate residual_kernel  # every block (2-3 min on 2 cores)
    nice python docs/residual_kernel.py static impact harmonics tangential  # print these
    nice python docs/residual_kernel.py cost       # the cost table (a timing: not on the page)

The models (``PAPER`` ... ``MODES_ONLY_4X``): the ``paper`` preset, the paper's modes + R, the
``standard`` preset (the default: its modes + R), and, kept for history, the standard preset's
modes-only content before R (``railcyc.studies.convergence.modes_only_standard``: every mode
below 20 kHz, 4 kHz laterally, no R, 1.8e-5 s), against which R was first measured.

1. ``static``: the static start (wheelset, gravity on, 20 bays) against the modes alone below
   40 kHz.
2. ``impact``: the hanging-sleeper impact (1 mm, 40 m/s, the window of
   tests/test_standard_preset.py, every step recorded) on the half-track on 60 and 20 bays and
   the two-rail track on 20, against the modes-only content's 4x harmonics.
3. ``harmonics``: the sleeper-passing harmonics k = 1..8 of the contact force on a smooth
   half-track (the `paper` preset's track and wheel, 40 bays, 18 m/s), over 11 bays from 3 m of
   travel, against the modes alone below 40 kHz.
4. ``tangential``: the mean tangential forces of a yawed (2 mrad) and of a driven (creepage
   2e-3) wheelset on 20 bays at 40 m/s, from 0.03 s to 0.1 s.
5. ``cost``: the cost per simulated second: the paper's modes + R against the paper's modes
   alone and the standard preset, alternating runs of the same case.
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
from railcyc.model import build_model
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


#: The paper's modal content on a 20-bay ring: its 60-bay cut-offs (35 modes per direction).
PAPER_20 = {"modes_vertical": 34, "modes_lateral": 34, "modes_torsion": 34}
#: The models of the tables, by the label the page gives them: the ``paper`` preset, the paper's
#: modes + R, the ``standard`` preset (the default: its modes + R), and, kept for history, the
#: standard preset's modes-only content before R (``modes_only_standard``: every mode below
#: 20 kHz, 4 kHz laterally, no R, 1.8e-5 s), against which R was first measured.
PAPER = "paper"
PAPER_R = "paper + R"
STANDARD = "standard (default)"
MODES_ONLY = "modes-only standard (before R)"
MODES_ONLY_R = "modes-only standard + R"
MODES_40KHZ = "modes below 40 kHz"
MODES_ONLY_4X = "modes-only standard, 4x harmonics"


def _paper(rail: dict, residual: bool) -> dict:
    return {"preset": "paper", "rail": {**rail, "residual_flexibility": True} if residual else rail}


def _static_rail_displacement(user: dict, x_m: float) -> float:
    """The rail head's vertical displacement at wheel 0 after the static start of ``user`` on 20
    bays with the wheelset at ``x_m``."""
    user = merge_tables(user, {"track": {"bays": 20}, "run": {"start_position_m": x_m}})
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)
        sim = Simulation(resolve_case(user), check_stability=False)
    return float(sim.static_contact.rail_displacement_at_contact_m[0])


POSITIONS = {"over a sleeper": 10.5 * BAY_M, "mid-span": 10.0 * BAY_M}


def static_errors() -> dict:
    """The static start's rail head displacement at the contact under the wheelset (gravity on,
    20 bays), per model and position, relative to the modes alone below 40 kHz (%)."""
    rows = {
        PAPER: _paper(PAPER_20, False),
        PAPER_R: _paper(PAPER_20, True),
        STANDARD: {},
        MODES_ONLY: modes_only_standard({}),
    }
    reference = {"preset": "paper", "rail": {"max_frequency_hz": 40000.0}}
    ref = {w: _static_rail_displacement(reference, x) for w, x in POSITIONS.items()}
    return {
        name: {
            w: 100 * (_static_rail_displacement(user, x) / ref[w] - 1) for w, x in POSITIONS.items()
        }
        for name, user in rows.items()
    }


IMPACT_TRACKS = {
    "1 rail, 60 bays": {"rails": 1, "bays": 60},
    "1 rail, 20 bays": {"rails": 1, "bays": 20},
    "2 rails, 20 bays": {"rails": 2, "bays": 20},
}


def impact_extremes() -> dict:
    """Hanging-sleeper impact (1 mm, 40 m/s, every step recorded): max and min contact force
    over the static load, per track and model."""
    out = {}
    for label, track in IMPACT_TRACKS.items():
        over = {"track": track, "run": {"record_every": 1}}
        modes_only = modes_only_standard(over)
        n = highest_harmonics(modes_only)
        paper = PAPER_20 if track["bays"] == 20 else {}  # on 20 bays its 60-bay cut-offs
        rows = {
            PAPER: merge_tables(_paper(paper, False), over),
            PAPER_R: merge_tables(_paper(paper, True), over),
            STANDARD: over,
            MODES_ONLY: modes_only,
            # counts instead of the cut-offs: four times the harmonics, still without R
            MODES_ONLY_4X: modes_only_standard(
                {**over, "rail": {f"modes_{d}": 8 * h for d, h in n.items()}}
            ),
        }
        out[label] = {name: list(hanging_sleeper_extremes(user)) for name, user in rows.items()}
    return out


def _sleeper_passing(user: dict, speed_m_per_s: float = 18.0) -> dict:
    """Amplitudes (N) of the contact force's harmonics k = 1..8 of the bay over 11 whole bays
    from 3 m of travel, and the force's range over them (N), on 40 bays of one rail."""
    run = {"speed_m_per_s": speed_m_per_s, "record_every": 1, "start_position_m": 0.0}
    user = merge_tables(user, {"track": {"rails": 1, "bays": 40}, "run": run})
    amps, span = sleeper_passing_harmonics(user)
    modes = build_model(resolve_case(user)).basis.n_modes
    return {"harmonics_n": amps, "range_n": span, "modes": int(modes)}


def sleeper_passing() -> dict:
    """The sleeper-passing harmonics of the contact force on the smooth half-track of the
    paper's track and wheel (40 bays, 18 m/s), per model."""
    rows = {
        PAPER: {"preset": "paper"},
        PAPER_R: _paper({}, True),
        STANDARD: {},
        MODES_ONLY: modes_only_standard({}),
        MODES_ONLY_R: modes_only_standard({"rail": {"residual_flexibility": True}}),
        MODES_40KHZ: modes_only_standard({"rail": {"max_frequency_hz": 40000.0}}),
    }
    return {name: _sleeper_passing(user) for name, user in rows.items()}


def _mean_creep_forces(user: dict, vehicle: dict) -> tuple:
    run = {"speed_m_per_s": 40.0, "record_every": 5}
    over = {"track": {"rails": 2, "bays": 20}, "vehicle": vehicle, "run": run}
    return mean_creep_forces(merge_tables(user, over))


def tangential_forces() -> dict:
    """The mean creep forces on wheel 0 (N) of a wheelset yawed by 2 mrad (lateral) and of one
    driven at a creepage of 2e-3 (longitudinal), 20 bays, 40 m/s, from 0.03 s to 0.1 s."""
    rows = {
        PAPER: _paper(PAPER_20, False),
        PAPER_R: _paper(PAPER_20, True),
        STANDARD: {},
        MODES_ONLY: modes_only_standard({}),
        MODES_ONLY_R: modes_only_standard({"rail": {"residual_flexibility": True}}),
    }
    return {
        name: {
            "yawed_lateral_n": _mean_creep_forces(user, {"yaw_angle_rad": 2e-3})[1],
            "driven_longitudinal_n": _mean_creep_forces(user, {"traction_creepage": 2e-3})[0],
        }
        for name, user in rows.items()
    }


#: The kernel's tables of docs/residual-flexibility.md, "In the kernel", by block.
KERNEL_TABLES = {
    "static": static_errors,
    "impact": impact_extremes,
    "harmonics": sleeper_passing,
    "tangential": tangential_forces,
}


def _render_static(static: dict) -> dict:
    rows = ["| model | " + " | ".join(POSITIONS) + " |", "|---|---|---|"]
    for name, errors in static.items():
        rows.append(f"| {name} | " + " | ".join(f"{errors[w]:+.3f} %" for w in POSITIONS) + " |")
    worst = {name: max(abs(v) for v in errors.values()) for name, errors in static.items()}
    findings = (
        f"The paper's modes alone miss the reference by up to {worst[PAPER]:.2f} %, with R by "
        f"{worst[PAPER_R]:.2f} %; the standard preset is within {worst[STANDARD]:.3f} % and the "
        f"modes-only content before R within {worst[MODES_ONLY]:.2f} %. The reference falls "
        "short by its own 1/N tail, and the thickness-shear family's part is one that only R "
        "holds: both are of the size of the errors with R."
    )
    return {"static": "\n".join(rows), "static_findings": findings}


def _render_impact(impact: dict) -> dict:
    names = list(next(iter(impact.values())))
    rows = ["| track | " + " | ".join(names) + " |", "|---|" + "---|" * len(names)]
    for label, models in impact.items():
        cells = [f"{models[n][0]:.5f}, {models[n][1]:.5f}" for n in names]
        rows.append(f"| {label} | " + " | ".join(cells) + " |")

    def off(name: str) -> float:  # largest distance from the 4x run, in % of the load
        return max(
            100 * abs(a - b)
            for models in impact.values()
            for a, b in zip(models[name], models[MODES_ONLY_4X])
        )

    findings = (
        f"Against the modes-only 4x runs, the paper's modes + R stay within {off(PAPER_R):.2f} % "
        f"of the load on one rail and on two, the standard preset within {off(STANDARD):.2f} % "
        f"and the modes-only content within {off(MODES_ONLY):.2f} % (bar: 0.3 %). The paper's "
        f"modes alone miss by up to {off(PAPER):.1f} %."
    )
    return {"impact": "\n".join(rows), "impact_findings": findings}


def _render_harmonics(harmonics: dict) -> dict:
    rows = [
        "| model | modes | " + " | ".join(f"k={k}" for k in range(1, 9)) + " | range |",
        "|---|---|" + "---|" * 9,
    ]
    for name, h in harmonics.items():
        cells = " | ".join(f"{a:.0f}" for a in h["harmonics_n"])
        rows.append(f"| {name} | {h['modes']} | {cells} | {h['range_n']:.0f} |")
    ref = harmonics[MODES_40KHZ]

    def off(name: str) -> tuple:  # largest relative miss over the harmonics, and the range's
        h = harmonics[name]
        worst = max(abs(a / b - 1) for a, b in zip(h["harmonics_n"], ref["harmonics_n"]))
        return 100 * worst, 100 * abs(h["range_n"] / ref["range_n"] - 1)

    def high(name: str) -> float:  # k = 6..8 against the reference's
        return sum(harmonics[name]["harmonics_n"][5:]) / sum(ref["harmonics_n"][5:])

    findings = (
        f"Against the modes below 40 kHz, the paper's modes + R are within {off(PAPER_R)[0]:.1f} "
        f"% on every harmonic and {off(PAPER_R)[1]:.1f} % on the range, the standard preset "
        f"within {off(STANDARD)[0]:.1f} % and {off(STANDARD)[1]:.1f} %. Without R the modes miss "
        "k = 6..8, which come from the rail's local deflection between the seat and the wheel: "
        f"the paper's modes give {high(PAPER):.2f} and the modes-only content before R "
        f"{high(MODES_ONLY):.2f} of the reference's sum of them. The two references (the 40 kHz "
        f"modes and the modes-only content + R, {harmonics[MODES_ONLY_R]['modes']} modes "
        f"against the paper's {harmonics[PAPER]['modes']}) differ by "
        f"{off(MODES_ONLY_R)[1]:.1f} % on the range themselves."
    )
    return {"harmonics": "\n".join(rows), "harmonics_findings": findings}


def _render_tangential(tangential: dict) -> dict:
    rows = ["| model | yawed: lateral | driven: longitudinal |", "|---|---|---|"]
    for name, t in tangential.items():
        rows.append(f"| {name} | {t['yawed_lateral_n']:.0f} | {t['driven_longitudinal_n']:.0f} |")

    def off(name: str) -> float:  # largest relative distance from the modes-only content (%)
        return max(
            100 * abs(tangential[name][k] / tangential[ref][k] - 1)
            for ref in (MODES_ONLY, MODES_ONLY_R)
            for k in ("yawed_lateral_n", "driven_longitudinal_n")
        )

    findings = (
        f"The paper's content + R is within {off(PAPER_R):.2f} % of the modes-only content before "
        f"R, with and without R, and the standard preset within {off(STANDARD):.2f} %."
    )
    return {"tangential": "\n".join(rows), "tangential_findings": findings}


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


RENDERERS = {
    "static": _render_static,
    "impact": _render_impact,
    "harmonics": _render_harmonics,
    "tangential": _render_tangential,
}


def _pair(value, refs) -> str:
    return ", ".join(f"{value - r:+.5f}" for r in refs)


def measure(parts=None) -> dict:
    """The standard preset on every bar case, beside the stored references
    (docs/residual-flexibility.md, "The accuracy bars"), and the kernel's tables of "In the
    kernel" (``parts``: some of ``KERNEL_TABLES``; default every one)."""
    stored = json.loads(REFERENCES.read_text())
    out = {
        "standard": standard_bars(),
        "references": {name: stored[name] for name in REFERENCE_MODELS},
        "references_made": stored["made"],
    }
    out["kernel"] = {
        name: KERNEL_TABLES[name]() for name in (KERNEL_TABLES if parts is None else parts)
    }
    return out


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
    blocks = {"bars": "\n".join(rows), "bars_findings": _bars_findings(std, refs)}
    for name, table in output.get("kernel", {}).items():
        blocks.update(RENDERERS[name](table))
    return blocks


def _bars_findings(std: dict, refs: list) -> str:
    """The bar table's findings: each bar's largest distance from either reference, and the
    references' own distance from each other."""

    def impact(name, pick=lambda v: v):
        ours = pick(std[name])
        theirs = [pick(ref[name]) for ref in refs]
        worst = max(abs(v - r[i]) for r in theirs for i, v in enumerate(ours))
        apart = max(abs(a - b) for a, b in zip(*theirs))
        return 100 * worst, 100 * apart

    def relative(values, references):
        return 100 * max(abs(v / r - 1) for ref in references for v, r in zip(values, ref))

    one, one_apart = impact("impact_1_rail")
    two, two_apart = impact("impact_2_rails")
    yawed = "impact_2_rails_yawed"
    normal, _ = impact(yawed, lambda v: v["normal_force_n"])
    lateral, _ = impact(yawed, lambda v: v["lateral_force_n"])
    harm = [ref["sleeper_passing"]["harmonics_n"] for ref in refs]
    span = [[ref["sleeper_passing"]["range_n"]] for ref in refs]
    harmonics = relative(std["sleeper_passing"]["harmonics_n"], harm)
    range_ = relative([std["sleeper_passing"]["range_n"]], span)
    apart_harm = max(relative(harm[0], harm[1:]), relative(span[0], span[1:]))
    creep = max(
        relative(
            [std["yawed"]["lateral_force_n"]], [[r["yawed"]["lateral_force_n"]] for r in refs]
        ),
        relative(
            [std["driven"]["longitudinal_force_n"]],
            [[r["driven"]["longitudinal_force_n"]] for r in refs],
        ),
    )
    growth = [g["corrugation_growth"]["growth_db_per_1e6"] for g in [std] + refs]
    peak = [100 * (growth[0][0] / g[0] - 1) for g in growth[1:]]
    spread = [100 * abs(growth[1][i] / growth[2][i] - 1) for i in range(len(growth[0]))]
    wavelength = std["corrugation_growth"]["wavelength_mm"][0]
    return (
        f"Every bar holds: the impacts within {max(one, two):.3f} % of the load (bar: 0.3 %), "
        f"the yawed impact's normal force within {normal:.2f} % and its lateral creep force, "
        f"which does not act through R, within {lateral:.2f} % (bar 1 %), the harmonics within "
        f"{harmonics:.1f} % (bar: 15 % + 10 N), the range within {range_:.1f} % (bar: 10 %), "
        f"the mean creep forces within {creep:.2f} % (bar: 1 %), and the corrugation growth at "
        f"the peak band ({wavelength:.1f} mm) {peak[0]:+.1f} % and {peak[1]:+.1f} % off the "
        "two references (bar: 5 %). The two references agree with each other to "
        f"{max(one_apart, two_apart):.2f} % of the load on the impacts, {apart_harm:.1f} % on "
        f"the harmonics and the range, and {spread[0]:.1f} % on the growth at the peak band "
        f"({', '.join(f'{x:.1f}' for x in spread[1:])} % at the shorter two)."
    )


def bars_table() -> None:
    """The standard preset on every bar case against the stored references."""
    print(render_blocks(measure(parts=()))["bars"])
    print()


if __name__ == "__main__" and "--json" in sys.argv:
    sys.path.insert(0, str(Path(__file__).resolve().parent))
    from page_numbers import script_main  # docs/, this script's folder

    script_main(__doc__, measure, render_blocks)
elif __name__ == "__main__":
    which = sys.argv[1:] or [*KERNEL_TABLES, "cost"]
    t0 = time.perf_counter()
    for name in KERNEL_TABLES:
        if name in which:
            for block, text in RENDERERS[name](KERNEL_TABLES[name]()).items():
                print(f"--- {block}\n{text}\n", flush=True)
    if "cost" in which:
        cost_table()
    if "references" in which:
        write_references([name for name in which if name in BAR_CASES])
    if "bars" in which:
        bars_table()
    print(f"wall {time.perf_counter() - t0:.0f} s")
