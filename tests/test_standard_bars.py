"""The standard preset (the paper's track, modes below 2.3 kHz vertically, 700 Hz laterally and
550 Hz in torsion, the residual flexibility R, a step of 9e-5 s) against the stored references
of its accuracy bars (docs/residual-flexibility.md, "The accuracy bars"): every mode below
40 kHz without R, and four times the preset's harmonics with R, both at a step of 1e-5 s or
less. The references are made once by `nice python docs/residual_kernel.py references` (about a
minute) and stored in tests/data/standard_references.json; CI cannot afford the 40 kHz runs.
The preset's own runs take a few seconds."""

import json
import warnings
from pathlib import Path

import pytest

from railcyc.case import resolve_case
from railcyc.run.simulate import STABILITY_MARGIN, Simulation
from railcyc.studies.convergence import (
    BAR_CASES,
    REFERENCE_MODELS,
    hanging_sleeper_extremes,
    highest_harmonics,
    sleeper_passing_harmonics,
    standard_bars,
)

STORED = json.loads((Path(__file__).parent / "data" / "standard_references.json").read_text())
REFERENCES = list(REFERENCE_MODELS)


@pytest.fixture(scope="module")
def standard():
    return standard_bars()


def test_the_references_are_of_this_preset_s_modes_and_say_how_they_were_made():
    # the 4x reference is four times the preset's harmonics on each case: a preset of other
    # modes needs the references made again (the command the file holds)
    assert STORED["command"] == "nice python docs/residual_kernel.py references"
    for name, case in BAR_CASES.items():
        assert highest_harmonics(case) == STORED["standard_harmonics"][name], name
    assert set(REFERENCES) <= set(STORED)


@pytest.mark.parametrize("reference", REFERENCES)
@pytest.mark.parametrize("case", ["impact_1_rail", "impact_2_rails"])
def test_hanging_sleeper_extremes_within_0p3_percent_of_the_references(standard, case, reference):
    # the bar: max and min contact force near the hanging sleeper (1 mm, 40 m/s) within
    # 0.3 % of the static load of each reference (measured: at most 0.073 %, the two-rail max
    # against the 40 kHz modes; docs/residual-flexibility.md)
    for got, ref in zip(standard[case], STORED[reference][case]):
        assert abs(got - ref) < 3e-3, (case, reference, standard[case], STORED[reference][case])


def test_the_paper_s_modes_alone_miss_the_impact_bar():
    # the bar can tell: the paper's content on this ring (35 modes, its 60-bay cut-off) without
    # R misses the minimum by 2.5 % of the load (measured 0.98110 against 0.95590)
    paper = {**BAR_CASES["impact_1_rail"], "preset": "paper", "rail": {"modes_vertical": 34}}
    _, low = hanging_sleeper_extremes(paper)
    assert abs(low - STORED["modes_40khz"]["impact_1_rail"][1]) > 2e-2, low


@pytest.mark.parametrize("reference", REFERENCES)
def test_the_yawed_two_rail_impact_within_its_bars(standard, reference):
    # at a 2 mrad angle of attack (a lateral creep force of a fifth of the load) the normal
    # force's extremes to the impact bar, 0.3 % of the load (measured: -0.25 % at the max, the
    # largest of every impact: the creep forces do not act through R), and the lateral creep
    # force's to 1 % of the load, the bar of the creep forces (measured +0.36 %)
    got, ref = standard["impact_2_rails_yawed"], STORED[reference]["impact_2_rails_yawed"]
    for a, b in zip(got["normal_force_n"], ref["normal_force_n"]):
        assert abs(a - b) < 3e-3, (reference, got, ref)
    for a, b in zip(got["lateral_force_n"], ref["lateral_force_n"]):
        assert abs(a - b) < 1e-2, (reference, got, ref)


@pytest.mark.parametrize("reference", REFERENCES)
def test_sleeper_passing_harmonics_within_15_percent_and_10_n(standard, reference):
    # the bar on the smooth point-pad half-track: harmonics k = 1..8 of the bay within
    # 15 % + 10 N of each reference (measured: within 5.1 %), the force's range within 10 %
    # (measured +1.2 % and -0.2 %)
    got, ref = standard["sleeper_passing"], STORED[reference]["sleeper_passing"]
    for k, (a, b) in enumerate(zip(got["harmonics_n"], ref["harmonics_n"]), start=1):
        assert abs(a - b) <= 0.15 * b + 10.0, (reference, k, a, b)
    assert abs(got["range_n"] / ref["range_n"] - 1.0) < 0.1, (reference, got, ref)


def test_the_paper_s_modes_alone_miss_the_sleeper_passing_bar():
    # the bar can tell: the paper preset (101 modes per direction, no R) leaves out the rail's
    # local deflection between the seat and the wheel, and with it the harmonics k >= 2
    # (measured 2 N each against 107, 47, 58, ... N)
    amps, _ = sleeper_passing_harmonics({**BAR_CASES["sleeper_passing"], "preset": "paper"})
    ref = STORED["modes_40khz"]["sleeper_passing"]["harmonics_n"]
    assert sum(abs(a - b) > 0.15 * b + 10.0 for a, b in zip(amps, ref)) >= 3, amps


@pytest.mark.parametrize("reference", REFERENCES)
@pytest.mark.parametrize(
    "case, channel", [("yawed", "lateral_force_n"), ("driven", "longitudinal_force_n")]
)
def test_tangential_forces_within_1_percent(standard, case, channel, reference):
    # the bar: the mean creep force of a yawed (2 mrad) and of a driven (creepage
    # 2e-3) wheelset within 1 % of each reference (measured -0.23 % and -0.01 %)
    got, ref = standard[case][channel], STORED[reference][case][channel]
    assert abs(got / ref - 1.0) < 1e-2, (case, reference, got, ref)


def test_the_step_is_the_largest_the_modes_allow_within_the_margin():
    # the main job's case: the preset's step sits within the stability margin (0.8 of RK4's
    # bound, which the creep forces' damping of a torsion mode sets: 1.17e-4 s at 40 m/s) and
    # above 0.7 of the bound, so no larger round step would be stable with the margin
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # the preset's own step is never reduced here
        sim = Simulation(resolve_case({}))
    ratio = sim.time_step_s / sim.stability.bound_s
    assert 0.7 < ratio <= STABILITY_MARGIN, (sim.time_step_s, sim.stability)


def test_the_corrugation_growth_is_clearly_measurable(standard):
    # the growth bar can fail only if the growth stands well clear of zero: the three 20 nm
    # sinusoids of the driven wheelset grow in the standard preset and in both references, by
    # more than 40 dB per 10^6 passages (measured: at least 55 dB, the 4x + R reference at
    # 38.3 mm; 5 % of that is 2.8 dB, far above the run's round-off)
    for growth in [standard["corrugation_growth"]] + [
        STORED[r]["corrugation_growth"] for r in REFERENCES
    ]:
        assert min(growth["growth_db_per_1e6"]) > 40.0, growth


@pytest.mark.parametrize("reference", REFERENCES)
def test_corrugation_growth_at_the_peak_band_within_5_percent(standard, reference):
    # the bar: the growth rates of the small sinusoids at 38.3 mm (near the pinned-pinned
    # wavelength at 40 m/s, in the corrugation study's peak band 31.5-40 mm), 30.5 and 25.4 mm
    # within 5 % of each reference, the standard run as railcyc corrugation's checks ask
    # (GROWTH_RESOLUTION: modes to 3.3 kHz, 4.5e-5 s). Measured (docs/residual-flexibility.md):
    # 56.8, 140.5, 198.3 dB per 10^6 passages against 59.4, 141.1, 198.8 (40 kHz modes) and
    # 55.1, 138.1, 196.3 (4x + R): -4.4 % and +3.1 % at the peak band
    got = standard["corrugation_growth"]["growth_db_per_1e6"]
    ref = STORED[reference]["corrugation_growth"]["growth_db_per_1e6"]
    for a, b in zip(got, ref):
        assert abs(a / b - 1.0) < 0.05, (reference, got, ref)
