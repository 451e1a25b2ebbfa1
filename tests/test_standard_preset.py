"""The ``standard`` preset's modes and what they resolve: the warning when a case's modes cannot
resolve its excitation, and the creep band. Its accuracy bars against independent references
are tests/test_standard_bars.py (runs) and tests/test_residual_flexibility.py (the static head
response against the finite-element track)."""

import warnings
from pathlib import Path

import pytest

from railcyc.case import resolve_case
from railcyc.model import ModalResolutionWarning, build_model
from railcyc.studies.convergence import hanging_sleeper_window


def test_a_flat_shorter_than_the_modes_resolve_is_warned_naming_the_key():
    user = {
        "preset": "paper",
        "track": {"rails": 1},
        "excitation": {"wheel": [{"kind": "flat", "length_m": 0.01, "depth_m": 1e-5}]},
    }
    # 40 m/s over a 10 mm flat: 4 kHz; the paper's 101 modes on 36 m reach 2.25 kHz
    with pytest.warns(ModalResolutionWarning, match=r"flat.*raise rail\.modes_vertical"):
        build_model(resolve_case(user))
    user["rail"] = {"max_frequency_hz": 5000.0}
    with warnings.catch_warnings():
        warnings.simplefilter("error", ModalResolutionWarning)
        build_model(resolve_case(user))


def test_a_roughness_wavelength_above_the_highest_mode_is_warned_naming_the_key():
    user = {
        "track": {"rails": 1, "bays": 10},
        "rail": {"max_frequency_hz": 1000.0},
        "excitation": {"rail": [{"kind": "harmonic", "wavelength_m": 0.02, "amplitude_m": 1e-6}]},
    }
    # 40 m/s over 20 mm: 2 kHz, above the 1 kHz cut-off
    with pytest.warns(ModalResolutionWarning, match=r"raise rail\.max_frequency_hz to above 2000"):
        build_model(resolve_case(user))
    # a vertical cut-off of its own is the key to raise when it is set
    user["rail"] = {"max_frequency_vertical_hz": 1000.0}
    with pytest.warns(ModalResolutionWarning, match=r"raise rail\.max_frequency_vertical_hz to"):
        build_model(resolve_case(user))
    # the standard preset resolves it
    del user["rail"]
    user["preset"] = "standard"
    with warnings.catch_warnings():
        warnings.simplefilter("error", ModalResolutionWarning)
        build_model(resolve_case(user))


def test_railcyc_run_warns_in_one_line_naming_the_key(tmp_path):
    import os
    import subprocess
    import sys

    import railcyc

    case = tmp_path / "flat.toml"
    case.write_text(
        'preset = "paper"\n[track]\nrails = 1\nbays = 10\n[rail]\nmax_frequency_hz = 2000.0\n'
        '[[excitation.wheel]]\nkind = "flat"\nlength_m = 0.01\ndepth_m = 1e-5\n'
    )
    args = [str(case), "--out", str(tmp_path / "out"), "--duration", "0.002", "--no-progress"]
    code = f"from railcyc.cli import main; raise SystemExit(main({['run', *args, '--no-plot']!r}))"
    env = dict(os.environ, PYTHONPATH=str(Path(railcyc.__file__).resolve().parents[1]))
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env)
    assert out.returncode == 0, out.stderr
    lines = [line for line in out.stderr.splitlines() if "above the highest" in line]
    # 40 m/s over a 10 mm flat: 4 kHz, above the 2 kHz cut-off; one line, naming the key
    assert len(lines) == 1 and "raise rail.max_frequency_hz to above 4000 Hz" in lines[0]
    assert lines[0].startswith("railcyc: warning: ")
    assert "warnings.warn" not in out.stderr  # no source line under it


def test_the_creep_band_keeps_the_impact_and_the_creep_forces_and_lifts_the_step_bound():
    # the standard preset's creep forces act on the rail modes up to 2.5 kHz only (docs/model.md
    # section 7); against every mode carrying them, on a short two-rail ring, at a 2 mrad angle
    # of attack (so that the lateral creep force is 20 % of the load). The preset's own modes
    # stop below 2.5 kHz, so the band acts once a case raises them: here to the modes of the
    # standard preset before R (20 kHz, 4 kHz laterally), modes alone
    track = {
        "track": {"rails": 2, "bays": 10},
        "vehicle": {"yaw_angle_rad": 2e-3},
        "rail": {
            "max_frequency_hz": 20000.0,
            "max_frequency_lateral_hz": 4000.0,
            "residual_flexibility": False,
        },
    }
    band, band_step = hanging_sleeper_window(track)
    # 1 MHz: above every mode
    every, every_step = hanging_sleeper_window(
        {**track, "contact": {"creep_max_frequency_hz": 1e6}}
    )
    # the impact: the convergence bar of the preset, 0.3 % of the static load (measured on 20 bays
    # with the preset's modes: 2.9e-4, docs/validation.md)
    for a, b in zip(band["normal_force_n"], every["normal_force_n"]):
        assert abs(a - b) < 3e-3, (band, every)
    # the lateral creep force, a steady 0.19-0.20 of the load: its extremes to 1 % of the load
    for a, b in zip(band["lateral_force_n"], every["lateral_force_n"]):
        assert abs(a - b) < 1e-2, (band, every)
    assert min(band["lateral_force_n"]) > 0.1  # the creep force is there
    # ... and the test can tell: without the band the creep damping on the modes above 2.5 kHz
    # sets the step (the default step gives way to it)
    assert every_step < 0.6 * band_step, (every_step, band_step)


def test_a_creep_band_is_checked_and_warned_when_there_are_no_creep_forces():
    from railcyc.case import UnusedKeyWarning
    from railcyc.errors import CaseError

    for bad in (0.0, -1.0, float("nan")):
        # refused in the case file, and in a resolved case changed afterwards
        with pytest.raises(CaseError, match=r"contact\.creep_max_frequency_hz"):
            resolve_case({"preset": "paper", "contact": {"creep_max_frequency_hz": bad}})
        case = resolve_case({"preset": "paper"})
        case["contact"]["creep_max_frequency_hz"] = bad
        with pytest.raises(CaseError, match=r"contact\.creep_max_frequency_hz"):
            build_model(case)
    # the half-track has no creep forces: a band given there is warned ...
    with pytest.warns(UnusedKeyWarning, match=r"contact\.creep_max_frequency_hz"):
        resolve_case({"track": {"rails": 1}, "contact": {"creep_max_frequency_hz": 3000.0}})
    # ... but not the standard preset's own, which a resolved case.toml holds
    resolved = resolve_case({"track": {"rails": 1}})
    with warnings.catch_warnings():
        warnings.simplefilter("error", UnusedKeyWarning)
        resolve_case(resolved)
