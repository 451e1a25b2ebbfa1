"""Every key of docs/case-format.md: a wrong value gives an error that names it, before any work."""

import copy
import math
import warnings

import numpy as np
import pytest

from railcyc.case import PAPER_PRESET, USED_KEYS, UnusedKeyWarning, resolve_case
from railcyc.errors import CaseError
from railcyc.model import build_model
from railcyc.run.simulate import Simulation

ALL_KEYS = [(t, k) for t, keys in PAPER_PRESET.items() for k in keys]


def wrong_type(default):
    if isinstance(default, bool):
        return "yes"
    if isinstance(default, (int, float)):
        return "many"
    if isinstance(default, str):
        return [1]
    return 3.5  # lists


@pytest.mark.parametrize("table, key", ALL_KEYS)
def test_a_wrong_type_is_named(table, key):
    with pytest.raises(CaseError) as info:
        resolve_case({table: {key: wrong_type(PAPER_PRESET[table][key])}})
    assert f"{table}.{key}" in str(info.value)


NUMERIC = [
    (t, k)
    for t, k in ALL_KEYS
    if isinstance(PAPER_PRESET[t][k], (int, float)) and not isinstance(PAPER_PRESET[t][k], bool)
]


@pytest.mark.parametrize("table, key", NUMERIC)
def test_a_non_finite_number_is_named(table, key):
    if isinstance(PAPER_PRESET[table][key], int):
        pytest.skip("integer keys cannot hold nan; their type test covers them")
    with pytest.raises(CaseError, match=rf"{table}\.{key}"):
        resolve_case({table: {key: math.nan}})


# keys that may legitimately be negative or zero are left out of the negative-value test
MAY_BE_NEGATIVE = {("run", "start_position_m")}
# Keys only read by a model that is not the preset's: set that model too (the first model in
# USED_KEYS that reads the key; the half-track vehicles and the file model, which needs a
# file, are left out).
_SKIPPED = {("vehicle", "wheel"), ("vehicle", "quarter_car"), ("vehicle", "file")}
_MODEL_EXTRA = {"car": {"track": {"bays": 42}}}  # the ring must hold the 25 m car
MODEL_SPECIFIC: dict = {}
for (_table, _model), _keys in USED_KEYS.items():
    if (_table, _model) in _SKIPPED:
        continue
    for _key in sorted(_keys - USED_KEYS[(_table, PAPER_PRESET[_table]["model"])]):
        MODEL_SPECIFIC.setdefault(
            (_table, _key), {_table: {"model": _model}, **_MODEL_EXTRA.get(_model, {})}
        )


@pytest.mark.parametrize("table, key", [k for k in NUMERIC if k not in MAY_BE_NEGATIVE])
def test_a_negative_value_is_named_before_any_work(table, key):
    user = {t: dict(v) for t, v in MODEL_SPECIFIC.get((table, key), {}).items()}
    user.setdefault(table, {})[key] = -1 if isinstance(PAPER_PRESET[table][key], int) else -1.0
    with pytest.raises(CaseError, match=rf"{table}\.{key}"):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", UnusedKeyWarning)
            build_model(resolve_case(user))


@pytest.mark.parametrize(
    "table, key, value",
    [
        ("run", "start", "moving"),
        ("sleeper", "model", "steel"),
        ("sleeper", "bed", "sand"),
        ("ballast", "distribution", "z"),
        ("vehicle", "model", "tram"),
        ("contact", "tangential", "polach"),
        ("contact", "traction_bound", "square"),
        ("contact", "hertz_constant_n_per_m1_5", "big"),
        ("output", "format", "csv"),
        ("contact", "fastsim_grid", [20]),
        ("pad", "damping", [1.0] * 5),
    ],
)
def test_a_wrong_choice_is_named(table, key, value):
    user = {table: {key: value}}
    if (table, key) == ("ballast", "distribution") or (table, key) == ("sleeper", "bed"):
        user["sleeper"] = dict(user.get("sleeper", {}), model="flexible")
    with pytest.raises(CaseError, match=rf"{table}\.{key}"):
        build_model(resolve_case(user))


def test_optional_and_array_keys_are_checked():
    with pytest.raises(CaseError, match=r"output.pad_force\[0\]"):
        build_model(resolve_case({"preset": "paper", "output": {"pad_force": [60]}}))
    with pytest.raises(CaseError, match="sleeper"):
        build_model(
            resolve_case({"preset": "paper", "ballast": {"gap": [{"sleeper": 60, "gap_m": 1e-3}]}})
        )
    with pytest.raises(CaseError, match="gap"):
        build_model(
            resolve_case({"preset": "paper", "ballast": {"gap": [{"sleeper": 3, "gap_m": -1e-3}]}})
        )
    with pytest.raises(CaseError, match="unknown key ballast.gap"):
        resolve_case({"preset": "paper", "ballast": {"gap": [{"sleeper": 3, "gap": 1e-3}]}})
    with pytest.raises(CaseError, match="output.sleeper_moment"):
        build_model(
            resolve_case({"preset": "paper", "output": {"sleeper_moment": [[3, 0.0]]}})
        )  # rigid sleeper


def test_the_half_track_limits_are_enforced():
    for user, name in (
        ({"vehicle": {"model": "wheelset"}}, "vehicle.model"),
        ({"sleeper": {"model": "flexible"}}, "sleeper.model"),
        ({"contact": {"tangential": "fastsim"}}, "contact.tangential"),
    ):
        user["track"] = {"rails": 1}
        with pytest.raises(CaseError, match=rf"{name}.*rails = 1"):
            resolve_case(user)
    case = resolve_case({"preset": "paper", "track": {"rails": 1}})
    assert (case["vehicle"]["model"], case["sleeper"]["model"], case["contact"]["tangential"]) == (
        "wheel",
        "rigid",
        "none",
    )


def test_an_unused_key_gets_a_warning_that_names_it():
    with pytest.warns(UnusedKeyWarning, match="vehicle.sprung_mass_kg"):
        resolve_case({"preset": "paper", "vehicle": {"model": "wheel", "sprung_mass_kg": 5000.0}})


def test_a_time_step_above_the_stability_bound_fails_before_the_run():
    case = resolve_case({"preset": "paper", "track": {"rails": 1}, "run": {"time_step_s": 5e-4}})
    with pytest.raises(CaseError, match="run.time_step_s.*stability bound"):
        Simulation(case)


def test_the_standard_preset_is_the_paper_with_a_cut_off_that_mode_counts_replace():
    from railcyc.case import PAPER_PRESET, STANDARD_CHANGES

    standard, paper = resolve_case({}), resolve_case({"preset": "paper"})
    assert standard["preset"] == "standard" and paper["preset"] == "paper"  # standard: the default
    assert paper["rail"].get("max_frequency_hz") is None
    assert paper["contact"].get("creep_max_frequency_hz") is None
    assert paper["run"]["time_step_s"] == PAPER_PRESET["run"]["time_step_s"]
    # everything else is the paper's
    rest, paper_rest = copy.deepcopy(standard), copy.deepcopy(paper)
    for table, changes in STANDARD_CHANGES.items():
        for key, value in changes.items():
            assert rest[table].pop(key) == value
            paper_rest[table].pop(key, None)
    assert {k: v for k, v in rest.items() if k != "preset"} == {
        k: v for k, v in paper_rest.items() if k != "preset"
    }
    # a mode count given without a cut-off replaces it; a given cut-off wins
    counted = resolve_case({"preset": "standard", "rail": {"modes_vertical": 200}})
    assert counted["rail"].get("max_frequency_hz") is None
    assert counted["rail"]["modes_vertical"] == 200
    both = resolve_case(
        {"preset": "standard", "rail": {"modes_vertical": 200, "max_frequency_hz": 5000.0}}
    )
    assert both["rail"]["max_frequency_hz"] == 5000.0
    # the preset's lateral cut-off goes with its common one: a count replaces both, a given
    # common cut-off replaces it too (a user's 2.5 kHz means 2.5 kHz laterally as well)
    assert counted["rail"].get("max_frequency_lateral_hz") is None
    assert both["rail"].get("max_frequency_lateral_hz") is None
    common = resolve_case({"rail": {"max_frequency_hz": 2500.0}})
    assert common["rail"].get("max_frequency_lateral_hz") is None
    # ... and a direction's own key is kept beside the preset's other cut-offs
    own = resolve_case({"rail": {"max_frequency_vertical_hz": 9000.0}})
    assert own["rail"]["max_frequency_vertical_hz"] == 9000.0
    assert own["rail"]["max_frequency_hz"] == STANDARD_CHANGES["rail"]["max_frequency_hz"]
    lateral = STANDARD_CHANGES["rail"]["max_frequency_lateral_hz"]
    assert own["rail"]["max_frequency_lateral_hz"] == lateral
    # a resolved case resolves to itself (a run folder's case.toml)
    for case in (standard, counted, both, common, own):
        case = {k: v for k, v in case.items() if k != "excitation"}
        assert resolve_case(case)["rail"] == case["rail"]
    with pytest.raises(CaseError, match=r"preset = 'converged'.*'paper', 'standard'"):
        resolve_case({"preset": "converged"})


DIRECTION_CUTOFFS = [
    "max_frequency_vertical_hz",
    "max_frequency_lateral_hz",
    "max_frequency_torsion_hz",
]


@pytest.mark.parametrize("key", ["max_frequency_hz", *DIRECTION_CUTOFFS])
@pytest.mark.parametrize("value", [0.0, -1.0, math.nan, math.inf, "many", True])
def test_a_bad_cut_off_is_named_with_what_is_allowed_before_any_work(key, value):
    from railcyc.model.resources import estimate_resources

    # the paper preset counts its modes: the bad cut-off is the only one, on every path: the
    # case file's, and a resolved case changed afterwards
    expected = rf"rail\.{key} = .*expected a finite number > 0"
    with pytest.raises(CaseError, match=expected):
        resolve_case({"preset": "paper", "rail": {key: value}})
    case = resolve_case({"preset": "paper"})
    case["rail"][key] = value
    for work in (estimate_resources, build_model):
        with pytest.raises(CaseError, match=expected):
            work(case)


def test_a_direction_s_cut_off_wins_over_the_common_one_and_its_count():
    from railcyc.model.modal import rail_modal_basis
    from railcyc.model.rail import rail_section_from_case

    def modes(rail):
        case = resolve_case({"preset": "paper", "rail": rail})
        basis = rail_modal_basis(rail_section_from_case(case), 36.0)
        return {d: basis.frequency_hz[basis.direction == d] for d in ("vertical", "lateral")}

    common = modes({"max_frequency_hz": 2000.0})
    own = modes({"max_frequency_hz": 2000.0, "max_frequency_lateral_hz": 1000.0})
    assert np.array_equal(own["vertical"], common["vertical"])  # the other direction keeps it
    assert own["lateral"].max() < 1000.0 < common["lateral"].max()
    # the same lateral modes whatever the count: the cut-off wins over modes_lateral
    counted = modes({"modes_lateral": 400, "max_frequency_lateral_hz": 1000.0})
    assert np.array_equal(counted["lateral"], own["lateral"])
    assert counted["vertical"].size == 101  # no common cut-off: the paper's count
