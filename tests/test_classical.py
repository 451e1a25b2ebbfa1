"""The classical checks of docs/classical-checks.md (items 1-3; items 4-6 live in
test_sleeper.py, test_contact.py and the cargo tests, item 7 in test_receptance.py)."""

import math

import numpy as np
import pytest

from railcyc.case import resolve_case
from railcyc.model.excitation import ProfileFitWarning
from railcyc.run.simulate import Simulation

EI = 2.1e11 * 30.55e-6
M_RAIL = 60.2
# pad 300 MN/m in series with ballast 50 MN/m per rail seat, per 0.6 m: 71.4 MN/m^2
K_FOUNDATION = 1.0 / (1.0 / 3e8 + 1.0 / 5e7) / 0.6


def winkler_w0(force_n):
    beta = (K_FOUNDATION / (4.0 * EI)) ** 0.25
    return force_n * beta / (2.0 * K_FOUNDATION)


def slender_half_track(bay_m, **run):
    """The reference half-track with an Euler-Bernoulli rail (kappa -> inf), vertical pads only,
    and support stiffness per length held as the bay changes (docs/model.md section 8: gravity keeps
    every sleeper on its ballast, so increments of load see a linear track)."""
    scale = bay_m / 0.6
    return resolve_case(
        {
            "preset": "paper",
            "track": {"rails": 1, "bays": int(round(36.0 / bay_m)), "bay_length_m": bay_m},
            "rail": {
                "shear_coefficient_vertical": 1e6,
                "modes_vertical": run.pop("modes", 300),
                "modal_damping_ratio": run.pop("rail_damping", 0.01),
            },
            "pad": {"stiffness": [0.0, 0.0, 3e8 * scale, 0.0, 0.0, 0.0], "damping": [0.0] * 6},
            "ballast": {
                "vertical_stiffness_n_per_m": 1e8 * scale,
                "vertical_damping_n_s_per_m": 0.0,
            },
            "sleeper": {"mass_kg": run.pop("sleeper_mass_kg", 294.0 * scale)},
            "vehicle": {
                "axle_load_n": run.pop("axle_load_n"),
                "unsprung_mass_kg": run.pop("unsprung_mass_kg", 1500.0),
            },
            "run": run,
        }
    )


def deflection_per_100kn(bay_m, x_m, modes=300):
    """Rail deflection under a wheel from two light loads (20 and 40 kN): the increment removes
    the weights' sag and keeps every sleeper pressed on its ballast."""
    values = []
    for axle in (4e4, 8e4):
        case = slender_half_track(
            bay_m, axle_load_n=axle, speed_m_per_s=0.0, start_position_m=x_m, modes=modes
        )
        sim = Simulation(case, check_stability=False)
        values.append(sim.static_contact.rail_displacement_at_contact_m[0])
    return (values[1] - values[0]) * 1e5 / 2e4


def test_static_deflection_tends_to_the_winkler_beam_as_the_bay_shrinks():
    w0 = winkler_w0(1e5)
    assert w0 == pytest.approx(
        0.904e-3, rel=1e-3
    )  # docs/classical-checks.md: about 0.9 mm at 100 kN
    errors = []
    for bay in (0.6, 0.3, 0.15):
        mid_bay = deflection_per_100kn(bay, 0.0)
        errors.append(abs(-mid_bay / w0 - 1.0))
    # the discrete track is softer between sleepers; the difference vanishes as the bay shrinks
    assert errors[0] > errors[1] > errors[2]
    assert 0.002 < errors[0] < 0.03  # 0.6 m bays: the discrete model lies a little above w0
    # 0.15 m bays: continuous to the modal truncation of 300 modes (measured 1.0e-4; with 600
    # modes 4e-6)
    assert errors[2] < 3e-4


def critical_speed_m_per_s():
    """docs/classical-checks.md item 2: v_cr = (4 k EI / m^2)^(1/4)."""
    return (4.0 * K_FOUNDATION * EI / M_RAIL**2) ** 0.25


def moving_load_deflection(speed_fraction):
    """The rail's deflection under a constant moving load over its static value, over the third
    lap: (mean, peak-to-peak).  A massless foundation (2 kg sleepers), a light wheel so that the
    contact force stays the wheel load, no foundation damping, and 5 % rail damping so the
    start-up ringing decays."""
    case = slender_half_track(
        0.3,
        axle_load_n=8e4,
        speed_m_per_s=speed_fraction * critical_speed_m_per_s(),
        modes=100,
        rail_damping=0.05,
        sleeper_mass_kg=2.0,
        unsprung_mass_kg=20.0,
        record_every=10,
    )
    sim = Simulation(case)
    w_static = sim.static_contact.rail_displacement_at_contact_m[0]
    lap = 36.0 / case["run"]["speed_m_per_s"]
    sim.run(2 * lap)
    w = sim.run(lap)["rail_displacement_at_contact_m"][:, 0]
    return float(w.mean() / w_static), float(np.ptp(w) / abs(w_static))


@pytest.mark.parametrize("speed_fraction", [0.2, 0.3])
def test_moving_load_deflection_follows_the_critical_speed_law(speed_fraction):
    # docs/classical-checks.md item 2: w0(v) = w0 / sqrt(1 - (v / v_cr)^2)
    assert critical_speed_m_per_s() == pytest.approx(843.3, rel=1e-3)
    mean, spread = moving_load_deflection(speed_fraction)
    expected = 1.0 / math.sqrt(1.0 - speed_fraction**2)
    # 1 %: the weights' sag (~2 % of w, not amplified) and the 0.3 m discreteness both stay
    # below it; the dynamic amplification itself is 2.1 % and 4.8 %
    assert mean == pytest.approx(expected, rel=0.01)
    # a stationary basin: what varies is the sleeper passage (0.3 m bays) and the last ringing
    assert spread < 0.02


PINNED_PINNED_SPEEDS = (32.0, 40.0, 48.0)
#: the wavelength V / f_pp at 40 m/s, f_pp = 1069 Hz (docs/classical-checks.md item 3)
PINNED_PINNED_WAVELENGTH_M = 40.0 / 1069.0


def pinned_pinned_peaks():
    """docs/classical-checks.md item 3: the peak-to-peak contact force [N] over the second lap
    at each of PINNED_PINNED_SPEEDS, on a corrugation of wavelength 40 m/s / f_pp (half-track,
    20 bays)."""
    peaks = {}
    for v in PINNED_PINNED_SPEEDS:
        case = resolve_case(
            {
                "preset": "paper",
                "track": {"rails": 1, "bays": 20},
                "rail": {"max_frequency_hz": 2254.3},
                "run": {"speed_m_per_s": v, "record_every": 2},
                "excitation": {
                    "rail": [
                        {
                            "kind": "harmonic",
                            "wavelength_m": PINNED_PINNED_WAVELENGTH_M,
                            "amplitude_m": 1.66e-6,
                        }
                    ]
                },
            }
        )
        # the wavelength moves by 0.09 % to fit whole waves on the 12 m ring, and says so
        with pytest.warns(ProfileFitWarning, match="to fit 321 whole wavelengths on the 12 m ring"):
            sim = Simulation(case)
        lap = 12.0 / v
        sim.run(lap)
        peaks[v] = float(np.ptp(sim.run(lap)["normal_force_n"][:, 0]))
    return peaks


def test_pinned_pinned_corrugation_response_peaks_near_its_speed():
    # docs/classical-checks.md item 3: a corrugation of wavelength V / f_pp excites most near
    # that speed
    peaks = pinned_pinned_peaks()
    assert peaks[40.0] > 1.05 * max(peaks[32.0], peaks[48.0])
