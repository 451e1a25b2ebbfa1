"""Sweeps: a grid of cases in parallel, failures isolated, done cases skipped, dask cluster."""

import csv
import json

import pytest

from railcyc.cli import main
from railcyc.errors import CaseError
from railcyc.studies.sweep import load_sweep, run_sweep

BASE = "[track]\nrails = 1\nbays = 10\n[rail]\nmax_frequency_hz = 2500.0\n"


def write_sweep(tmp_path, grid: str, extra: str = "duration_s = 0.03\n"):
    (tmp_path / "base.toml").write_text(BASE)
    path = tmp_path / "sweep.toml"
    path.write_text('base = "base.toml"\n' + extra + "[grid]\n" + grid)
    return path


def write_sweep_text(grid: str):
    """A sweep file without a base (the default preset), for checks that run nothing."""
    import tempfile
    from pathlib import Path

    path = Path(tempfile.mkdtemp()) / "sweep.toml"
    path.write_text("[grid]\n" + grid)
    return path


def read_results(out):
    with open(out / "results.csv") as f:
        return list(csv.DictReader(f))


@pytest.mark.slow  # over ~10 s: CI runs it after the quick suite
def test_grid_runs_in_parallel_and_failures_are_isolated(tmp_path):
    # the 5e-4 s step is refused by the stability check: that case fails, the others run
    sweep = write_sweep(
        tmp_path, '"run.speed_m_per_s" = [20.0, 40.0]\n"run.time_step_s" = [2.0e-5, 5.0e-4]\n'
    )
    rows = run_sweep(sweep, tmp_path / "out", workers=2, progress=False)
    status = [r["status"] for r in rows]
    assert status.count("done") == 2 and status.count("failed") == 2
    failed = [r for r in rows if r["status"] == "failed"]
    assert all("stability bound" in r["error"] for r in failed)
    assert (tmp_path / "out" / "case_0001" / "error.txt").exists()
    table = read_results(tmp_path / "out")
    assert len(table) == 4 and json.loads(table[0]["run.speed_m_per_s"]) == 20.0
    done = [r for r in table if r["status"] == "done"]
    # each wheel carries the half-track's 100 kN: the mean force of a smooth run is the load, to
    # the sleeper-passing swing's share over the run's 1 and 2 bays from the start (with the
    # default's R the swing is resolved, -3.7 % to +2.5 % of the load at 40 m/s, and the mean
    # is within 0.16 %, measured); a wheel's weight left out would be 7 %
    for r in done:
        assert float(r["normal_force_n_whole_run_mean"]) == pytest.approx(1e5, rel=3e-3)
    # run again: done cases are skipped, failed ones are tried again
    rows = run_sweep(sweep, tmp_path / "out", workers=1, progress=False)
    assert [r["status"] for r in rows].count("done (earlier)") == 2


@pytest.mark.slow  # over ~10 s: CI runs it after the quick suite
def test_sweep_on_a_dask_cluster(tmp_path):
    distributed = pytest.importorskip("distributed")
    sweep = write_sweep(tmp_path, '"run.speed_m_per_s" = [10.0, 30.0]\n')
    with distributed.LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None
    ) as cluster:
        with distributed.Client(cluster) as client:
            rows = run_sweep(sweep, tmp_path / "dask", scheduler=client, progress=False)
    assert [r["status"] for r in rows] == ["done", "done"]
    assert (tmp_path / "dask" / "case_0001" / "series.npz").exists()


def test_sweep_file_is_checked_before_anything_runs(tmp_path):
    with pytest.raises(CaseError, match="grid key 'speed'"):
        load_sweep(write_sweep(tmp_path, '"speed" = [1.0]\n'))
    with pytest.raises(CaseError, match="run.speed_m_per_s"):
        load_sweep(write_sweep(tmp_path, '"run.speed_m_per_s" = ["fast"]\n'))
    with pytest.raises(CaseError, match="unknown sweep key 'cores'"):
        load_sweep(write_sweep(tmp_path, '"run.speed_m_per_s" = [1.0]\n', extra="cores = 2\n"))
    assert not (tmp_path / "out").exists()


def test_every_point_is_checked_before_any_case_runs(tmp_path, capsys):
    # a negative speed is refused by the model, not by the case's types: the sweep must find
    # it at load, before the good point runs, and name the point and the key
    sweep = write_sweep(tmp_path, '"run.speed_m_per_s" = [20.0, -40.0]\n')
    with pytest.raises(CaseError, match=r"sweep point \{'run.speed_m_per_s': -40.0\}.*>= 0"):
        load_sweep(sweep)
    assert main(["sweep", str(sweep), "--out", str(tmp_path / "out"), "--no-progress"]) == 2
    assert "run.speed_m_per_s = -40" in capsys.readouterr().err
    assert not (tmp_path / "out").exists()


def test_sweep_command(tmp_path, capsys):
    sweep = write_sweep(tmp_path, '"ballast.gap" = [[], [{sleeper = 4, gap_m = 1.0e-3}]]\n')
    assert main(["sweep", str(sweep), "--out", str(tmp_path / "cli"), "--workers", "1"]) == 0
    assert "2 cases, 0 failed" in capsys.readouterr().out


def test_grouped_keys_vary_together():
    # 2 speeds x 2 (rails, vehicle, contact) triples = 4 points, not 2 x 2 x 2 x 2 = 16
    sweep = load_sweep(
        write_sweep_text(
            '"run.speed_m_per_s" = [20.0, 40.0]\n'
            '"track.rails, vehicle.model, contact.tangential" = '
            '[[1, "wheel", "none"], [2, "wheelset", "fastsim"]]\n'
        )
    )
    pairs = [
        (
            c["case"]["run"]["speed_m_per_s"],
            c["case"]["track"]["rails"],
            c["case"]["vehicle"]["model"],
        )
        for c in sweep["cases"]
    ]
    assert pairs == [
        (20.0, 1, "wheel"),
        (20.0, 2, "wheelset"),
        (40.0, 1, "wheel"),
        (40.0, 2, "wheelset"),
    ]
    assert sweep["names"] == [
        "run.speed_m_per_s",
        "track.rails",
        "vehicle.model",
        "contact.tangential",
    ]


@pytest.mark.parametrize(
    "grid, match",
    [
        (
            '"track.rails, vehicle.model" = [[1, "wheel"], [2]]\n',
            r"\[1\] = \[2\]: expected a list of 2",
        ),
        ('"track.rails, vehicle" = [[1, "wheel"]]\n', "grid key 'track.rails, vehicle'"),
        ('"track.rails" = [1]\n"track.rails, vehicle.model" = [[1, "wheel"]]\n', "swept twice"),
    ],
)
def test_grouped_keys_are_checked(grid, match):
    with pytest.raises(CaseError, match=match):
        load_sweep(write_sweep_text(grid))
