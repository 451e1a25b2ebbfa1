"""What the residual flexibility R costs in the main job (docs/residual-flexibility.md).

    python benchmarks/residual_cost.py                # 2 alternating repetitions of each
    python benchmarks/residual_cost.py --repeats 3
    python benchmarks/residual_cost.py --against DIR  # also paper + R on another tree

The main job, `railcyc run CASE --out DIR --no-progress` (two laps of the wheelset at 40 m/s
over 60 bays, the summary, the series and the figure), on `preset = "paper"`, on the default
(`standard`: an empty case) and on the paper preset with `rail.residual_flexibility = true`,
each in a fresh process under `/usr/bin/time -v`, the cases alternating so that all see the
same load. Reported per case: the least and the
largest CPU time (user + system) and wall time over the repetitions, and the peak resident
memory. Then one evaluation of the right-hand side of each case at its static start
(`Simulation.rhs_seconds`, the least of 5 means of 200 evaluations, each case in a fresh
process, alternating). With `--against DIR` (a tree with its kernel built into
`DIR/python/railcyc`, e.g. `git archive` of an earlier commit) that tree's paper + R joins the
alternation as one more case, so that a change to the kernel is timed against what it replaces
under the same load. Benchmarks are not tests: nothing here fails on a slow machine.
"""

from __future__ import annotations

import argparse
import os
import re
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

CASES = {
    "paper": 'preset = "paper"\n',
    "standard (the default)": "",
    "paper + R": 'preset = "paper"\n\n[rail]\nresidual_flexibility = true\n',
}


def _run(case_text: str, folder: Path, root: Path = ROOT) -> dict:
    case = folder / "case.toml"
    case.write_text(case_text)
    out = folder / "out"
    cmd = [
        "/usr/bin/time",
        "-v",
        sys.executable,
        "-m",
        "railcyc.cli",
        "run",
        str(case),
        "--out",
        str(out),
        "--no-progress",
    ]
    env = {**os.environ, "PYTHONPATH": str(root / "python")}
    done = subprocess.run(cmd, capture_output=True, text=True, env=env, check=True)

    def field(name: str) -> str:
        m = re.search(rf"{re.escape(name)}: (.+)", done.stderr)
        if m is None:
            raise RuntimeError(f"/usr/bin/time gave no {name!r}:\n{done.stderr}")
        return m.group(1).strip()

    h, m_, s = (
        [0.0] + [float(p) for p in field("Elapsed (wall clock) time (h:mm:ss or m:ss)").split(":")]
    )[-3:]
    return {
        "cpu_s": float(field("User time (seconds)")) + float(field("System time (seconds)")),
        "wall_s": 3600 * h + 60 * m_ + s,
        "rss_mb": float(field("Maximum resident set size (kbytes)")) / 1024.0,
    }


_RHS = """
import sys, tomllib, warnings
from railcyc.case import resolve_case
from railcyc.run.simulate import Simulation
with warnings.catch_warnings():
    warnings.simplefilter("ignore")
    sim = Simulation(resolve_case(tomllib.loads(sys.argv[1])))
print(min(sim.rhs_seconds(200) for _ in range(5)))
"""


def _rhs_seconds(case_text: str, root: Path = ROOT) -> float:
    env = {**os.environ, "PYTHONPATH": str(root / "python")}
    cmd = [sys.executable, "-c", _RHS, case_text]
    done = subprocess.run(cmd, capture_output=True, text=True, env=env, check=True)
    return float(done.stdout.split()[-1])


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=2)
    parser.add_argument("--against", type=Path, help="another tree, for its paper + R")
    args = parser.parse_args(argv)
    cases = {name: (text, ROOT) for name, text in CASES.items()}
    if args.against is not None:
        cases[f"paper + R ({args.against})"] = (CASES["paper + R"], args.against.resolve())
    results: dict = {name: [] for name in cases}
    with tempfile.TemporaryDirectory() as tmp:
        for i in range(args.repeats):
            for k, (name, (text, root)) in enumerate(cases.items()):
                folder = Path(tmp) / f"{i}-{k}"
                folder.mkdir()
                results[name].append(_run(text, folder, root))
                print(name, results[name][-1], flush=True)
    print(f"load average at the end: {os.getloadavg()}")
    print()
    print("| case | CPU [s] | wall [s] | peak RSS [MB] |")
    print("|---|---|---|---|")
    for name, runs in results.items():
        cpu = sorted(r["cpu_s"] for r in runs)
        wall = sorted(r["wall_s"] for r in runs)
        rss = max(r["rss_mb"] for r in runs)
        span = f"{cpu[0]:.1f} - {cpu[-1]:.1f} | {wall[0]:.1f} - {wall[-1]:.1f}"
        print(f"| {name} | {span} | {rss:.0f} |")
    base = min(r["cpu_s"] for r in results["paper"])
    base_rss = max(r["rss_mb"] for r in results["paper"])
    print()
    for name, runs in results.items():
        if name == "paper":
            continue
        cpu = min(r["cpu_s"] for r in runs) / base
        rss = max(r["rss_mb"] for r in runs) / base_rss
        print(f"least CPU, {name} over paper: {cpu:.2f}; peak RSS: {rss:.2f}")
    rhs: dict = {name: [] for name in cases}
    for _ in range(args.repeats):
        for name, (text, root) in cases.items():
            rhs[name].append(_rhs_seconds(text, root))
    print()
    for name, times in rhs.items():
        print(f"one right-hand side, {name}: {1e6 * min(times):.1f} us")
    for name, times in rhs.items():
        if name != "paper":
            print(f"{name} over paper: {min(times) / min(rhs['paper']):.2f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
