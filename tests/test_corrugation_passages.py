"""The corrugation loop's step in the passages N (docs/corrugation.md,
"Integration in the passages"): the Runge-Kutta step against the exact solution of a linear
model of a corrugation harmonic, and on the real loop against a finer step."""

import numpy as np
import pytest
import scipy.linalg

from railcyc.case import CORRUGATION_SCHEMES, resolve_case
from railcyc.studies.corrugation import SCHEMES, passage_step, run_corrugation
from test_corrugation import ROUGH, small_case


def harmonic_block(growth_per_passage: float, rotation_per_passage: float) -> np.ndarray:
    """d/dN of a ring harmonic's (cos, sin) amplitudes under a wear of complex ratio
    Q = -(growth + i rotation) to it: it grows and its phase turns."""
    return np.array(
        [[growth_per_passage, -rotation_per_passage], [rotation_per_passage, growth_per_passage]]
    )


#: Two harmonics, one growing at 434 dB per 10^6 passages (the example study's peak), one
#: decaying while it turns fast, coupled weakly (the wear of one laid on the other).
A = np.zeros((4, 4))
A[:2, :2] = harmonic_block(5e-5, 1e-4)
A[2:, 2:] = harmonic_block(-2e-5, 3e-4)
A[0, 2] = A[2, 0] = 1e-5
R0_M = np.array([1.0, 0.0, 0.5, -0.3]) * 1e-7
TOTAL_PASSAGES = 4e4


def global_error(scheme: str, steps: int) -> float:
    """Relative error of ``steps`` steps over TOTAL_PASSAGES against expm."""
    exact = scipy.linalg.expm(A * TOTAL_PASSAGES) @ R0_M
    calls = []

    def rate(r):
        calls.append(r)
        return A @ r

    r = R0_M
    for _ in range(steps):
        r, slopes = passage_step(r, rate, TOTAL_PASSAGES / steps, scheme)
    # one rate evaluation (one lap, in the loop) per stage of the tableau
    assert len(calls) == steps * len(SCHEMES[scheme][1]) == steps * len(slopes)
    return float(np.linalg.norm(r - exact) / np.linalg.norm(exact))


#: The steps of the order check per scheme (the coarse run; the fine one takes twice as many).
ORDER_STEPS = {"rk4": 16, "euler": 256}


def observed_order(scheme: str, steps: int) -> float:
    """log2 of the global error's fall from ``steps`` to ``2 steps`` steps."""
    return float(np.log2(global_error(scheme, steps) / global_error(scheme, 2 * steps)))


@pytest.mark.parametrize("scheme, order", [("rk4", 4), ("euler", 1)])
def test_step_converges_at_the_order_of_its_tableau(scheme, order):
    steps = ORDER_STEPS[scheme]
    fine = global_error(scheme, 2 * steps)
    observed = observed_order(scheme, steps)
    # The error is C h^p (1 + O(|lambda| h)): with |lambda| h at most 0.75 (RK4 at 16 steps),
    # whose next term is h^5 against h^4 with a small coefficient, and 0.05 (Euler at 256), the
    # observed order is p within 0.1 (measured 4.02 and 1.01). RK4's errors (1e-3, 7e-5) stay
    # far above round-off.
    assert observed == pytest.approx(order, abs=0.1)
    assert fine > 1e-12


def test_every_scheme_the_case_takes_has_a_tableau_of_its_order():
    assert set(SCHEMES) == set(CORRUGATION_SCHEMES)
    for scheme, order in (("rk4", 4), ("euler", 1)):
        rows, b = SCHEMES[scheme]
        a = np.zeros((len(b), len(b)))
        for i, row in enumerate(rows, start=1):
            a[i, : len(row)] = row
        b, c = np.array(b), a.sum(axis=1)
        # the order conditions up to the scheme's order (Butcher), on the tree of each
        conditions = [(b.sum(), 1.0)]
        if order >= 4:
            conditions += [
                (b @ c, 1 / 2),
                (b @ c**2, 1 / 3),
                (b @ a @ c, 1 / 6),
                (b @ c**3, 1 / 4),
                (b @ (c * (a @ c)), 1 / 8),
                (b @ a @ c**2, 1 / 12),
                (b @ a @ a @ c, 1 / 24),
            ]
        for value, expected in conditions:
            assert value == pytest.approx(expected, rel=1e-15)


def test_euler_is_the_explicit_step():
    # the one-stage tableau is r + N f(r), exactly
    r, _ = passage_step(R0_M, lambda r: A @ r, 1e3, "euler")
    np.testing.assert_array_equal(r, R0_M + 1e3 * (A @ R0_M))


# --------------------------------------------------------------------------------------------
# the real loop

#: 31.6 mm on the 3.6 m ring (harmonic 114), the fastest-growing band of this small model
#: (about 950 dB per 10^6 passages), 100 nm (-20 dB re 1 um): a small amplitude.
HARMONIC = {"kind": "harmonic", "wavelength_m": 3.6 / 114, "amplitude_m": 1e-7}
BAND_M = 0.0315
TOTAL = 1e4


def band_growth_db_per_1e6(scheme: str, iterations: int, tmp_path) -> float:
    """The band's level change over TOTAL passages, per 10^6 passages (the same two points
    whatever the step, so the runs differ only in the integration)."""
    case = small_case(
        vehicle={"traction_creepage": 2e-3},
        corrugation={
            "min_wavelength_m": 0.025,
            "max_wavelength_m": 0.04,
            "scheme": scheme,
            "iterations": iterations,
            "passages_per_iteration": TOTAL / iterations,
        },
    )
    case["excitation"]["rail"] = [HARMONIC]
    out = tmp_path / f"{scheme}_{iterations}"
    run_corrugation(resolve_case(case), out, progress=False, plot=False)
    for row in (out / "corrugation.csv").read_text().splitlines()[1:]:
        values = [float(v) for v in row.split(",")]
        if values[1] == BAND_M:
            return (values[-2] - values[2]) / TOTAL * 1e6
    raise AssertionError(f"no {BAND_M} m band")


def loop_growth(tmp_path) -> dict:
    """The band's growth (dB per 10^6 passages) over TOTAL passages: RK4 in 2 steps (the
    reference) and in 1, Euler in 1."""
    return {
        "rk4_2": band_growth_db_per_1e6("rk4", 2, tmp_path),
        "rk4_1": band_growth_db_per_1e6("rk4", 1, tmp_path),
        "euler_1": band_growth_db_per_1e6("euler", 1, tmp_path),
    }


@pytest.mark.slow  # over ~10 s: CI runs it after the quick suite
def test_rk4_growth_rate_matches_a_finer_step_where_euler_does_not(tmp_path):
    growth = loop_growth(tmp_path)
    reference, rk4, euler = growth["rk4_2"], growth["rk4_1"], growth["euler_1"]
    assert reference > 500.0  # the band grows fast: one step of 10^4 passages is ~9.5 dB
    # RK4 over one step of z = sigma N = 1.1 (950 dB per 10^6 passages) on a growing harmonic:
    # exp(z) against its fourth-order Taylor sum is 0.5 % of the level change; the reference's
    # own error is a sixteenth of that, and each lap's start from the previous lap's state adds
    # a transient, measured with 1, 2 and 4 steps to move the rate by 0.15 % at most. So 1 %
    # (measured 0.15 %).
    assert rk4 == pytest.approx(reference, rel=0.01)
    # Euler at the same step is first order: 1 + z against exp(z) leaves it some 30 % low for
    # a real z = 1.1 (measured 41 % low, the harmonic's phase turning as well): the test above
    # tells the schemes apart.
    assert euler < 0.8 * reference


def test_the_filter_keeps_the_harmonic_at_half_the_shortest_band_whatever_the_round_off():
    # a 3.6 m ring and 20 mm: harmonic 360 has exactly half the shortest wavelength (10 mm),
    # and is kept for the ring length as given and as a sum of bays delivers it
    import dataclasses

    from railcyc.studies.corrugation import corrugation_settings, wear_rate_m_per_passage

    cells = 1440
    x = np.arange(cells) * 3.6 / cells
    work = np.cos(2 * np.pi * 360 * x / 3.6) + np.cos(2 * np.pi * 361 * x / 3.6)
    case = small_case(excitation=ROUGH, corrugation={"min_wavelength_m": 0.02})
    settings = corrugation_settings(case)
    settings = dataclasses.replace(settings, wear_coefficient_m3_per_j=1.0)
    for length in (3.6, 6 * 0.6, 3.5999999999999996, 3.6000000000000005):
        kept = np.fft.rfft(wear_rate_m_per_passage(work[None, :], settings, length)[0])
        # 360 kept whole, 361 (shorter than 10 mm) removed, to round-off of the transforms
        assert abs(kept[360]) == pytest.approx(cells / 2, rel=1e-12)
        assert abs(kept[361]) < 1e-9 * cells
