"""Small-amplitude corrugation growth: the time-domain loop against a linearised
frequency-domain prediction built here, independently of the kernel (docs/corrugation.md,
"Checks").

Three small sinusoids (20 nm, so every response is linear) at 37.5 mm (the pinned-pinned
wavelength V / f_pp at 40 m/s), 30 mm and 25 mm lie on the rail of a driven wheelset. One lap of
the kernel with the wear accumulator gives, for each, the complex ratio Q of the work-per-area
harmonic laid down to the roughness harmonic (J/m^2 per m); the profile then changes per passage
by -k Q r, so growth is Re Q < 0.

The prediction, per wavelength (omega = 2 pi V / lambda, time dependence exp(i omega t)):
- the dynamic contact force per unit roughness, dN/dr = 1 / (1/k_H + alpha_r - 1/(m omega^2)):
  the linearised Hertz spring k_H = 3 N / (2 delta), the track's vertical point receptance
  alpha_r in the frequency domain (railcyc.studies.receptance: the linear track solved per
  frequency,
  checked against Heckl's Green's-function method in tests/test_receptance.py), and half the
  wheelset's unsprung mass per wheel; 1/(...) is averaged over seven wheel positions along the
  bay (the receptance changes along it, slowly against the wavelength);
- the patch-filtered, linearised work per unit area: d/dN of sum_e P_e dA_e exp(-i k x_e) /
  (2 b V) over a FASTSIM strip march written out below (parabolic bound, the operating
  creepage alone), whose ellipse grows with N by Hertz (a, b ~ N^(1/3)).

What the linear model leaves out: the creepage the rail head's longitudinal motion adds (the
vertical bending turns the head; with the head at its real 91 mm above the axis the loop's growth
at the pinned-pinned wavelength is lower than with it 20 mm above, by the ratio docs/corrugation.md
quotes from docs/corrugation_checks.py, so the check puts the head 20 mm above the axis), the
parametric excitation of a wheel moving along the bay (the receptance is taken as if the wheel
stood at each position), the wheelset's longitudinal and pitch dynamics (the creepage is held at
its operating value) and the wave travel of the moving load.
"""

import math
import warnings

import numpy as np
import pytest

from railcyc.case import resolve_case
from railcyc.model.contact import hertz, kalker_coefficients
from railcyc.studies.convergence import small_sinusoid_growth
from railcyc.studies.receptance import receptance_matrix

BAYS = 30  # an 18 m ring: the rail waves at 1-1.6 kHz decay long before they come round
LENGTH_M = BAYS * 0.6
HARMONICS = (480, 600, 720)  # 37.5, 30 and 25 mm on the ring
AMPLITUDE_M = 2e-8
SPEED = 40.0
TRACTION_CREEPAGE = 2e-3
E, NU, MU = 2.1e11, 0.3, 0.3
G = E / (2 * (1 + NU))
WHEEL_MASS_KG = 750.0  # half the 1500 kg wheelset on each rail
WEAR_COEFFICIENT = 6.8e-13
HEAD_M = 0.02
MAX_FREQUENCY_HZ = 4000.0
#: Wheel positions over half a bay, from over a sleeper (0.3 m) to mid-span (0.6 m); by symmetry
#: they stand for the whole bay (trapezoidal weights).
POSITIONS_M = 0.3 + np.linspace(0.0, 0.3, 7)
WEIGHTS = np.r_[0.5, np.ones(5), 0.5] / 6.0


def time_domain(head_above_axis_m: float = HEAD_M) -> tuple:
    """The loop's Q per sinusoid (railcyc.studies.convergence.small_sinusoid_growth), and wheel
    0's operating creepage and normal force."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # the default step may shrink, with a warning
        growth = small_sinusoid_growth(
            {
                # the paper preset: the creep forces act on every rail mode, as in the linear
                # model, whose creepage has no rail motion at all (no creep band to leave out)
                "preset": "paper",
                "track": {"bays": BAYS},
                # the head 20 mm above the axis instead of 91 mm: the creepage its longitudinal
                # motion adds, which the linear model leaves out, shrinks 4.5 times
                "rail": {
                    "max_frequency_hz": MAX_FREQUENCY_HZ,
                    "head_above_axis_m": head_above_axis_m,
                },
                "vehicle": {"traction_creepage": TRACTION_CREEPAGE},
                "excitation": {
                    "rail": [
                        {
                            "kind": "harmonic",
                            "wavelength_m": LENGTH_M / m,
                            "amplitude_m": AMPLITUDE_M,
                        }
                        for m in HARMONICS
                    ]
                },
            }
        )
    q = np.array(growth["q_real"]) + 1j * np.array(growth["q_imag"])
    return q, growth["creepage"], growth["normal_force_n"]


def geometry(n: float) -> dict:
    return hertz(
        wheel_radius_m=0.46,
        crown_radius_m=0.30,
        youngs_modulus_pa=E,
        poisson_ratio=NU,
        normal_force_n=n,
    )


def filtered_work(n: float, k: float, xi: float, c11: float, grid: int = 20) -> complex:
    """sum_e P_e dA_e exp(-i k x_e) / (2 b V): the work per unit area one passage lays down,
    filtered by the patch at wavenumber k. FASTSIM (Kalker 1982) with xi alone, marched from the
    leading edge; the power of each interval with the traction's mean over it."""
    g = geometry(n)
    a, b = g["semi_axis_rolling_m"], g["semi_axis_lateral_m"]
    flexibility = 8 * a / (3 * c11 * G)
    peak = MU * 2 * n / (math.pi * a * b)
    dy = 2 * b / grid
    total = 0j
    for j in range(grid):
        y = -b + (j + 0.5) * dy
        a_y = a * math.sqrt(1 - (y / b) ** 2)
        dx = 2 * a_y / grid
        p, x_prev = 0.0, a_y
        for i in range(grid):
            x = a_y - (i + 0.5) * dx
            predicted = p - (x_prev - x) * xi / flexibility
            bound = peak * max(1 - (y / b) ** 2 - (x / a) ** 2, 0.0)
            new = predicted if abs(predicted) <= bound else math.copysign(bound, predicted)
            work = 0.5 * abs((new + p) * flexibility * (new - predicted))
            if i == grid - 1:  # the traction relaxes to zero at the trailing edge
                work += 0.5 * abs(new * flexibility * (new - (x + a_y) * xi / flexibility))
            total += SPEED * work * dy * np.exp(-1j * k * x)
            p, x_prev = new, x
    return total / (2 * b * SPEED)


def prediction(xi: float, n: float) -> np.ndarray:
    g = geometry(n)
    c11 = kalker_coefficients(
        semi_axis_rolling_m=g["semi_axis_rolling_m"],
        semi_axis_lateral_m=g["semi_axis_lateral_m"],
        poisson_ratio=NU,
    )[0]
    k_hertz = 1.5 * n / g["approach_m"]
    freq = np.array([SPEED * m / LENGTH_M for m in HARMONICS])
    # the vertical point receptance of the track in the frequency domain
    # (railcyc.studies.receptance,
    # checked against Heckl's method in tests/test_receptance.py): the half-track is the track
    # under the wheelset's symmetric load; the same ring and rail modes as the time domain
    # (the paper preset, as the time domain: its modes alone, without R)
    half = resolve_case(
        {
            "preset": "paper",
            "track": {"bays": BAYS, "rails": 1},
            "rail": {"max_frequency_hz": MAX_FREQUENCY_HZ},
        }
    )
    receptance = receptance_matrix(half, freq, POSITIONS_M, POSITIONS_M)
    out = []
    for m, f, h in zip(HARMONICS, freq, receptance):
        alpha_r = np.diagonal(h)
        k = 2 * math.pi * m / LENGTH_M
        w = 2 * math.pi * f
        force = np.sum(WEIGHTS / (1.0 / k_hertz + alpha_r - 1.0 / (WHEEL_MASS_KG * w * w)))
        dn = 1e-3 * n
        slope = (filtered_work(n + dn, k, xi, c11) - filtered_work(n - dn, k, xi, c11)) / (2 * dn)
        out.append(slope * force)
    return np.array(out)


def small_amplitude_measures() -> dict:
    """Per sinusoid (37.5, 30, 25 mm): the loop's growth (dB per 10^6 passages, -k Re(Q) 10^6
    20 / ln 10) and the time domain's Q over the prediction, its real part and its modulus."""
    q, xi, n = time_domain()
    predicted = prediction(xi, n)
    return {
        "wavelength_mm": [1e3 * LENGTH_M / m for m in HARMONICS],
        "growth_db_per_1e6": (-WEAR_COEFFICIENT * q.real * 1e6 * 20 / math.log(10)).tolist(),
        "real_ratio": (q.real / predicted.real).tolist(),
        "magnitude_ratio": (np.abs(q) / np.abs(predicted)).tolist(),
    }


@pytest.mark.slow  # over ~10 s: CI runs it after the quick suite
def test_small_sinusoids_grow_as_the_linearised_prediction():
    m = small_amplitude_measures()
    growth_db = np.array(m["growth_db_per_1e6"])
    # clearly positive for all three
    assert np.all(growth_db > 50.0), growth_db
    # Time domain over prediction, measured: real parts (the growth) 1.139, 0.983, 1.017 at
    # 37.5, 30 and 25 mm; magnitudes 1.017, 0.987, 1.006. The phase of Q carries the growth, so
    # its real part is the more sensitive: within 10 % at 30 and 25 mm, and the magnitudes
    # within 5 %. At the pinned-pinned 37.5 mm the real part is held to 15 %: there the
    # receptance changes fastest along the bay, and the linear model stands the wheel still
    # at each position (no parametric excitation). (Before the kernel laid each step's wear
    # centred on the contact it lagged by half a step, 0.4 mm here, which read 1.090, 0.923,
    # 0.961.) With Heckl's continuous beam at two wheel positions (over a sleeper, mid-span) in
    # place of the modal receptance at seven, the real parts read 2.06, 1.01, 1.11: at the
    # pinned-pinned wavelength the receptance changes sharply along the bay, and the continuous
    # beam has no modal truncation.
    ratio, magnitude = np.array(m["real_ratio"]), np.array(m["magnitude_ratio"])
    assert abs(ratio[0] - 1.0) < 0.15, ratio
    assert np.all(np.abs(ratio[1:] - 1.0) < 0.10), ratio
    assert np.all(np.abs(magnitude - 1.0) < 0.05), magnitude
