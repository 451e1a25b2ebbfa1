"""The railcyc command and case loading."""

import json

import pytest

from railcyc.case import load_case, resolve_case
from railcyc.cli import main
from railcyc.errors import CaseError


def test_modes_json_reports_the_pinned_pinned_frequency(tmp_path, capsys):
    case = tmp_path / "paper.toml"
    case.write_text('preset = "paper"\n')
    assert main(["modes", str(case), "--json"]) == 0
    report = json.loads(capsys.readouterr().out)
    # docs/model.md section 2: 1069.0 Hz for the reference rail on 0.6 m bays
    assert report["pinned_pinned_hz"] == pytest.approx(1069.0, abs=0.3)
    assert report["n_rail_modes"] == 303  # the paper's 101 per direction
    row = report["rail_modes"][1]
    assert set(row) == {"direction", "n", "family", "kind", "frequency_hz"}


def test_the_standard_preset_keeps_every_rail_mode_below_its_cut_off(tmp_path, capsys):
    from railcyc.case import STANDARD_CHANGES

    rail = STANDARD_CHANGES["rail"]
    case = tmp_path / "standard.toml"
    case.write_text('preset = "standard"\n')
    assert main(["modes", str(case), "--json"]) == 0
    rows = json.loads(capsys.readouterr().out)["rail_modes"]
    for direction in ("vertical", "lateral", "torsion"):
        # a direction's own cut-off, else the common one
        cutoff = rail.get(f"max_frequency_{direction}_hz", rail["max_frequency_hz"])
        freqs = sorted(r["frequency_hz"] for r in rows if r["direction"] == direction)
        assert freqs[-1] < cutoff
        # the next pair lies above the cut-off: its spacing is at most that of the last pairs
        spacing = freqs[-1] - freqs[-3]
        assert freqs[-1] + spacing > cutoff


def test_modes_reads_a_case_file(tmp_path, capsys):
    case = tmp_path / "case.toml"
    case.write_text("[track]\nbay_length_m = 0.65\n[rail]\nmodes_vertical = 20\n")
    assert main(["modes", str(case), "--json"]) == 0
    report = json.loads(capsys.readouterr().out)
    assert report["ring_length_m"] == pytest.approx(39.0)
    assert sum(r["direction"] == "vertical" for r in report["rail_modes"]) == 21
    assert report["pinned_pinned_hz"] < 1069.0  # longer bays, lower pinned-pinned mode


@pytest.mark.parametrize(
    "text, names",
    [
        ("[rail]\nyoungs_modulus = 1.0\n", "rail.youngs_modulus"),
        ("[rails]\n", "[rails]"),
        ("[rail]\nmodes_vertical = 'many'\n", "rail.modes_vertical"),
        ("[rail]\nshear_coefficient_vertical = -0.4\n", "rail.shear_coefficient_vertical"),
        ("[track]\nbays = 1.5\n", "track.bays"),
        ("preset = 'other'\n", "preset"),
    ],
)
def test_bad_case_keys_are_named(tmp_path, capsys, text, names):
    case = tmp_path / "case.toml"
    case.write_text(text)
    assert main(["modes", str(case)]) == 2
    assert names in capsys.readouterr().err


def test_empty_case_is_the_paper_preset(tmp_path):
    case = tmp_path / "empty.toml"
    case.write_text("")
    assert load_case(case) == resolve_case({})
    with pytest.raises(CaseError, match="not valid TOML"):
        case.write_text("[rail\n")
        load_case(case)
