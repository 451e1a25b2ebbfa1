"""One sign convention: the case's traction_creepage and fastsim's longitudinal_creepage.

fastsim takes Kalker's creepage xi (wheel material velocity at the contact relative to the rail,
over V); a case gives traction_creepage = (Omega R - V) / V.  A driven wheel's material moves
backwards at the contact, so in a run xi = -traction_creepage, and both give a forward force on
the wheel for traction.
"""

import pytest

from railcyc.case import resolve_case
from railcyc.model import contact
from railcyc.run.simulate import Simulation

TRACTION = 1.0e-3


@pytest.fixture(scope="module")
def driven():
    case = resolve_case(
        {
            "track": {"bays": 10},
            "rail": {"max_frequency_hz": 1500.0},
            "vehicle": {"traction_creepage": TRACTION},
            # the torsion modes to 1.5 kHz: the creep forces' damping bounds the step below the
            # standard preset's, so the paper's step
            "run": {"time_step_s": 2e-5},
        }
    )
    sim = Simulation(case)
    sim.run(0.02)
    return case, sim.contact()


def _fastsim(case, normal_n, xi):
    rail = case["rail"]
    h = contact.hertz(
        wheel_radius_m=case["vehicle"]["wheel_radius_m"],
        crown_radius_m=rail["crown_radius_m"],
        youngs_modulus_pa=rail["youngs_modulus_pa"],
        poisson_ratio=rail["poisson_ratio"],
        normal_force_n=normal_n,
    )
    return contact.fastsim(
        semi_axis_rolling_m=h["semi_axis_rolling_m"],
        semi_axis_lateral_m=h["semi_axis_lateral_m"],
        normal_force_n=normal_n,
        longitudinal_creepage=xi,
        lateral_creepage=0.0,
        spin_creepage_per_m=0.0,
        shear_modulus_pa=rail["youngs_modulus_pa"] / (2.0 * (1.0 + rail["poisson_ratio"])),
        poisson_ratio=rail["poisson_ratio"],
        friction_coefficient=case["contact"]["friction_coefficient"],
        grid=tuple(case["contact"]["fastsim_grid"]),
        bound=case["contact"]["traction_bound"],
    )["longitudinal_force_n"]


def test_the_run_creepage_is_minus_the_traction_creepage(driven):
    _, state = driven
    # xi = -traction_creepage + (wheel - rail vibration velocity) / V; the vibration of a smooth
    # track at 40 m/s moves it by 0.3 % here, 2 % leaves room for that and nothing for a sign
    assert state.longitudinal_creepage == pytest.approx([-TRACTION] * 2, rel=0.02)


def test_traction_pulls_the_wheel_forward_in_both(driven):
    case, state = driven
    normal = float(state.normal_force_n[0])
    run_force = float(state.longitudinal_force_n[0])
    assert run_force > 0.0  # traction: the rail pushes the wheel forward
    # fastsim with Kalker's creepage from the run reproduces the run's force (same code, the
    # kernel's creepage): the relation holds at the boundary, not only in the kernel
    xi = float(state.longitudinal_creepage[0])
    assert _fastsim(case, normal, xi) == pytest.approx(run_force, rel=1e-9)
    # and xi = -traction_creepage gives the run's force to the 0.3 % of the vibration
    assert _fastsim(case, normal, -TRACTION) == pytest.approx(run_force, rel=0.02)
    # the other sign is braking: a backward force of the same size (FASTSIM is odd in xi)
    assert _fastsim(case, normal, +TRACTION) == pytest.approx(-run_force, rel=0.02)


def test_small_creepage_follows_linear_theory_in_sign():
    # F_x = -G a b C11 xi (Kalker's linear theory): a positive xi gives a backward force
    h = contact.hertz(
        wheel_radius_m=0.46,
        crown_radius_m=0.30,
        youngs_modulus_pa=2.1e11,
        poisson_ratio=0.3,
        normal_force_n=1e5,
    )
    a, b = h["semi_axis_rolling_m"], h["semi_axis_lateral_m"]
    c11, _, _ = contact.kalker_coefficients(
        semi_axis_rolling_m=a, semi_axis_lateral_m=b, poisson_ratio=0.3
    )
    g = 2.1e11 / 2.6
    xi = 1e-7  # far below saturation (mu N / (G a b C11) ~ 1e-3)
    force = contact.fastsim(
        semi_axis_rolling_m=a,
        semi_axis_lateral_m=b,
        normal_force_n=1e5,
        longitudinal_creepage=xi,
        lateral_creepage=0.0,
        spin_creepage_per_m=0.0,
        shear_modulus_pa=g,
        poisson_ratio=0.3,
        friction_coefficient=0.3,
    )["longitudinal_force_n"]
    # FASTSIM's flexibility L1 = 8a / (3 C11 G) is chosen to match linear theory in this
    # limit; the 20 elements along discretise the strip integral to 1/800 (0.125 % here)
    assert force == pytest.approx(-g * a * b * c11 * xi, rel=2e-3)
