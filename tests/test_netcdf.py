"""series.nc follows the CF conventions: tools such as xarray find its labels."""

import sys

import numpy as np
import pytest

from railcyc import __version__
from railcyc.case import resolve_case
from railcyc.run.output import load_series
from railcyc.run.runner import run_case

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib

xr = pytest.importorskip("xarray")


@pytest.fixture(scope="module")
def flexible_run(tmp_path_factory):
    """Two rails on flexible sleepers, every kind of channel, written as netCDF."""
    case = resolve_case(
        {
            "preset": "paper",
            "track": {"bays": 10},
            "rail": {"max_frequency_hz": 1500.0},
            "sleeper": {"model": "flexible"},
            "run": {"record_every": 10},
            "output": {
                "format": "netcdf",
                "sleeper_moment": [[3, 0.0], [4, 0.75]],
                "ballast_force": [3, 4],
                "pad_force": [3, 4],
                "rail_bending": [4],
            },
        }
    )
    out = tmp_path_factory.mktemp("nc") / "run"
    summary = run_case(case, out, duration_s=0.01, progress=False, plot=False)
    return out, summary


def test_xarray_finds_the_labels(flexible_run):
    out, summary = flexible_run
    with xr.open_dataset(out / "series.nc") as ds:
        # time is the coordinate dimension, in seconds
        assert "time" in ds.coords and ds["time"].attrs["units"] == "s"
        assert ds["time"].attrs["standard_name"] == "time"
        n_t = ds.sizes["time"]
        assert n_t == summary["steps"] // 10
        # every variable, coordinates included, has units and a long name
        for name in list(ds.data_vars) + list(ds.coords):
            assert ds[name].attrs.get("units"), name
            assert ds[name].attrs.get("long_name"), name
        # shared named dimensions with coordinate variables
        assert ds["normal_force_n"].dims == ("time", "wheel")
        assert ds["wheel_displacement_m"].dims == ("time", "wheel")
        assert list(ds["wheel"].values) == [0, 1]
        # a wheelset's wheel 0 is its left wheel, on rail 0 (docs/model.md section 6), and the
        # label says so: not "0 leading", which holds for wheelsets, not for the wheels of one
        wheel = ds["wheel"].attrs["long_name"]
        assert "left wheel (rail 0) before the right" in wheel and "0 leading" not in wheel
        assert ds["ballast_force_n"].dims == ("time", "sleeper")
        assert ds["pad_force_n"].dims == ("time", "sleeper", "rail")
        assert list(ds["sleeper"].values) == [3, 4]
        assert ds["sleeper_moment_n_m"].dims == ("time", "section")
        assert list(ds["section_sleeper"].values) == [3, 4]
        assert list(ds["section_position_m"].values) == [0.0, 0.75]
        assert ds["normal_force_n"].attrs["units"] == "N"
        assert ds["sleeper_moment_n_m"].attrs["units"] == "N m"
        assert ds["ballast_pressure_pa"].dims == ("time", "sleeper")
        for name in ("rail_moment_n_m", "rail_foot_stress_pa", "rail_head_stress_pa"):
            assert ds[name].dims == ("time", "rail_section", "rail")
        # over sleeper 4's seat, (4 + 1/2) 0.6 m, then the mid-span after it
        assert list(ds["rail_section_sleeper"].values) == [4, 4]
        np.testing.assert_allclose(ds["rail_section_position_m"].values, [2.7, 3.0])
        assert ds["rail_foot_stress_pa"].attrs["units"] == "Pa"
        # selection by label works: the pad force under sleeper 4, right rail
        assert ds["pad_force_n"].sel(sleeper=4, rail=1).shape == (n_t,)
        # global attributes, with the resolved case that reproduces the run
        assert ds.attrs["Conventions"].startswith("CF-")
        assert ds.attrs["title"]
        assert ds.attrs["software_version"] == __version__
        case = tomllib.loads(ds.attrs["case_toml"])
        assert case["run"]["duration_s"] == summary["simulated_time_s"]
        assert case["output"]["pad_force"] == [3, 4]
        # the static wheel load holds on a smooth track over 10 ms (within 5 %)
        static = summary["static"]["wheel_load_n"]
        assert np.allclose(ds["normal_force_n"].mean("time"), static, rtol=0.05)


def test_load_series_reads_the_channels_back(flexible_run):
    out, _ = flexible_run
    series = load_series(out)
    assert "wheel" not in series and "section_sleeper" not in series  # labels, not channels
    assert "rail_section_position_m" not in series
    assert series["rail_moment_n_m"].shape == (n_t := series["time_s"].size, 2, 2)
    n_t = series["time_s"].size
    assert series["pad_force_n"].shape == (n_t, 2, 2)
    assert series["sleeper_moment_n_m"].shape == (n_t, 2)
    assert np.all(np.diff(series["time_s"]) > 0)


def test_different_sleeper_lists_get_their_own_dimensions(tmp_path):
    case = resolve_case(
        {
            "preset": "paper",
            "track": {"rails": 1, "bays": 10},
            "rail": {"max_frequency_hz": 2500.0},
            "output": {"format": "netcdf", "ballast_force": [1, 2, 3], "pad_force": [5]},
        }
    )
    run_case(case, tmp_path / "run", duration_s=0.005, progress=False, plot=False)
    with xr.open_dataset(tmp_path / "run" / "series.nc") as ds:
        assert ds["ballast_force_n"].dims == ("time", "sleeper")
        assert list(ds["sleeper"].values) == [1, 2, 3]
        assert ds["pad_force_n"].dims == ("time", "sleeper_pad_force", "rail")
        assert list(ds["sleeper_pad_force"].values) == [5]
