"""The track outputs engineers read off a run: the sleeper-ballast pressure and the rail bending
stress (docs/case-format.md, "Channels"), each against a closed form."""

import math

import numpy as np
import pytest

from railcyc.case import resolve_case
from railcyc.errors import CaseError
from railcyc.run.simulate import Simulation
from test_classical import EI, K_FOUNDATION, slender_half_track

BAYS = 8


def stiff_ring(**sleeper):
    """A half-track of 8 bays (4.8 m) on ballast a thousand times softer than the paper's, so
    that the rail stays nearly straight over the ring: no gravity, so the ballast carries the
    wheel's load and nothing else (a light one: the soft ballast sinks 7.5 mm under it)."""
    return resolve_case(
        {
            "preset": "paper",
            "track": {"rails": 1, "bays": BAYS},
            "rail": {"modes_vertical": 16},
            "ballast": {"vertical_stiffness_n_per_m": 1e5},
            "sleeper": sleeper,
            "vehicle": {"axle_load_n": 1.2e4},
            "run": {"speed_m_per_s": 0.0, "gravity_m_per_s2": 0.0, "start_position_m": 0.3},
            "output": {"ballast_force": list(range(BAYS))},
        }
    )


def static_records(case):
    sim = Simulation(case, check_stability=False)
    # the record of step 0 is the static start itself
    return {k: v[0] for k, v in sim.run_steps(1).items()}


def test_ballast_pressure_shares_a_load_equally_over_a_stiff_track():
    area = 0.5
    rec = static_records(stiff_ring(bearing_area_m2=area))
    force, pressure = rec["ballast_force_n"], rec["ballast_pressure_pa"]
    # equilibrium, exactly: the ballast under all the sleepers carries the wheel's load
    # (half the axle load on the half-track)
    assert force.sum() == pytest.approx(6e3, rel=1e-9)
    # the definition: the force over the bearing area
    np.testing.assert_allclose(pressure, force / area, rtol=1e-12)
    # a straight rail presses every sleeper alike: 6 kN / 8 / 0.5 m^2 = 1.5 kPa. The ring's
    # first harmonic is the softest bending the rail can do: EI k_1^4 = 1.9e7 N/m^2 against a
    # foundation of 1.7e5 N/m^2 leaves 2 x 0.9 % unevenness (the higher harmonics less); 3 %
    # covers it
    np.testing.assert_allclose(pressure, 6e3 / BAYS / area, rtol=0.03)


def test_bearing_area_is_checked_before_any_work():
    with pytest.raises(CaseError, match="bearing_area_m2"):
        resolve_case({"sleeper": {"bearing_area_m2": -0.5}})


def test_ballast_pressure_default_is_the_sleepers_underside():
    # the flexible sleeper's section taken as a rectangle b h: h = sqrt(12 I / A)
    sleeper = resolve_case({})["sleeper"]
    h = math.sqrt(12.0 * sleeper["second_moment_m4"] / sleeper["area_m2"])
    width = sleeper["area_m2"] / h
    # two digits, as the key's default
    assert sleeper["bearing_area_m2"] == pytest.approx(width * sleeper["length_m"], abs=0.005)


def static_moment_increment(j: int, wheel_at_m: float, modes: int = 300, r: bool = False):
    """The rail moment over the seat of sleeper j and at the mid-span after it, per wheel load
    increment, on the slender half-track of 0.15 m bays (tests/test_classical.py) with its wheel
    at ``wheel_at_m``: the increment from 20 to 40 kN removes the weights' own moment and keeps
    every sleeper on its ballast, so it sees a linear track."""
    values = []
    for axle in (4e4, 8e4):
        case = slender_half_track(
            0.15, axle_load_n=axle, speed_m_per_s=0.0, start_position_m=wheel_at_m, modes=modes
        )
        case["rail"]["residual_flexibility"] = r
        case["output"]["rail_bending"] = [j]
        sim = Simulation(case, check_stability=False)
        values.append(static_records_of(sim))
    moment = (values[1]["rail_moment_n_m"] - values[0]["rail_moment_n_m"])[:, 0]
    foot = (values[1]["rail_foot_stress_pa"] - values[0]["rail_foot_stress_pa"])[:, 0]
    head = (values[1]["rail_head_stress_pa"] - values[0]["rail_head_stress_pa"])[:, 0]
    return moment, foot, head, sim.model.basis


def static_records_of(sim):
    return {k: v[0] for k, v in sim.run_steps(1).items()}


def truncated_winkler_moment(load_n: float, ring_m: float, max_harmonic: int) -> float:
    """Zimmermann's moment under a point load on a beam on a Winkler foundation,
    M0 = P / (4 beta), less what the rail modes above ``max_harmonic`` carry: on a ring the
    moment under the load is the series (2 P / L) sum_n EI k_n^2 / (EI k_n^4 + k), and the
    modes kept sum it to n = max_harmonic only (a kink, so the tail falls as 1 / n)."""
    beta = (K_FOUNDATION / (4.0 * EI)) ** 0.25
    k = 2.0 * np.pi * np.arange(max_harmonic + 1, 2_000_000) / ring_m
    tail = 2.0 * load_n / ring_m * np.sum(EI * k**2 / (EI * k**4 + K_FOUNDATION))
    return load_n / (4.0 * beta) - tail


@pytest.mark.parametrize("where", ["seat", "mid-span"])
def test_rail_moment_under_a_static_load_is_zimmermanns_less_the_truncated_modes(where):
    j, bay = 120, 0.15
    wheel_at = (j + 0.5) * bay if where == "seat" else (j + 1.0) * bay
    moment, foot, head, basis = static_moment_increment(j, wheel_at)
    at = 0 if where == "seat" else 1  # the sections: over sleeper j's seat, then the mid-span
    load = 2e4  # the increment of the wheel load
    expected = truncated_winkler_moment(load, basis.length_m, int(basis.harmonic.max()))
    # what is left is the supports' discreteness, which modes of 0.24 m and longer barely
    # see at 0.15 m bays (measured 8e-6 over the seat, 2e-6 at mid-span), and the ring's
    # finite length (exp(-beta L / 2) = 1e-10); 1e-3 is 60 times finer than the 6 % the
    # truncated modes miss, so a moment without the tail, or of the wrong sign or factor, fails
    assert moment[at] == pytest.approx(expected, rel=1e-3)
    # sigma = M z / I at the foot (0.081 m below the axis) and at the head (0.091 m above)
    assert foot[at] == pytest.approx(moment[at] * 0.081 / 30.55e-6, rel=1e-12)
    assert head[at] == pytest.approx(-moment[at] * 0.091 / 30.55e-6, rel=1e-12)
    assert foot[at] > 0 > head[at]  # sagging under the wheel: the foot in tension


def discrete_support_moment(load_n: float, bay_m: float, load_at_m: float, at_m: float) -> float:
    """The sagging moment at ``at_m`` of a free Euler beam (the slender rail) on springs of
    K_FOUNDATION * bay at every seat (j + 1/2) bay, j = 0..239, under ``load_n`` at
    ``load_at_m``: w = a + b x + sum_j F_j |x - x_j|^3 / (12 EI) (w and F down), with
    F = -k w at the springs and the load's F = P, sum F = 0 and sum F x = 0 (no shear or moment
    at the free ends), solved directly; then M = -EI w'' = -sum_j F_j |x - x_j| / 2. It shares
    nothing with railcyc: no modes, no ring, no R."""
    seats = (np.arange(240) + 0.5) * bay_m
    k = K_FOUNDATION * bay_m
    n = seats.size
    # unknowns: the spring forces F_i, then a, b
    green = np.abs(np.subtract.outer(seats, seats)) ** 3 / (12.0 * EI)
    load_green = np.abs(seats - load_at_m) ** 3 / (12.0 * EI)
    lhs = np.zeros((n + 2, n + 2))
    rhs = np.zeros(n + 2)
    # F_i + k (a + b x_i + sum_j F_j g_ij + P g_iP) = 0
    lhs[:n, :n] = np.eye(n) + k * green
    lhs[:n, n] = k
    lhs[:n, n + 1] = k * seats
    rhs[:n] = -k * load_n * load_green
    lhs[n, :n], rhs[n] = 1.0, -load_n
    lhs[n + 1, :n], rhs[n + 1] = seats, -load_n * load_at_m
    forces = np.linalg.solve(lhs, rhs)[:n]
    return -0.5 * (np.sum(forces * np.abs(at_m - seats)) + load_n * abs(at_m - load_at_m))


@pytest.mark.parametrize("where", ["seat", "mid-span"])
def test_rail_moment_with_r_is_the_discretely_supported_beams_whatever_the_modes(where):
    j, bay = 120, 0.15
    wheel_at = (j + 0.5) * bay if where == "seat" else (j + 1.0) * bay
    load = 2e4  # the increment of the wheel load
    # 160 and 320 modes: the shortest kept wavelength (0.45 and 0.22 m) within R's reach of
    # 3 bays (0.45 m), which the band needs (with 40 modes, 1.8 m, R reaches past its band)
    for modes in (160, 320):
        moment, foot, _, _ = static_moment_increment(j, wheel_at, modes=modes, r=True)
        for at, x in enumerate(((j + 0.5) * bay, (j + 1.0) * bay)):
            expected = discrete_support_moment(load, bay, wheel_at, x)
            # with R the static moment is the whole beam's, not less a truncated tail (5 % of
            # it with 300 modes alone): what is left is R's band, measured 2e-4 to 5e-4 of the
            # moment; 1e-3 keeps a margin and still fails a moment without R's part, or with
            # the head's or the pads' part missing (0.4 % or more)
            assert moment[at] == pytest.approx(expected, rel=1e-3), (modes, at)
        assert foot[at] == pytest.approx(moment[at] * 0.081 / 30.55e-6, rel=1e-12)


def test_rail_bending_names_a_sleeper_beyond_the_track():
    with pytest.raises(CaseError, match=r"output.rail_bending\[0\]"):
        Simulation(resolve_case({"output": {"rail_bending": [60]}}))
