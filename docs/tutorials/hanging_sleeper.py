"""The hanging-sleeper tutorial's numbers (docs/tutorials/hanging-sleeper.md): the wheelset of
``examples/wheelset.toml`` over its hanging sleeper 30, with the ballast forces, pressures and
rail bending stresses the tutorial records.

    python docs/tutorials/hanging_sleeper.py    # about 15 s on 2 cores, lightly loaded

The run stops once the wheelset is two bays past the hanging sleeper (0.44 s of the case's 1.8).
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[2]
CASE = ROOT / "examples" / "wheelset.toml"
OUTPUT = {"ballast_force": [29, 30, 31], "pad_force": [30], "rail_bending": [29, 30]}


def measure() -> dict:
    if sys.version_info >= (3, 11):
        import tomllib
    else:  # pragma: no cover
        import tomli as tomllib

    from railcyc.case import resolve_case
    from railcyc.run.simulate import Simulation

    user = tomllib.loads(CASE.read_text())
    user["output"] = OUTPUT
    case = resolve_case(user)
    sim = Simulation(case)
    bay = case["track"]["bay_length_m"]
    hanging = case["ballast"]["gap"][0]["sleeper"]
    # from the start to two bays past the hanging sleeper's seat
    to_m = (hanging + 2.5) * bay - case["run"]["start_position_m"]
    out = sim.run(to_m / case["run"]["speed_m_per_s"])
    pressure = out["ballast_pressure_pa"]
    foot = out["rail_foot_stress_pa"][:, :, 0]
    head = out["rail_head_stress_pa"][:, :, 0]
    sections = [
        f"{where} {j}"
        for j in OUTPUT["rail_bending"]
        for where in ("over sleeper", "mid-span after")
    ]
    return {
        "speed_m_per_s": case["run"]["speed_m_per_s"],
        "bearing_area_m2": case["sleeper"]["bearing_area_m2"],
        "sleepers": OUTPUT["ballast_force"],
        "max_ballast_force_n": out["ballast_force_n"].max(axis=0).tolist(),
        "max_ballast_pressure_pa": pressure.max(axis=0).tolist(),
        "sections": sections,
        "max_foot_stress_pa": foot.max(axis=0).tolist(),
        "min_head_stress_pa": head.min(axis=0).tolist(),
        "simulated_s": float(np.asarray(out["time_s"])[-1]),
    }


def render_blocks(output: dict) -> dict:
    rows = [
        "| sleeper | greatest ballast force [kN] | greatest ballast pressure [kPa] |",
        "|---|---|---|",
    ]
    for j, f, p in zip(
        output["sleepers"], output["max_ballast_force_n"], output["max_ballast_pressure_pa"]
    ):
        rows.append(f"| {j} | {f / 1e3:.1f} | {p / 1e3:.0f} |")
    ballast = "\n".join(rows)
    rows = [
        "| rail section (left rail) | greatest foot stress [MPa] | least head stress [MPa] |",
        "|---|---|---|",
    ]
    for name, foot, head in zip(
        output["sections"], output["max_foot_stress_pa"], output["min_head_stress_pa"]
    ):
        rows.append(f"| {name} | {foot / 1e6:.1f} | {head / 1e6:.1f} |")
    return {"ballast": ballast, "rail": "\n".join(rows)}


if __name__ == "__main__":
    sys.path.insert(0, str(ROOT / "docs"))
    from page_numbers import script_main

    script_main(__doc__, measure, render_blocks)
