"""The kernel with the residual flexibility R of the truncated rail modes
(``rail.residual_flexibility = true``, docs/residual-flexibility.md, "In the kernel"): its
static start and its hanging-sleeper impact against modes-only runs with many more modes."""

import json
import warnings
from pathlib import Path

import pytest

from railcyc.case import resolve_case
from railcyc.run.simulate import Simulation
from railcyc.studies.convergence import BAR_CASES, hanging_sleeper_extremes

# every mode below 40 kHz, without R, on the bar cases (tests/test_standard_bars.py)
MODES_40KHZ = json.loads((Path(__file__).parent / "data" / "standard_references.json").read_text())[
    "modes_40khz"
]

BAY_M = 0.6
# the paper's content on a 20-bay ring: its 60-bay cut-offs, 35 modes per direction
PAPER_20 = {"modes_vertical": 34, "modes_lateral": 34, "modes_torsion": 34}


def _static_rail_displacement(rail: dict, x_m: float) -> float:
    case = resolve_case(
        {"preset": "paper", "track": {"bays": 20}, "run": {"start_position_m": x_m}, "rail": rail}
    )
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)
        sim = Simulation(case, check_stability=False)
    return float(sim.static_contact.rail_displacement_at_contact_m[0])


@pytest.mark.parametrize("x_m", [10.5 * BAY_M, 10.0 * BAY_M], ids=["over a sleeper", "mid-span"])
def test_the_static_start_with_r_meets_the_converged_modes(x_m):
    # The wheelset's static start (gravity on, unilateral ballast: the sleepers the rail lifts
    # leave it, which a linear FE track would not), the rail head's vertical displacement at
    # the contact against the modes alone with every mode below 40 kHz. Measured, over a
    # sleeper and at mid-span: the paper's content -0.59 %, -2.90 %; + R +0.056 %, +0.132 %
    # (the reference's own 1/N tail and the thickness-shear family's part, which only R holds,
    # are of that size); the standard preset -0.05 %, -0.13 %. Held to 0.25 %, half the
    # static bar.
    ref = _static_rail_displacement({"max_frequency_hz": 40000.0}, x_m)
    modes = _static_rail_displacement(PAPER_20, x_m)
    with_r = _static_rail_displacement({**PAPER_20, "residual_flexibility": True}, x_m)
    assert abs(modes / ref - 1.0) > 5e-3  # the test sees the modes' error
    assert abs(with_r / ref - 1.0) < 2.5e-3, with_r / ref - 1.0


def test_the_hanging_sleeper_impact_with_r_meets_the_converged_modes():
    # The half-track on 20 bays: the paper's content + R against every mode below 40 kHz (the
    # stored reference of the standard preset's bars). Bar: 0.3 % of the static load on the
    # max and the min; the paper's content alone misses it by several times (2.5 % at the min).
    case = BAR_CASES["impact_1_rail"]
    paper = {"preset": "paper", **case, "rail": {"modes_vertical": 34}}
    reference = MODES_40KHZ["impact_1_rail"]
    modes = hanging_sleeper_extremes(paper)
    with_r = hanging_sleeper_extremes(
        {**paper, "rail": {"modes_vertical": 34, "residual_flexibility": True}}
    )
    assert max(abs(m - r) for m, r in zip(modes, reference)) > 6e-3, (modes, reference)
    assert max(abs(m - r) for m, r in zip(with_r, reference)) < 3e-3, (with_r, reference)


def test_the_hanging_sleeper_impact_with_r_on_two_rails_meets_the_converged_modes():
    # The same under one rail of a wheelset on two rails, so that the lateral and torsional R
    # act in time too (the wheelset rolls over the hanging sleeper), the paper's full content
    # (35 modes per direction on this ring). Same reference and bar as above.
    case = BAR_CASES["impact_2_rails"]
    paper = {"preset": "paper", **case, "rail": PAPER_20}
    reference = MODES_40KHZ["impact_2_rails"]
    modes = hanging_sleeper_extremes(paper)
    with_r = hanging_sleeper_extremes({**paper, "rail": {**PAPER_20, "residual_flexibility": True}})
    assert max(abs(m - r) for m, r in zip(modes, reference)) > 6e-3, (modes, reference)
    assert max(abs(m - r) for m, r in zip(with_r, reference)) < 3e-3, (with_r, reference)
