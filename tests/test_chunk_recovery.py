"""Damaged, missing and foreign chunks: found by their manifest entry, set aside (never deleted),
and the run redone from the last good chunk to the same result as a run that never broke."""

import json
import shutil

import numpy as np
import pytest

import railcyc.run.runner
from railcyc.case import resolve_case
from railcyc.run.output import MANIFEST, RunDirectory, RunRecoveryWarning, load_series
from railcyc.run.runner import resume_run, run_case
from railcyc.run.simulate import StaticContact

# Half-track of 10 bays (modes below 2.5 kHz) in chunks of 2000 steps (0.04 s): 5 chunks in 0.2 s.
SMALL = {
    "preset": "paper",  # the paper's 2e-5 s step: the chunk and record counts below
    "track": {"rails": 1, "bays": 10},
    "rail": {"max_frequency_hz": 2500.0},
    "run": {"record_every": 10},
}
CHUNK = 2000
STEP_S = 2e-5


def small_case(speed=40.0):
    user = {k: dict(v) if isinstance(v, dict) else v for k, v in SMALL.items()}
    user["run"]["speed_m_per_s"] = speed
    return resolve_case(user)


@pytest.fixture(autouse=True)
def small_chunks(monkeypatch):
    monkeypatch.setattr(railcyc.run.runner, "CHUNK_STEPS", CHUNK)


@pytest.fixture(scope="module")
def reference(tmp_path_factory):
    """0.3 s without a fault, and a 0.2 s run of another case chunked alike."""
    base = tmp_path_factory.mktemp("reference")
    with pytest.MonkeyPatch.context() as m:
        m.setattr(railcyc.run.runner, "CHUNK_STEPS", CHUNK)
        run_case(small_case(), base / "whole", duration_s=0.3, progress=False)
        run_case(small_case(speed=39.0), base / "other", duration_s=0.2, progress=False)
    return {"series": load_series(base / "whole"), "other": base / "other"}


def _damage(chunk, how, other_run):
    if how == "truncated":  # a full disk or a bad copy: the end is missing
        data = chunk.read_bytes()
        chunk.write_bytes(data[: len(data) // 3])
    elif how == "zeroed":  # a file-system crash: the size is right, the bytes are zeros
        chunk.write_bytes(bytes(chunk.stat().st_size))
    elif how == "deleted":
        chunk.unlink()
    elif how == "another run":  # the same chunk of a run of another case copied over it
        shutil.copyfile(other_run / "chunks" / chunk.name, chunk)


@pytest.mark.parametrize(
    "how, reason",
    [
        ("truncated", "truncated"),
        ("zeroed", "zeroed"),
        ("deleted", "missing"),
        ("another run", "from another run"),
    ],
)
def test_a_bad_chunk_is_set_aside_and_the_run_redone_exactly(tmp_path, reference, how, reason):
    run = tmp_path / "run"
    run_case(small_case(), run, duration_s=0.2, progress=False)
    chunks = run / "chunks"
    before = {p.name: p.read_bytes() for p in chunks.glob("chunk_*.npz")}
    assert len(before) == 5
    _damage(chunks / "chunk_000002.npz", how, reference["other"])
    damaged = {p.name: p.read_bytes() for p in chunks.glob("chunk_*.npz")}
    with pytest.warns(RunRecoveryWarning) as caught:
        summary = resume_run(run, 0.1, progress=False)
    (message,) = [str(w.message) for w in caught if w.category is RunRecoveryWarning]
    assert "chunk_000002.npz" in message and reason in message
    assert "2 later chunks" in message
    # chunks 2..4 held 3 x 2000 steps: 0.12 s of simulated time is redone, from t = 0.08 s
    assert "t = 0.08 s" in message and "redoing 0.12 s" in message
    aside = chunks / "set_aside_001"
    kept = {p.name: p.read_bytes() for p in aside.glob("chunk_*.npz")}
    # nothing is deleted: what was there is moved aside byte for byte
    assert kept == {k: v for k, v in damaged.items() if k >= "chunk_000002.npz"}
    assert message in (aside / "reason.txt").read_text()
    for name in ("chunk_000000.npz", "chunk_000001.npz"):
        assert (chunks / name).read_bytes() == before[name]
    # the redone run is the run that never broke, to the last bit (0.2 s + 0.1 s more)
    assert summary["steps"] == 15000
    series, whole = load_series(run), reference["series"]
    assert series.keys() == whole.keys()
    for name in whole:
        np.testing.assert_array_equal(series[name], whole[name])
    assert RunDirectory(run).check_chunks() is None


def test_a_chunk_written_without_its_manifest_entry_is_set_aside(tmp_path, reference):
    # a run killed between renaming the chunk and renaming the manifest
    run = tmp_path / "run"
    run_case(small_case(), run, duration_s=0.2, progress=False)
    manifest = json.loads((run / "chunks" / MANIFEST).read_text())
    manifest["chunks"] = manifest["chunks"][:4]
    (run / "chunks" / MANIFEST).write_text(json.dumps(manifest))
    with pytest.warns(RunRecoveryWarning, match="chunk_000004.npz is not in the manifest"):
        resume_run(run, 0.1, progress=False)
    np.testing.assert_array_equal(
        load_series(run)["normal_force_n"], reference["series"]["normal_force_n"]
    )


def test_a_folder_without_a_manifest_is_checked_by_reading_and_resumes(tmp_path, reference):
    run = tmp_path / "run"
    run_case(small_case(), run, duration_s=0.2, progress=False)
    (run / "chunks" / MANIFEST).unlink()
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("error", RunRecoveryWarning)  # every chunk reads back: no warning
        resume_run(run, 0.1, progress=False)
    assert json.loads((run / "chunks" / MANIFEST).read_text())["chunks"][4]["sha256"]
    np.testing.assert_array_equal(load_series(run)["time_s"], reference["series"]["time_s"])


def test_a_damaged_first_chunk_starts_the_run_again(tmp_path, reference):
    run = tmp_path / "run"
    run_case(small_case(), run, duration_s=0.2, progress=False)
    _damage(run / "chunks" / "chunk_000000.npz", "zeroed", None)
    with pytest.warns(RunRecoveryWarning, match="4 later chunks.*redoing 0.2 s"):
        resume_run(run, 0.1, progress=False)
    np.testing.assert_array_equal(
        load_series(run)["normal_force_n"], reference["series"]["normal_force_n"]
    )


def test_the_cli_resume_reports_the_bad_chunk_and_exits_0(tmp_path, reference, capsys):
    from railcyc.cli import main

    run = tmp_path / "run"
    run_case(small_case(), run, duration_s=0.2, progress=False)
    _damage(run / "chunks" / "chunk_000003.npz", "truncated", None)
    assert main(["resume", str(run), "--duration", "0.1", "--no-progress"]) == 0
    # the command line shows the recovery warning as one line
    err = capsys.readouterr().err
    assert "railcyc: warning:" in err and "chunk_000003.npz is truncated" in err


def test_the_join_checks_every_chunk(tmp_path):
    run = tmp_path / "run"
    run_case(small_case(), run, duration_s=0.2, progress=False)
    ahead = RunDirectory(run).last_checkpoint()  # as the run that wrote five chunks left it
    _damage(run / "chunks" / "chunk_000003.npz", "zeroed", None)
    with pytest.warns(RunRecoveryWarning, match="chunk_000003.npz is zeroed"):
        RunDirectory(run).join()
    # the series holds the three good chunks: 3 x 2000 steps, every 10th recorded
    assert load_series(run)["time_s"].size == 600
    # and a summary written after that join counts what the chunks hold
    from railcyc.run.runner import summarise
    from railcyc.run.simulate import Simulation

    sim = Simulation(small_case(), checkpoint=ahead)
    assert sim.steps_done == 10000
    assert summarise(RunDirectory(run), sim, 1.0)["steps"] == 6000
    assert sorted(p.name for p in (run / "chunks" / "set_aside_001").glob("*.npz")) == [
        "chunk_000003.npz",
        "chunk_000004.npz",
    ]


def test_an_interrupted_join_keeps_every_chunk(tmp_path, monkeypatch, capsys):
    import tomli_w

    from railcyc.cli import main

    run = tmp_path / "run"
    case_file = tmp_path / "case.toml"
    case_file.write_text(tomli_w.dumps(SMALL))

    def interrupted(self, *args, **kwargs):
        raise KeyboardInterrupt

    with monkeypatch.context() as m:
        m.setattr(RunDirectory, "join", interrupted)
        argv = ["run", str(case_file), "--out", str(run), "--duration", "0.2", "--no-progress"]
        code = main(argv + ["--no-plot"])
    assert code == 130
    assert len(capsys.readouterr().err.strip().splitlines()) == 1
    assert RunDirectory(run).check_chunks() is None and len(RunDirectory(run).chunk_files()) == 5


def test_the_join_equals_the_concatenated_chunks_whatever_their_memory_order(tmp_path):
    # the join copies a channel's bytes straight from each chunk where they are stored in C
    # order, and reads the array otherwise (a Fortran-ordered record, a strided one): both
    # must give the chunks' records one after the other, exactly
    rng = np.random.default_rng(1)
    run = RunDirectory(tmp_path / "run")
    run.create()
    parts = []
    for i, n in enumerate((7, 5, 3)):
        block = rng.standard_normal((n, 4, 2))
        channels = {
            "time_s": np.arange(n) + 10.0 * i,
            "pad_force_n": block if i != 1 else np.asfortranarray(block),
            "normal_force_n": rng.standard_normal((n, 6))[:, ::3],  # strided, as the kernel's
        }
        parts.append(channels)
        checkpoint = {"steps_done": 10 * (i + 1), "time_step_s": 1.0, "state": np.zeros(3)}
        run.write_chunk(i, channels, checkpoint)
    for fmt in ("npz", "netcdf"):
        series = load_series(run.join(fmt))
        assert sorted(series) == ["normal_force_n", "pad_force_n", "time_s"]
        for name in series:
            expected = np.concatenate([p[name] for p in parts])
            assert series[name].shape == expected.shape
            np.testing.assert_array_equal(series[name], expected)
        # only the channels asked for are read
        some = load_series(run.join(fmt), ["time_s", "pad_force_n"])
        assert sorted(some) == ["pad_force_n", "time_s"]
        np.testing.assert_array_equal(some["pad_force_n"], series["pad_force_n"])


@pytest.mark.parametrize("fmt", ["npz", "netcdf"])
def test_a_run_stopped_before_its_first_chunk_keeps_nothing_and_resumes(
    tmp_path, reference, monkeypatch, capsys, fmt
):
    # A Ctrl-C reaches Python when the kernel returns from its chunk, before the chunk is
    # written: the kernel has stepped, but nothing is kept.  The folder must say so in every
    # file (no simulated time, a series of no record), and plot and resume must work on it.
    from railcyc.cli import main
    from railcyc.run.simulate import Simulation

    stepped = Simulation.run_steps

    def stopped(self, steps):
        out = stepped(self, steps)
        if steps > 0:
            raise KeyboardInterrupt
        return out

    run = tmp_path / "run"
    case = small_case()
    case["output"]["format"] = fmt
    with monkeypatch.context() as m:
        m.setattr(Simulation, "run_steps", stopped)
        with pytest.raises(KeyboardInterrupt):
            run_case(case, run, duration_s=0.3, progress=False, plot=False)
    summary = json.loads((run / "summary.json").read_text())
    assert summary["simulated_time_s"] == 0.0 and summary["steps"] == 0
    assert json.loads((run / "chunks" / MANIFEST).read_text())["chunks"] == []
    assert "duration_s = 0.0" in (run / "case.toml").read_text()
    series = load_series(run)
    assert series["time_s"].shape == (0,) and series["normal_force_n"].shape == (0, 1)

    assert main(["plot", str(run)]) == 0
    assert "no simulated time" in capsys.readouterr().err
    assert main(["resume", str(run), "--duration", "0", "--no-progress"]) == 0
    assert json.loads((run / "summary.json").read_text())["steps"] == 0
    capsys.readouterr()
    # from the static start again: the same records as a run that was never stopped
    assert main(["resume", str(run), "--duration", "0.3", "--no-progress", "--no-plot"]) == 0
    np.testing.assert_array_equal(
        load_series(run)["normal_force_n"], reference["series"]["normal_force_n"]
    )


def test_the_summary_says_where_each_wheel_s_extremes_occur(tmp_path):
    # two chunks of two wheels whose greatest and least forces are placed by hand: the summary
    # must find each (across the chunks) with its time, lap and the sleeper nearest the wheel
    from types import SimpleNamespace

    from railcyc.run.runner import summarise

    bay, bays, speed = 0.6, 10, 40.0  # a lap is 6 m, 0.15 s
    t = np.arange(400) * 1e-3
    x = np.mod(speed * t, bay * bays)
    force = np.full((400, 2), 1.0e5)
    force[37, 0], force[250, 0] = 1.3e5, 0.6e5  # wheel 0: max at t = 0.037 s, min at 0.25 s
    force[390, 1], force[3, 1] = 1.1e5, 0.9e5
    run = RunDirectory(tmp_path / "run")
    run.create()
    for i, part in enumerate((slice(0, 200), slice(200, 400))):
        channels = {
            "time_s": t[part],
            "normal_force_n": force[part],
            "contact_position_m": np.column_stack([x[part], x[part]]),
        }
        run.write_chunk(i, channels, {"steps_done": 200 * (i + 1), "time_step_s": 1e-3})
    sim = SimpleNamespace(
        model=SimpleNamespace(
            length_m=bay * bays,
            speed_m_per_s=speed,
            vehicle=SimpleNamespace(n_wheels=2),
            case={"track": {"bay_length_m": bay, "bays": bays}},
            contact_geometry=[],  # no wheel and rail profiles
        ),
        time_step_s=1e-3,
        record_every=1,
        core=SimpleNamespace(steps_done=400),
        static_contact=StaticContact(
            normal_force_n=np.array([1.0e5, 1.0e5]), rail_displacement_at_contact_m=np.zeros(2)
        ),
    )
    rows = summarise(run, sim, 1.0)["wheel_extremes"]
    first, second = rows
    assert first["max_over_static"] == pytest.approx(1.3) and first["max_time_s"] == t[37]
    # x = 1.48 m at 0.037 s: between sleeper 1 (0.9 m) and 2 (1.5 m), nearest 2; lap 0
    assert first["max_sleeper"] == 2 and first["max_lap"] == 0
    # t = 0.25 s: x = 10 - 6 = 4.0 m, nearest sleeper 6 (3.9 m); the second lap
    assert first["min_over_static"] == pytest.approx(0.6) and first["min_sleeper"] == 6
    assert first["min_lap"] == 1
    assert second["max_time_s"] == t[390] and second["max_lap"] == 2
    assert second["min_over_static"] == pytest.approx(0.9) and second["min_sleeper"] == 0
