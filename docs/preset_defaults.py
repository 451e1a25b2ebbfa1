"""The run's chunk and record intervals on each preset, as docs/case-format.md quotes them.

    python docs/preset_defaults.py --json OUT.json

The step is the one the run uses (the case's, or shorter where the stability check says so);
a chunk is ``railcyc.run.runner.CHUNK_STEPS`` steps, a record every ``run.record_every``.
"""

from __future__ import annotations

import argparse
import json
import warnings
from pathlib import Path

PRESETS = ("standard", "paper")


def measure() -> dict:
    from railcyc.case import resolve_case
    from railcyc.run.runner import CHUNK_STEPS
    from railcyc.run.simulate import Simulation

    out = {"chunk_steps": CHUNK_STEPS, "presets": {}}
    for preset in PRESETS:
        case = resolve_case({"preset": preset})
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            step = Simulation(case).time_step_s
        every = case["run"]["record_every"]
        out["presets"][preset] = {
            "time_step_s": step,
            "record_every": every,
            "record_interval_s": step * every,
            "chunk_s": step * CHUNK_STEPS,
        }
    return out


def render_blocks(output: dict) -> dict:
    def every(n: int) -> str:
        return "every step" if n == 1 else f"every {n} steps"

    rows = [
        f"| `{name}` | {p['time_step_s']:.3g} s | {p['record_interval_s']:.3g} s "
        f"({every(p['record_every'])}) | {p['chunk_s']:.3g} s |"
        for name, p in output["presets"].items()
    ]
    table = (
        f"A chunk is {output['chunk_steps']:,} steps; how much simulated time that is, and how "
        "often a record is kept, depends on the step of the preset:\n\n"
        "| preset | time step | a record every | a chunk holds |\n|---|---|---|---|\n"
        + "\n".join(rows)
    )
    return {"intervals": table}


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--json", required=True, help="where to write the numbers")
    parser.add_argument("--figures", help="unused: this source draws no figure")
    args = parser.parse_args(argv)
    Path(args.json).write_text(json.dumps(measure(), indent=1) + "\n")


if __name__ == "__main__":
    main()
