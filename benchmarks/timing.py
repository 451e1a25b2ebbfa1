"""Side-by-side timing of kernels built in one process: the helper the in-process benchmarks
share (run.py times each case in a fresh process instead; benchmarks/NOTES.md says why only
alternating ratios are quoted on a shared machine)."""

from __future__ import annotations

import time


def alternating_best_per_step(runners: dict, steps: int, rounds: int) -> dict:
    """{name: (cpu_s, wall_s)} per step, each the least over ``rounds`` rounds in which every
    runner of ``runners`` (name -> a callable taking a step count, e.g. a Simulation's
    ``run_steps``) runs ``steps`` steps in turn; CPU is the calling thread's (the kernel steps
    with the GIL released, on the calling thread)."""
    best = {name: [float("inf"), float("inf")] for name in runners}
    for _ in range(rounds):
        for name, run_steps in runners.items():
            w0, c0 = time.perf_counter(), time.thread_time()
            run_steps(steps)
            cpu, wall = time.thread_time() - c0, time.perf_counter() - w0
            best[name] = [min(best[name][0], cpu / steps), min(best[name][1], wall / steps)]
    return {name: (cpu, wall) for name, (cpu, wall) in best.items()}
