"""Newton steps and CPU of the static start, with and without R (docs/residual-flexibility.md).

    python benchmarks/static_start_cost.py                # this tree
    python benchmarks/static_start_cost.py --against DIR  # and another tree, alternating

The kernel's static solve (`static_equilibrium`) of `preset = "paper"` with
`rail.residual_flexibility = true` on 2 rails with rigid sleepers (the main job's case), on 1
rail and on 2 rails with flexible sleepers, and of the first two without R. Each case is solved
where the run solves it: at the start position and at the two positions of the quasi-static
start's difference quotient. Per solve: the Newton steps and the least CPU time of three calls
(`time.process_time`, the model built beforehand). With `--against DIR` (a tree with its
kernel built into `DIR/python/railcyc`) the two trees run alternately, each in its own
process, twice. Benchmarks are not tests: nothing here fails on a slow machine.
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

_SOLVE = """
import time, warnings
import numpy as np
from railcyc.case import resolve_case
from railcyc.model.assembly import build_model
from railcyc.run import simulate as sim

R = {"residual_flexibility": True}
CASES = {
    "paper + R, 2 rails, rigid sleepers": {"preset": "paper", "rail": R},
    "paper + R, 1 rail": {"preset": "paper", "track": {"rails": 1}, "rail": R},
    "paper + R, 2 rails, flexible sleepers": {
        "preset": "paper", "sleeper": {"model": "flexible"}, "rail": R
    },
    "paper, 2 rails, rigid sleepers": {"preset": "paper"},
    "paper, 1 rail": {"preset": "paper", "track": {"rails": 1}},
}
for name, case in CASES.items():
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        model = build_model(resolve_case(case))
    v = model.vehicle
    force = v.static_force(model.gravity_m_per_s2)
    no_ground = np.zeros_like(v.ground_stiffness)
    delta = sim.quasi_static_step_m(model)
    row = []
    for k, ground in [(0, v.ground_stiffness), (1, no_ground), (2, no_ground)]:
        core = sim._kernel(sim._moved(model, k * delta), static_force=force)
        load = v.total_wheel_load_n / v.n_wheels
        best = float("inf")
        for _ in range(3):
            t0 = time.process_time()
            out = core.static_equilibrium(load, np.ascontiguousarray(ground), 60)
            best = min(best, time.process_time() - t0)
        row.append(f"{out.iterations} steps {1e3 * best:.1f} ms")
    print(f"| {name} | " + " | ".join(row) + " |", flush=True)
"""


def _solve(root: Path) -> str:
    env = {**os.environ, "PYTHONPATH": str(root / "python")}
    cmd = [sys.executable, "-c", _SOLVE]
    return subprocess.run(cmd, capture_output=True, text=True, env=env, check=True).stdout


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--against", type=Path, help="another tree, alternating with this one")
    args = parser.parse_args(argv)
    trees = [ROOT] if args.against is None else [args.against.resolve(), ROOT] * 2
    for root in trees:
        print(f"\n{root}: (steps, least CPU) at x0, x0 + delta, x0 + 2 delta")
        print("| case | x0 | x0 + delta | x0 + 2 delta |")
        print("|---|---|---|---|")
        print(_solve(root), end="", flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
