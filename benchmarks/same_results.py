"""Does a refactor change any result? This tree against an earlier commit, bit for bit.

    python benchmarks/same_results.py --ref PATH     # PATH: a worktree of the earlier commit
                                                     # with its kernel built into python/railcyc

Each side runs in its own subprocess with its own ``python/`` first on ``sys.path``:
- the presets (``paper``, ``standard``), B1 and B2 (benchmarks/run.py) and a car
  (examples/train.toml): the static start, the records of a few thousand steps, the state after
  them and the checkpoint;
- a run folder written by the earlier commit and resumed by this tree, against the earlier
  commit resuming a copy of it;
- a corrugation folder interrupted by the earlier commit and finished by this tree, against the
  earlier commit finishing a copy of it, and a whole corrugation loop on each side.

Every array must be equal to the last bit (NaN equal to NaN); where one is not, the largest
difference relative to the array's largest magnitude is printed. Exit status 1 on any
difference.
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import subprocess
import sys
import tempfile
import warnings
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]

#: The benchmark cases of benchmarks/run.py, and the presets.
CASES = {
    "paper": {"preset": "paper"},
    "standard": {"preset": "standard"},
    "B1": {"preset": "paper", "track": {"rails": 1}},
    "B2": {"preset": "paper", "sleeper": {"model": "flexible"}},
}
STEPS = {"paper": 2000, "standard": 2000, "B1": 4000, "B2": 2000, "car": 1000}

#: A short ring with few modes for the run folder and the corrugation loop (as the tests use;
#: R reaches 3 bays either side, more than 6 bays allow, so without it).
SMALL = {
    "track": {"bays": 6},
    "rail": {
        "modes_vertical": 24,
        "modes_lateral": 8,
        "modes_torsion": 8,
        "residual_flexibility": False,
    },
    "vehicle": {"traction_creepage": 2e-3},
    "excitation": {"rail": [{"kind": "harmonic", "wavelength_m": 0.04, "amplitude_m": 1e-7}]},
    "corrugation": {"iterations": 2, "passages_per_iteration": 1e4, "settle_laps": 1},
}


# --------------------------------------------------------------------------------------------
# worker side: runs with one tree's railcyc


def _resolve(name: str) -> dict:
    from railcyc.case import load_case, resolve_case

    if name == "car":
        case = load_case(ROOT / "examples" / "train.toml")
    else:
        case = resolve_case(json.loads(json.dumps(CASES[name])))
    return case


def _case_job(name: str) -> dict:
    from railcyc.run.simulate import Simulation

    case = _resolve(name)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # a default step reduced by the stability check
        # B1 and B2 as benchmarks/run.py times them: the fixed 2e-5 s step, no check
        sim = Simulation(case, check_stability=name not in ("B1", "B2"))
    out = {}
    static = sim.static_contact  # a dict before the typed record: read both
    for k in ("normal_force_n", "rail_displacement_at_contact_m"):
        v = static[k] if isinstance(static, dict) else getattr(static, k)
        out[f"static_{k}"] = np.asarray(v)
    out["start_state"] = np.asarray(sim.core.state)
    for key, value in sim.run_steps(STEPS[name]).items():
        out[f"records_{key}"] = np.asarray(value)
    for key, value in sim.checkpoint().items():
        out[f"checkpoint_{key}"] = np.asarray(value)
    return out


def _small_case() -> dict:
    from railcyc.case import resolve_case

    return resolve_case(json.loads(json.dumps(SMALL)))


def _start_run(folder: str) -> dict:
    from railcyc.run.runner import run_case

    run_case(_small_case(), folder, duration_s=0.01, progress=False, plot=False)
    return {}


def _resume_run(folder: str) -> dict:
    from railcyc.run.output import load_series
    from railcyc.run.runner import resume_run

    resume_run(folder, 0.01, progress=False, plot=False)
    series = load_series(folder)
    return {k: np.asarray(v) for k, v in series.items()}


def _corrugation(folder: str, interrupt_after: int = 0) -> dict:
    import railcyc.studies.corrugation as corrugation

    if interrupt_after:  # stop in the middle of the second iteration, as a Ctrl-C would
        original = corrugation.accumulate_lap
        calls = []

        def interrupted(*args, **kwargs):
            calls.append(1)
            if len(calls) > interrupt_after:
                raise KeyboardInterrupt
            return original(*args, **kwargs)

        corrugation.accumulate_lap = interrupted
        try:
            corrugation.run_corrugation(_small_case(), folder, progress=False, plot=False)
        except KeyboardInterrupt:
            return {}
        raise AssertionError("the corrugation loop was not interrupted")
    corrugation.run_corrugation(_small_case(), folder, progress=False, plot=False)
    out = {}
    for path in sorted(Path(folder).glob("iterations/*.npz")) + [Path(folder) / "roughness.npz"]:
        with np.load(path) as data:
            for key in data.files:
                out[f"{path.stem}/{key}"] = data[key]
    return out


def worker(job: dict, out_path: str) -> None:
    kind = job["kind"]
    if kind == "case":
        arrays = _case_job(job["name"])
    elif kind == "start_run":
        arrays = _start_run(job["folder"])
    elif kind == "resume_run":
        arrays = _resume_run(job["folder"])
    else:
        arrays = _corrugation(job["folder"], job.get("interrupt_after", 0))
    np.savez(out_path, **arrays)


# --------------------------------------------------------------------------------------------
# driver


def run(side: Path, job: dict, tmp: Path) -> dict:
    out = tmp / f"out_{os.getpid()}_{len(list(tmp.iterdir()))}.npz"
    env = dict(os.environ, PYTHONPATH=str(side / "python"), OPENBLAS_NUM_THREADS="1")
    done = subprocess.run(
        [sys.executable, __file__, "--worker", json.dumps(job), "--out", str(out)],
        env=env,
        capture_output=True,
        text=True,
        cwd=tmp,
    )
    if done.returncode != 0:
        raise RuntimeError(f"{job} with {side} failed:\n{done.stderr}")
    with np.load(out) as data:
        return {k: data[k] for k in data.files}


def compare(label: str, old: dict, new: dict) -> bool:
    same = True
    if old.keys() != new.keys():
        print(f"{label}: keys differ: {sorted(old.keys() ^ new.keys())}")
        same = False
    for key in sorted(old.keys() & new.keys()):
        a, b = old[key], new[key]
        if a.shape != b.shape or a.dtype != b.dtype:
            print(f"{label} {key}: {a.shape} {a.dtype} against {b.shape} {b.dtype}")
            same = False
        elif not np.array_equal(a, b, equal_nan=a.dtype.kind == "f"):
            scale = float(np.nanmax(np.abs(a))) if a.size else 0.0
            diff = float(np.nanmax(np.abs(a - b)))
            print(f"{label} {key}: differs, max |diff| {diff:.3e} = {diff / scale:.3e} relative")
            same = False
    print(f"{label}: {'bit for bit' if same else 'DIFFERENT'} ({len(old)} arrays)", flush=True)
    return same


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--ref", type=Path, help="a worktree of the earlier commit, kernel built")
    ap.add_argument("--only", nargs="*", help="a subset of: cases run corrugation")
    ap.add_argument("--worker", help=argparse.SUPPRESS)
    ap.add_argument("--out", help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.worker:
        worker(json.loads(args.worker), args.out)
        return
    if args.ref is None:
        ap.error("--ref is required")
    ref, this = args.ref.resolve(), ROOT
    parts = set(args.only or ["cases", "run", "corrugation"])
    ok = True
    tmp = Path(tempfile.mkdtemp(prefix="railcyc-same-"))
    try:
        if "cases" in parts:
            for name in list(CASES) + ["car"]:
                job = {"kind": "case", "name": name}
                ok &= compare(name, run(ref, job, tmp), run(this, job, tmp))
        if "run" in parts:
            # a run folder of the earlier commit, resumed by each side from a copy
            run(ref, {"kind": "start_run", "folder": str(tmp / "run")}, tmp)
            shutil.copytree(tmp / "run", tmp / "run_new")
            old = run(ref, {"kind": "resume_run", "folder": str(tmp / "run")}, tmp)
            new = run(this, {"kind": "resume_run", "folder": str(tmp / "run_new")}, tmp)
            ok &= compare("run folder resumed", old, new)
        if "corrugation" in parts:
            # interrupted after 4 laps: the settling lap and the first iteration's (RK4: four
            # stages) are on disk, the second iteration not
            job = {"kind": "corrugation", "folder": str(tmp / "corr"), "interrupt_after": 6}
            run(ref, job, tmp)
            shutil.copytree(tmp / "corr", tmp / "corr_new")
            old = run(ref, {"kind": "corrugation", "folder": str(tmp / "corr")}, tmp)
            new = run(this, {"kind": "corrugation", "folder": str(tmp / "corr_new")}, tmp)
            ok &= compare("corrugation folder resumed", old, new)
            old = run(ref, {"kind": "corrugation", "folder": str(tmp / "whole_old")}, tmp)
            new = run(this, {"kind": "corrugation", "folder": str(tmp / "whole_new")}, tmp)
            ok &= compare("corrugation loop", old, new)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    sys.exit(0 if ok else 1)


if __name__ == "__main__":
    main()
