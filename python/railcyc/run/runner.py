"""Unlimited-time runs on disk: stream chunks, join, summarise, resume.

The files are those of docs/case-format.md, "Outputs of a run".

``run_case`` starts a run in a folder; ``resume_run`` continues one for more simulated time.
Both write every chunk as it completes, so an interrupted run loses at most the chunk in
progress, and both join the chunks into the series file and write ``summary.json`` when they
stop, on Ctrl-C too.
"""

from __future__ import annotations

import copy
import math
import sys
import threading
import time
from pathlib import Path
from typing import Any, Callable, Optional, Sequence

import numpy as np

from ..case import load_case
from ..errors import CaseError, RunIOError, check_finite_number
from .lock import RunFolderLock
from .output import RunDirectory
from .progress import is_terminal
from .simulate import Simulation

#: What draws a run's figures: called with the run folder (whose lock the run holds) once the
#: series is joined, it returns the paths it wrote (``railcyc.plot.draw_run_figures``).  The
#: run layer takes it as an argument: plotting is a layer above it.
DrawFigures = Callable[[Path], Sequence[Path]]

__all__ = ["run_case", "resume_run", "write_case", "summarise"]

#: Steps per chunk file: ~0.4 s simulated at the default step, a few MB of records at most.
CHUNK_STEPS = 20_000


def write_case(case: dict, path: Path) -> None:
    """The full resolved case, every key, so the run can be repeated."""
    import tomli_w

    text = "# railcyc resolved case: every key, as the run used it\n" + tomli_w.dumps(case)
    tmp = path.with_name("." + path.name + ".tmp")
    tmp.write_text(text)
    tmp.replace(path)


def _progress(total_steps: int, enabled: bool, label: str):
    """A progress bar on stderr, or None: left out when asked, or when stderr is not a terminal
    (a file or a pipe gets no bar fragments)."""
    if not enabled or not is_terminal(sys.stderr):
        return None
    from tqdm import tqdm

    return tqdm(
        total=total_steps,
        unit="step",
        unit_scale=True,
        dynamic_ncols=True,
        desc=label,
        leave=True,
        file=sys.stderr,
    )


class _ChunkWriter:
    """Writes each chunk on a second thread while the kernel steps the next one: the kernel
    releases the GIL, and most of a write is waiting for the disk (fsync).  At most one chunk is
    in flight, so chunks and manifest entries still appear in order; a write's failure is raised
    when the next chunk is handed over, or by ``wait``."""

    def __init__(self, run_dir: RunDirectory) -> None:
        self.run_dir = run_dir
        self._thread: Optional[threading.Thread] = None
        self._error: list = []

    def submit(self, index: int, channels: dict, checkpoint: dict) -> None:
        self.wait()
        self._thread = threading.Thread(
            target=self._write, args=(index, channels, checkpoint), name="railcyc-chunk-writer"
        )
        self._thread.start()

    def _write(self, index: int, channels: dict, checkpoint: dict) -> None:
        try:
            self.run_dir.write_chunk(index, channels, checkpoint)
        except BaseException as e:  # noqa: BLE001 - raised again on the main thread
            self._error.append(e)

    def wait(self) -> None:
        """Until the chunk in flight is complete (chunk and manifest entry renamed); then its
        failure, if any.  A Ctrl-C meanwhile is held until then: the folder is never left with
        a write half done for the join to find."""
        thread, self._thread = self._thread, None
        interrupted = False
        while thread is not None and thread.is_alive():
            try:
                thread.join()
            except KeyboardInterrupt:
                interrupted = True
        if self._error:
            raise self._error.pop()
        if interrupted:
            raise KeyboardInterrupt


def _stream(
    sim: Simulation,
    run_dir: RunDirectory,
    steps: int,
    first_chunk: int,
    wall_before_s: float,
    progress: bool,
    label: str = "railcyc run",
) -> None:
    """Advance ``steps`` steps chunk by chunk, writing each chunk with its checkpoint."""
    lap_s = sim.model.length_m / sim.model.speed_m_per_s if sim.model.speed_m_per_s > 0 else None
    bar = _progress(steps, progress, label)
    start = time.perf_counter()
    index = first_chunk
    done = 0
    writer = _ChunkWriter(run_dir)
    try:
        while done < steps:
            n = min(CHUNK_STEPS, steps - done)
            channels = sim.run_steps(n)
            done += n
            wall = wall_before_s + time.perf_counter() - start
            checkpoint = sim.checkpoint()
            checkpoint["wall_time_s"] = wall
            writer.submit(index, channels, checkpoint)  # written while the next chunk steps
            index += 1
            if bar is not None:
                t = sim.time_s
                laps = f"{t / lap_s:.2f}" if lap_s else "-"
                speed = done * sim.time_step_s / max(time.perf_counter() - start, 1e-9)
                bar.set_postfix_str(
                    f"t = {t:.3f} s, lap {laps}, {speed:.3g} sim s/s", refresh=False
                )
                bar.update(n)
        writer.wait()
    finally:
        try:
            writer.wait()  # after a failure or Ctrl-C too: the chunk in flight is completed
        finally:
            if bar is not None:
                bar.close()


def _finish(sim: Simulation, run_dir: RunDirectory, case: dict) -> dict:
    """Check the chunks, summarise them, join them and write summary.json and case.toml (I/O
    failures: RunIOError).

    ``case.toml`` says how long the folder's run is, as ``summary.json`` does (after a
    ``--duration``, a resume or an interruption too), so that repeating the case repeats it."""
    try:
        run_dir.recover()  # only checked chunks are summarised and joined
        summary = summarise(run_dir, sim, _wall_so_far(run_dir))
        case["run"]["duration_s"] = summary["simulated_time_s"]
        # with no chunk (stopped before the first was complete) the series has no record, but
        # every channel with its shape, so that readers of the folder find what they expect
        empty = sim.run_steps(0) if not run_dir.chunk_files() else None
        run_dir.join(case["output"]["format"], case, checked=True, empty=empty)
        run_dir.write_json("summary.json", summary)
        write_case(case, run_dir.path / "case.toml")
    except RunIOError:
        raise
    except OSError as e:
        raise RunIOError.from_os_error(
            f"cannot write the series or summary of {str(run_dir.path)!r} (every chunk is kept: "
            "'railcyc resume DIR --duration 0' joins them once the cause is fixed)",
            e,
        ) from None
    return summary


def _stream_and_finish(
    sim: Simulation,
    run_dir: RunDirectory,
    case: dict,
    steps: int,
    first: int,
    wall: float,
    progress: bool,
    label: str = "railcyc run",
) -> dict:
    """Stream, then join and summarise; on Ctrl-C the completed chunks are joined too.

    After an I/O error nothing more is written (the disk may be full): the chunks written so far
    are complete and checked, and ``resume`` continues from them.
    """
    try:
        _stream(sim, run_dir, steps, first, wall, progress, label)
    except RunIOError as e:
        kept = len(run_dir.chunk_files())
        raise RunIOError(
            f"{e}; the {kept} chunk{'s' if kept != 1 else ''} written before "
            f"{'are' if kept != 1 else 'is'} kept: once the cause is fixed, "
            f"'railcyc resume {run_dir.path} --duration S' continues",
            e.errno,
        ) from None
    except BaseException:
        try:
            _finish(sim, run_dir, case)
        except RunIOError:
            pass  # the first failure is the one to report
        raise
    return _finish(sim, run_dir, case)


def _import_plotting() -> None:
    try:
        import matplotlib

        matplotlib.use("Agg")  # as railcyc.plot does before drawing
        import matplotlib.pyplot  # noqa: F401
    except Exception:  # noqa: BLE001 - the figure itself reports what is wrong, if anything
        pass


def _start_plotting_import(plot: Optional[DrawFigures]) -> None:
    """Import matplotlib (about 0.3 s) on another thread while the kernel steps with the GIL
    released, so that the figure at the end costs its drawing only.  Nothing is drawn or kept:
    the figure is drawn from the files, after the run."""
    if plot is not None and "matplotlib.pyplot" not in sys.modules:
        threading.Thread(target=_import_plotting, name="railcyc-import-matplotlib").start()


def _drawing(plot) -> Optional[DrawFigures]:
    if plot is None or plot is False:
        return None
    if not callable(plot):
        raise TypeError(
            f"plot = {plot!r}: expected None or a function that draws the figures into the run "
            "folder, such as railcyc.plot.draw_run_figures"
        )
    return plot


def _draw(run_dir: RunDirectory, summary: dict, plot: DrawFigures) -> None:
    summary["figures"] = [str(p) for p in plot(run_dir.path)]


def run_case(
    case: dict,
    out_dir,
    duration_s: Optional[float] = None,
    progress: bool = True,
    plot: Optional[DrawFigures] = None,
    case_name: Optional[str] = None,
) -> dict:
    """Run a resolved case into ``out_dir`` as ``railcyc run`` does; returns the summary.

    Writes the chunks, the series file, ``summary.json``, ``case.toml`` and, with
    ``plot=railcyc.plot.draw_run_figures`` (``DrawFigures``), ``contact_force.png``; the
    returned summary then lists the figures under ``"figures"``.  ``case_name`` (the case
    file, or ``"preset standard"`` for a preset) is kept in the folder and written into
    ``summary.json`` as ``case_name``, with the speed ``speed_m_per_s``.
    Everything is checked (keys, values, the RK4 step bound) before the first step; the static
    start follows ``run.start``.  The folder is locked for the whole run (a second writer gets
    ``RunFolderInUseError``).  On Ctrl-C the completed chunks are joined before the
    KeyboardInterrupt propagates (the figure is drawn by the next ``resume_run``); a failed
    write raises ``RunIOError``.
    """
    plot = _drawing(plot)
    case = copy.deepcopy(case)
    duration = case["run"]["duration_s"] if duration_s is None else duration_s
    duration = check_finite_number("duration_s", duration, low=0.0)
    run_dir = RunDirectory(out_dir)
    sim = Simulation(case)  # validates and solves the static start: before any file is made
    steps = int(round(duration / sim.time_step_s))
    check_run_length(sim, case, steps)  # refused before any file is made
    with RunFolderLock(run_dir.path):
        try:
            run_dir.create(case_name=case_name)
            case["run"]["duration_s"] = duration
            write_case(case, run_dir.path / "case.toml")
        except OSError as e:
            raise RunIOError.from_os_error(
                f"cannot start the run in {str(run_dir.path)!r}", e
            ) from None
        _start_plotting_import(plot)
        summary = _stream_and_finish(sim, run_dir, case, steps, 0, 0.0, progress)
        if plot is not None:
            _draw(run_dir, summary, plot)
        return summary


#: A run whose step the stability check reduced this many times or more is estimated, and
#: refused beyond ``LONG_RUN_S`` unless ``run.resource_limits = false``.
STEP_REDUCTION_ESTIMATED = 10.0
LONG_RUN_S = 3600.0
#: One RK4 step costs about this many right-hand-side evaluations of the Python boundary (four
#: stages, the contact and the records; measured 11.6 to 13.5 on four cases).
STEP_PER_RHS = 12.0


class LongRunWarning(UserWarning):
    """The stability check shrank the step so much that the run takes many more steps."""


def check_run_length(sim: Simulation, case: dict, steps: int) -> None:
    """Say how many steps and about how long a run takes when the stability check shrank the
    step by ten times or more; refuse it beyond ``LONG_RUN_S`` unless the case asks for it."""
    import warnings

    from ..model.resources import describe_seconds

    asked = float(case["run"]["time_step_s"])
    if steps == 0 or asked < STEP_REDUCTION_ESTIMATED * sim.time_step_s:
        return
    estimate_s = steps * STEP_PER_RHS * sim.rhs_seconds(5)
    what = (
        f"the stability check reduced the step {asked / sim.time_step_s:.3g} times, to "
        f"{sim.time_step_s:.3g} s: {steps} steps for {steps * sim.time_step_s:.4g} s simulated, "
        f"about {describe_seconds(estimate_s)} on this machine"
    )
    if estimate_s > LONG_RUN_S and case["run"].get("resource_limits", True):
        raise CaseError(
            f"run.time_step_s: {what}, more than {describe_seconds(LONG_RUN_S)}: expected a "
            "shorter duration, a case with a larger stable step (see the step's cause above), "
            "or run.resource_limits = false to run it anyway"
        )
    warnings.warn(what, LongRunWarning, stacklevel=3)


def _wall_so_far(run_dir: RunDirectory) -> float:
    if not run_dir.chunk_files():
        return 0.0
    return float(run_dir.last_checkpoint().get("wall_time_s", 0.0))


def resume_run(
    out_dir, duration_s: float, progress: bool = True, plot: Optional[DrawFigures] = None
) -> dict:
    """Continue the run in ``out_dir`` for ``duration_s`` more simulated seconds.

    Every chunk is checked first; the first bad one (damaged, missing, from another run) and
    every later one are set aside (``RunDirectory.recover``), and the simulated time they held
    is redone before the ``duration_s`` more.  The folder ends as ``run_case`` leaves it: the
    series joined, ``summary.json`` and ``case.toml`` agreeing on the simulated time, and
    ``contact_force.png`` redrawn with ``plot`` (also for a run that was interrupted or killed
    before it drew one).  ``duration_s = 0`` only brings the folder up to date.
    """
    plot = _drawing(plot)
    run_dir = RunDirectory(out_dir)
    case_path = run_dir.path / "case.toml"
    if not case_path.exists():
        raise CaseError(f"{str(run_dir.path)!r} is not a railcyc run folder (no case.toml)")
    duration = check_finite_number("--duration", duration_s, low=0.0)
    with RunFolderLock(run_dir.path):
        case = load_case(case_path)
        try:
            report = run_dir.recover()
        except OSError as e:
            raise RunIOError.from_os_error(
                f"cannot check the chunks of {str(run_dir.path)!r}", e
            ) from None
        if not run_dir.chunk_files():
            sim = Simulation(case)  # nothing good is left: start again from the static start
            checkpoint = None
        else:
            checkpoint = run_dir.last_checkpoint()
            sim = Simulation(case, checkpoint=checkpoint)
        steps = int(round(duration / sim.time_step_s))
        if report is not None:
            steps += int(report["redo_steps"])
        check_run_length(sim, case, steps)
        wall = float(checkpoint.get("wall_time_s", 0.0)) if checkpoint else 0.0
        first = len(run_dir.chunk_files())
        _start_plotting_import(plot)
        summary = _stream_and_finish(
            sim, run_dir, case, steps, first, wall, progress, "railcyc resume"
        )
        if plot is not None:
            _draw(run_dir, summary, plot)
        return summary


def summarise(run_dir: RunDirectory, sim: Simulation, wall_s: float) -> dict:
    """summary.json: run totals, static values and contact-force statistics per wheel, over the
    whole run, per lap and over the last lap, with how much the last lap differs from the one
    before (a stationarity measure, relative to the static wheel load)."""
    model = sim.model
    speed = model.speed_m_per_s
    lap_s = model.length_m / speed if speed > 0 else math.inf
    n_w = model.vehicle.n_wheels
    overall = {"max": np.full(n_w, -np.inf), "min": np.full(n_w, np.inf), "sum": np.zeros(n_w)}
    count = 0
    laps: dict[int, dict] = {}
    t_end = 0.0
    losses = _ContactLoss(n_w)
    extremes = _Extremes(n_w)
    # one pass over the chunks, reading the channels the summary needs
    for chunk in run_dir.iter_chunks(("time_s", "normal_force_n", "contact_position_m")):
        t, force = chunk["time_s"], chunk["normal_force_n"]
        losses.add(t, force)
        if t.size == 0:
            continue
        extremes.add(t, force, chunk["contact_position_m"])
        t_end = float(t[-1]) + sim.time_step_s * sim.record_every
        overall["max"] = np.maximum(overall["max"], force.max(axis=0))
        overall["min"] = np.minimum(overall["min"], force.min(axis=0))
        overall["sum"] += force.sum(axis=0)
        count += t.size
        lap_index = (
            np.floor(t / lap_s).astype(int) if math.isfinite(lap_s) else np.zeros(t.size, int)
        )
        for lap in np.unique(lap_index):
            sel = lap_index == lap
            entry = laps.setdefault(
                int(lap),
                {
                    "max": np.full(n_w, -np.inf),
                    "min": np.full(n_w, np.inf),
                    "sum": np.zeros(n_w),
                    "n": 0,
                },
            )
            entry["max"] = np.maximum(entry["max"], force[sel].max(axis=0))
            entry["min"] = np.minimum(entry["min"], force[sel].min(axis=0))
            entry["sum"] += force[sel].sum(axis=0)
            entry["n"] += int(sel.sum())
    # the chunks on disk are the run: the kernel may have stepped further (a Ctrl-C during a
    # chunk) or the check may have set the last chunks aside; with no chunk, nothing is kept
    steps = 0
    if run_dir.chunk_files():
        try:
            entries = run_dir.manifest()["chunks"]
            steps = int(entries[-1]["steps_done"]) if entries else 0
        except (OSError, ValueError, KeyError):
            steps = sim.steps_done
    static_load = np.asarray(sim.static_contact.normal_force_n, dtype=float)
    loss = losses.result(sim.time_step_s * sim.record_every)
    summary: dict[str, Any] = {
        "case_name": run_dir.case_name(),
        "speed_m_per_s": speed,
        # to 12 digits: the step count times the step, without the round-off of the product
        "simulated_time_s": float(f"{steps * sim.time_step_s:.12g}"),
        "time_step_s": sim.time_step_s,
        "steps": steps,
        "wall_time_s": wall_s,
        "simulated_seconds_per_wall_second": (
            steps * sim.time_step_s / wall_s if wall_s > 0 else None
        ),
        "lap_s": lap_s if math.isfinite(lap_s) else None,
        "static": {
            "rail_displacement_at_contact_m": np.asarray(
                sim.static_contact.rail_displacement_at_contact_m
            ),
            "wheel_load_n": static_load,
        },
    }
    if loss is not None:
        summary["contact_loss"] = loss
    if count == 0:
        return summary
    normal: dict[str, Any] = {
        "whole_run": {"max": overall["max"], "min": overall["min"], "mean": overall["sum"] / count}
    }
    complete = [k for k in sorted(laps) if (k + 1) * lap_s <= t_end + 1e-9]
    lap_rows = [
        {
            "lap": k,
            "max": laps[k]["max"],
            "min": laps[k]["min"],
            "mean": laps[k]["sum"] / laps[k]["n"],
        }
        for k in complete
    ]
    if lap_rows:
        normal["last_lap"] = {k: lap_rows[-1][k] for k in ("max", "min", "mean")}
        normal["per_lap"] = lap_rows
    if len(lap_rows) >= 2:
        last, before = lap_rows[-1], lap_rows[-2]
        normal["last_lap_change_relative_to_static_load"] = {
            k: np.abs(last[k] - before[k]) / np.maximum(static_load, 1e-30)
            for k in ("max", "min", "mean")
        }
    summary["normal_force_n"] = normal
    track = model.case["track"]
    summary["wheel_extremes"] = extremes.result(
        static_load, track["bay_length_m"], track["bays"], lap_s
    )
    if model.contact_geometry:
        summary["track_forces"] = _track_forces(run_dir, model)
    return summary


def _track_forces(run_dir: RunDirectory, model) -> dict:
    """With the profiles: each wheel's largest ``|Y/Q|`` over the run, and per rail the largest
    lateral force ``|Y|`` any of its wheels puts on it (docs/case-format.md, summary.json)."""
    n_w = model.vehicle.n_wheels
    ratio, lateral = np.zeros(n_w), np.zeros(n_w)
    for chunk in run_dir.iter_chunks(("y_over_q", "track_lateral_force_n")):
        if chunk["y_over_q"].size:
            ratio = np.maximum(ratio, np.abs(chunk["y_over_q"]).max(axis=0))
            lateral = np.maximum(lateral, np.abs(chunk["track_lateral_force_n"]).max(axis=0))
    rails = np.asarray(model.vehicle.wheel_rail)
    return {
        "max_abs_y_over_q": ratio,
        "max_abs_y_over_q_any_wheel": float(ratio.max()),
        "max_lateral_force_n_per_rail": [
            float(lateral[rails == r].max(initial=0.0)) for r in range(model.rails)
        ],
    }


class _Extremes:
    """Each wheel's greatest and least normal force and where it occurs, from the chunks."""

    def __init__(self, n_wheels: int) -> None:
        self.high = np.full(n_wheels, -np.inf)
        self.low = np.full(n_wheels, np.inf)
        self.high_at = np.zeros((n_wheels, 2))  # (time, position) of each
        self.low_at = np.zeros((n_wheels, 2))

    def add(self, t: np.ndarray, force: np.ndarray, position: np.ndarray) -> None:
        wheels = np.arange(force.shape[1])
        for values, best, at, pick in (
            (force, self.high, self.high_at, np.argmax),
            (force, self.low, self.low_at, np.argmin),
        ):
            i = pick(values, axis=0)
            candidate = values[i, wheels]
            better = candidate > best if pick is np.argmax else candidate < best
            best[better] = candidate[better]
            at[better] = np.column_stack([t[i], position[i, wheels]])[better]

    def result(self, static_n: np.ndarray, bay_m: float, bays: int, lap_s: float) -> list:
        """Per wheel: ``max_over_static`` and ``min_over_static`` (the force over the static
        wheel load) and for each where it occurs: ``*_time_s``, ``*_position_m`` on the ring,
        ``*_sleeper`` (the nearest sleeper, at (j + 1/2) bay) and ``*_lap`` (from 0)."""
        out = []
        for w in range(self.high.size):
            row: dict = {"wheel": w}
            for key, value, (t, x) in (
                ("max", self.high[w], self.high_at[w]),
                ("min", self.low[w], self.low_at[w]),
            ):
                row[f"{key}_over_static"] = float(value / static_n[w])
                row[f"{key}_time_s"] = float(t)
                row[f"{key}_position_m"] = float(x)
                row[f"{key}_sleeper"] = int(np.floor(x / bay_m)) % bays
                row[f"{key}_lap"] = int(t // lap_s) if math.isfinite(lap_s) else 0
            out.append(row)
        return out


class _ContactLoss:
    """When and for how long each wheel left the rail (records with no normal force), from
    the chunks in turn."""

    def __init__(self, n_wheels: int) -> None:
        self.n_wheels = n_wheels
        self.first: list = [None] * n_wheels
        self.count = np.zeros(n_wheels, int)
        self.total = np.zeros(n_wheels, int)
        self.longest = np.zeros(n_wheels, int)
        self.current = np.zeros(n_wheels, int)  # records in the loss under way

    def add(self, t: np.ndarray, force: np.ndarray) -> None:
        for w in range(self.n_wheels):
            lost = force[:, w] <= 0.0
            if not lost.any() and self.current[w] == 0:
                continue
            for i in range(t.size):  # only for chunks with a loss: a short walk
                if lost[i]:
                    if self.current[w] == 0:
                        self.count[w] += 1
                        if self.first[w] is None:
                            self.first[w] = float(t[i])
                    self.current[w] += 1
                    self.total[w] += 1
                    self.longest[w] = max(self.longest[w], self.current[w])
                else:
                    self.current[w] = 0

    def result(self, record_s: float) -> Optional[dict]:
        """None if every wheel kept contact throughout; else per wheel (lists): ``first_s``
        (None if never), ``count`` of separate losses, ``total_s`` and ``longest_s`` without
        contact, at the records' resolution ``record_s``."""
        if self.count.sum() == 0:
            return None
        return {
            "first_s": self.first,
            "count": self.count,
            "total_s": self.total * record_s,
            "longest_s": self.longest * record_s,
            "record_interval_s": record_s,
        }
