"""Track receptance of the modal model (railcyc.studies.receptance) against an independent solution.

The independent solution (railcyc.studies.references), sharing nothing with railcyc's modes but the
numbers of docs/paper-case.md, is Heckl's Green's-function method for an infinite, periodically
supported Timoshenko beam (M. A. Heckl, "Coupled waves on a periodically supported Timoshenko
beam", J. Sound Vib. 252 (2002) 849-882):

1. the free infinite Timoshenko beam's response to a point force and to a point moment, in closed
   form from the two wavenumber pairs of the beam at the frequency (each branch taken as the one
   that decays away from the load, i.e. outgoing with damping);
2. the reactions of 2 * N_SIDE discrete supports around the load, each a dynamic stiffness (the
   railpad in series with the sleeper mass on its ballast, and the pad's rotational restraint),
   from one linear system u_i = G(x_i - x_0) F - sum_j G(x_i - x_j) K_j u_j;
3. the response w(x) = G(x - x_0) F - sum_j G(x - x_j) K_j u_j.

Time dependence exp(i omega t); receptances are vertical displacement over force (m/N).
"""

import math

import numpy as np
import pytest

from railcyc.case import resolve_case
from railcyc.studies.receptance import (
    point_and_transfer_over_and_between_sleepers,
    receptance_matrix,
    receptance_peaks,
    track_receptance,
    write_receptance,
)
from railcyc.studies.references import ALL_HZ as F_ALL
from railcyc.studies.references import (
    AREA,
    BALLAST_C,
    BALLAST_K,
    BAY,
    H_FOOT,
    KAPPA,
    LOSS_FACTOR,
    MASS_PER_LENGTH,
    NU,
    PAD_C,
    PAD_C_ROT,
    PAD_K,
    PAD_K_ROT,
    PINNED_PINNED_FREE_HZ,
    SECOND_MOMENT,
    SLEEPER_HALF_MASS,
    E,
    extremum_hz,
    free_beam_green,
    half_track_case,
    heckl_receptance,
    nominal_third_octave_bands,
    support_stiffness,
    timoshenko_beam,
)
from railcyc.studies.references import BAND_HZ as F_BAND
from railcyc.studies.references import PINNED_PINNED_BAND_HZ as F_PP

# ---------------------------------------------------------------------------------------------
# Frequency grids and the results, computed once per module
# ---------------------------------------------------------------------------------------------
CUTOFFS = (None, 5000.0, 10000.0)  # 101 modes (~2.25 kHz), then more modes


@pytest.fixture(scope="module")
def heckl():
    # over sleeper (x = 0.3), mid-span (x = 0), over sleeper to the next sleeper (0.3 -> 0.9)
    h = heckl_receptance(F_ALL, [(0.3, 0.3), (0.0, 0.0), (0.3, 0.9)])
    return {"over_sleeper": h[:, 0], "mid_span": h[:, 1], "transfer_one_bay": h[:, 2]}


@pytest.fixture(scope="module")
def modal():
    return {
        cut: point_and_transfer_over_and_between_sleepers(half_track_case(cut), F_ALL)
        for cut in CUTOFFS
    }


def on_grid(curve_f, curve, f):
    idx = np.searchsorted(curve_f, f)
    assert np.allclose(curve_f[idx], f)
    return curve[idx]


def log_errors(modal_result, heckl_result, key, lo=50.0, hi=1800.0):
    f = modal_result["frequency_hz"]
    band = F_BAND[(F_BAND >= lo) & (F_BAND <= hi)]
    band = band[np.isin(band, f)]
    ratio = on_grid(f, modal_result[key], band) / on_grid(F_ALL, heckl_result[key], band)
    err = np.abs(np.log10(np.abs(ratio)))
    return float(np.median(err)), float(err.max()), float(band[np.argmax(err)])


# ---------------------------------------------------------------------------------------------
# The independent solution checked on its own
# ---------------------------------------------------------------------------------------------
def test_free_beam_green_function_slender_limit_and_reciprocity():
    beam = timoshenko_beam(loss_factor=0.0, slender=True)
    omega = 2 * math.pi * 300.0
    k = (MASS_PER_LENGTH * omega**2 / beam["EI"].real) ** 0.25
    # infinite Euler-Bernoulli beam, exp(i w t): H = -(1 + i) / (4 EI k^3)
    expected = -(1 + 1j) / (4 * beam["EI"].real * k**3)
    assert free_beam_green(0.0, omega, beam)[0, 0, 0] == pytest.approx(expected, rel=1e-6)
    # Maxwell-Betti: W at x from a moment at 0 equals Psi at 0 from a force at x
    beam = timoshenko_beam()
    g = free_beam_green([0.37, -0.37], omega, beam)
    assert g[0, 1, 0] == pytest.approx(g[1, 0, 1], rel=1e-12)
    assert g[0, 1, 0] == pytest.approx(-g[0, 1, 1], rel=1e-12)  # W_M odd
    # the equations hold away from the load (central differences, step 1 mm)
    x = np.array([0.499, 0.5, 0.501])
    w_, psi = free_beam_green(x, omega, beam)[:, 0]
    h = 1e-3
    d2w, dpsi = (w_[2] - 2 * w_[1] + w_[0]) / h**2, (psi[2] - psi[0]) / (2 * h)
    kag, m = beam["kAG"], beam["m"]
    residual = kag * (d2w - dpsi) + m * omega**2 * w_[1]
    assert abs(residual) < 1e-5 * abs(m * omega**2 * w_[1])


def test_heckl_tends_to_the_winkler_beam_of_benchmark_1():
    # docs/classical-checks.md item 1: static Euler-Bernoulli beam on a Winkler bed of the reference
    # support stiffness per length k = (pad in series with ballast) / L_b = 71.4 MN/m^2.
    # Heckl's discrete supports at 1 Hz (dynamic effects ~1e-4), undamped, the bay divided by 8
    # with the support stiffness per length held, tend to w0 = F beta / (2 k).
    k_series = PAD_K * BALLAST_K / (PAD_K + BALLAST_K)
    k_per_length = k_series / BAY
    beta = (k_per_length / (4 * E * SECOND_MOMENT)) ** 0.25
    w0 = beta / (2 * k_per_length)
    slender = timoshenko_beam(loss_factor=0.0, slender=True)
    fine = BAY / 8

    def fine_support(omega):
        return support_stiffness(omega, PAD_K / 8, 0.0, SLEEPER_HALF_MASS / 8, BALLAST_K / 8, 0.0)

    h = heckl_receptance(
        [1.0],
        [(fine / 2, fine / 2)],
        beam=slender,
        bay=fine,
        n_side=160,
        rotation=False,
        support=fine_support,
    )[0, 0]
    assert k_per_length == pytest.approx(71.4e6, rel=1e-3)
    # 1/8 of a bay: the discreteness effect is (L_b beta)^4 / 8^4 small; 0.2 % allows it
    assert h.real == pytest.approx(w0, rel=2e-3)
    # the reference track itself (0.6 m bays, Timoshenko, over a sleeper): "a few per cent"
    # above the Winkler value (docs/classical-checks.md: w0 about 0.9 mm at 100 kN)
    h = heckl_receptance(
        [1.0],
        [(BAY / 2, BAY / 2)],
        beam=timoshenko_beam(0.0),
        support=lambda w: support_stiffness(w, pad_c=0.0, ballast_c=0.0),
    )[0, 0]
    assert 1e5 * w0 == pytest.approx(0.905e-3, rel=2e-3)
    assert 1.0 < h.real / w0 < 1.06


def test_the_parameters_are_the_preset_half_track_case():
    case = half_track_case()
    rail, pad = case["rail"], case["pad"]
    assert (
        rail["youngs_modulus_pa"],
        rail["poisson_ratio"],
        rail["shear_coefficient_vertical"],
        rail["area_m2"],
        rail["second_moment_vertical_m4"],
        rail["mass_per_length_kg_per_m"],
    ) == (E, NU, KAPPA, AREA, SECOND_MOMENT, MASS_PER_LENGTH)
    assert 2 * rail["modal_damping_ratio"] == LOSS_FACTOR
    assert rail["foot_below_axis_m"] == H_FOOT
    assert (pad["stiffness"][2], pad["damping"][2]) == (PAD_K, PAD_C)
    assert pad["stiffness"][0] * H_FOOT**2 + pad["stiffness"][4] == pytest.approx(PAD_K_ROT)
    assert pad["damping"][0] * H_FOOT**2 + pad["damping"][4] == pytest.approx(PAD_C_ROT)
    assert case["sleeper"]["mass_kg"] / 2 == SLEEPER_HALF_MASS
    ballast = case["ballast"]
    assert (
        ballast["vertical_stiffness_n_per_m"] / 2,
        ballast["vertical_damping_n_s_per_m"] / 2,
    ) == (BALLAST_K, BALLAST_C)
    assert case["track"]["bay_length_m"] == BAY


# ---------------------------------------------------------------------------------------------
# Modal model against Heckl
# ---------------------------------------------------------------------------------------------
def test_modal_receptance_agrees_with_heckl_over_the_band(modal, heckl):
    r = modal[None]
    assert r["n_rail_modes"] == 101 and r["rails"] == 1
    # 50 Hz - 1.8 kHz: the ring's 101 modes reach 2.25 kHz, and below 50 Hz the 36 m ring is
    # not yet "infinite" for the lightly decaying low-frequency waves.  Measured (log10 of the
    # magnitude ratio, modal / Heckl): medians 0.0072 / 0.0115 / 0.0086 decades (1.7 / 2.7 /
    # 2.0 %) over a sleeper / at mid-span / one bay transfer.  The 101-mode rail is stiff by its
    # truncation (docs/model.md: 3 % statically between sleepers), so the medians are held to
    # 0.02 decades (4.7 %).
    for key in ("over_sleeper", "mid_span", "transfer_one_bay"):
        assert log_errors(r, heckl, key)[0] < 0.02, key
    # Up to 900 Hz the worst points are where truncation moves a feature: the mid-span dip at
    # 225 -> 236 Hz and the rail-on-pad resonance at 487 -> 505 Hz; measured max 0.108 (over a
    # sleeper, at 880 Hz, on the flank of the displaced anti-resonance), 0.102 (mid-span,
    # 266 Hz), 0.055 (transfer).  Held to 0.15 decades (41 %): a truncation effect, which the
    # next test shows shrinking with more modes.
    for key in ("over_sleeper", "mid_span", "transfer_one_bay"):
        assert log_errors(r, heckl, key, hi=900.0)[1] < 0.15, key
    # Over the whole band the worst point is next to the over-sleeper anti-resonance, which the
    # truncation moves from 1110 Hz (Heckl) to 1146 Hz: 0.30 decades (a factor 2) there;
    # mid-span and transfer stay within 0.122 decades.  Held to 0.4 and 0.16.
    assert log_errors(r, heckl, "over_sleeper")[1] < 0.4
    assert log_errors(r, heckl, "mid_span")[1] < 0.16
    assert log_errors(r, heckl, "transfer_one_bay")[1] < 0.16


def test_more_rail_modes_converge_to_heckl(modal, heckl):
    # The worst error over 50 Hz - 1.8 kHz falls as the cut-off rises from 2.25 kHz (101 modes)
    # to 5 kHz (191) and 10 kHz (363): over a sleeper 0.30 -> 0.144 -> 0.073 decades (next to
    # the anti-resonance, still 8 Hz high), mid-span 0.122 -> 0.067 -> 0.027, transfer 0.122 ->
    # 0.023 -> 0.012; medians with 363 modes 0.0023 / 0.0022 / 0.0035 decades (0.5-0.8 %).  Two
    # independent methods, one converged answer: held to 0.1 (max) and 0.005 (median) decades
    # for 363 modes.
    for key in ("over_sleeper", "mid_span", "transfer_one_bay"):
        errs = [log_errors(modal[c], heckl, key) for c in CUTOFFS]
        worst = [e[1] for e in errs]
        assert worst[0] > worst[1] > worst[2], (key, worst)
        assert worst[2] < 0.1 and errs[2][0] < 0.005, (key, errs)
    # the rail-on-pad resonance (over a sleeper) and the over-sleeper anti-resonance come down
    # onto Heckl's, from above: 505.7 -> 493.2 -> 489.7 (Heckl 487.3) Hz and 1146.4 -> 1126.3
    # -> 1117.9 (Heckl 1109.5) Hz
    pad = [
        extremum_hz(modal[c]["frequency_hz"], modal[c]["over_sleeper"], 300, 800) for c in CUTOFFS
    ]
    dips = [
        extremum_hz(modal[c]["frequency_hz"], modal[c]["over_sleeper"], 1060, 1180, "min")
        for c in CUTOFFS
    ]
    pad_heckl = extremum_hz(F_ALL, heckl["over_sleeper"], 300, 800)
    dip_heckl = extremum_hz(F_ALL, heckl["over_sleeper"], 1060, 1180, "min")
    assert pad[0] > pad[1] > pad[2] > pad_heckl
    assert dips[0] > dips[1] > dips[2] > dip_heckl
    assert pad[2] == pytest.approx(pad_heckl, rel=0.01)
    assert dips[2] == pytest.approx(dip_heckl, rel=0.01)


def test_residual_flexibility_brings_the_paper_modes_to_heckl(modal, heckl):
    """The paper's 101 modes with the residual flexibility R (the kernel's model: the pads in
    series with R as equivalent pads, and R's head terms) against Heckl over 50 Hz - 1.8 kHz."""
    case = resolve_case(
        {"preset": "paper", "track": {"rails": 1}, "rail": {"residual_flexibility": True}}
    )
    r = point_and_transfer_over_and_between_sleepers(case, F_ALL)
    assert r["n_rail_modes"] == modal[None]["n_rail_modes"] == 101
    for key in ("over_sleeper", "mid_span", "transfer_one_bay"):
        median, worst, _ = log_errors(r, heckl, key)
        median_modes, worst_modes, _ = log_errors(modal[None], heckl, key)
        # Measured: medians 0.0018 / 0.0015 / 0.0010 decades (0.2-0.4 %) against the modes
        # alone's 0.0072 / 0.0115 / 0.0086.  Held to 0.004 (0.9 %): half the modes alone's
        # best, and above what the equivalent pad's second-order error in omega C_p / K_p
        # leaves (docs/residual-flexibility.md).
        assert median < 0.004, key
        assert median < 0.5 * median_modes, key
        # Worst point: 0.026 / 0.011 / 0.040 decades against the modes alone's 0.30 / 0.12 /
        # 0.12 (the displaced over-sleeper anti-resonance).  Held to 0.06 (15 %), which the
        # modes alone miss at every position.
        assert worst < 0.06 < worst_modes, key


def test_quasi_static_receptance_shows_the_modal_truncation():
    # docs/model.md section 2: with the paper's 101 modes the static rail deflection is about 3 %
    # too stiff between sleepers and 0.5 % over a sleeper.  At 1 Hz (dynamics ~1e-4), modal /
    # Heckl: mid-span 0.9662 (101 modes), 0.9910 (191), 0.9943 (363); over a sleeper 0.9931,
    # 0.9958, 0.9978 (and 0.9994 with 1421 modes, a 40 kHz cut-off: the modal sum converges
    # like 1 / N, the Timoshenko modes' stiffness growing only as k^2 at high k).
    heckl = heckl_receptance([1.0], [(0.3, 0.3), (0.0, 0.0)])[0]
    over, mid = [], []
    for cut in CUTOFFS:
        r = track_receptance(half_track_case(cut), [1.0], 18.3, [18.0])
        over.append(abs(r["point_receptance_m_per_n"][0] / heckl[0]))
        mid.append(
            abs(
                track_receptance(half_track_case(cut), [1.0], 18.0)["point_receptance_m_per_n"][0]
                / heckl[1]
            )
        )
    assert over[0] < over[1] < over[2] < 1.0 and mid[0] < mid[1] < mid[2] < 1.0
    assert mid[0] == pytest.approx(0.966, abs=0.005)  # "about 3 %" stiffer
    assert over[0] == pytest.approx(0.993, abs=0.003)  # "0.5 %": 0.7 % here
    assert mid[2] > 0.99 and over[2] > 0.995
    # the static deflection under a 100 kN wheel over a sleeper: 0.94 mm (docs/classical-checks.md
    # item 1: about 0.9 mm on the Winkler beam, a few per cent below the discrete model)
    assert 1e5 * abs(heckl[0]) == pytest.approx(0.94e-3, rel=0.01)


def test_resonance_frequencies_agree_with_heckl(modal, heckl):
    r = modal[None]
    f = r["frequency_hz"]
    # track resonance (rail and sleepers bouncing on the ballast): 73.04 and 73.03 Hz; the grid
    # step is 2 % and the parabola refines it, so 1 Hz is the resolution
    track_modal = extremum_hz(f, r["over_sleeper"], 50, 150)
    track_heckl = extremum_hz(F_ALL, heckl["over_sleeper"], 50, 150)
    assert track_modal == pytest.approx(track_heckl, abs=1.0)
    # rail-on-pad resonance: Heckl 487.3 Hz; the 101-mode rail is too stiff locally and puts it
    # at 505.7 Hz (+3.8 %); held to 5 %, and above
    pad_modal = extremum_hz(f, r["over_sleeper"], 300, 800)
    pad_heckl = extremum_hz(F_ALL, heckl["over_sleeper"], 300, 800)
    assert pad_modal == pytest.approx(pad_heckl, rel=0.05)
    assert pad_modal > pad_heckl
    # pinned-pinned peak at mid-span (2 Hz grid, refined; a 0.25 Hz grid moves it < 0.01 Hz):
    # Heckl 1072.2 Hz, above the free rail's 1069.0 Hz because the pads also hold the rail's
    # rotation (without that restraint Heckl gives 1069.2 Hz); modal 1073.1 Hz.  Held to
    # 1069-1076 Hz for Heckl and 2 Hz between the two.
    pp_modal = extremum_hz(f, r["mid_span"], 1040, 1120)
    pp_heckl = extremum_hz(F_ALL, heckl["mid_span"], 1040, 1120)
    assert PINNED_PINNED_FREE_HZ < pp_heckl < PINNED_PINNED_FREE_HZ + 7.0
    assert pp_modal == pytest.approx(pp_heckl, abs=2.0)
    # its height: 2.87e-9 against 2.79e-9 m/N (+3 %); the modal rail damping (2 xi omega_r) and
    # Heckl's loss factor 2 xi agree only at resonance, so 0.05 decades (12 %)
    peak = np.abs(on_grid(f, r["mid_span"], F_PP)).max()
    assert abs(math.log10(peak / np.abs(on_grid(F_ALL, heckl["mid_span"], F_PP)).max())) < 0.05


def test_benchmark_7_statements_for_the_reference_track(modal):
    # docs/classical-checks.md item 7, on the modal model itself (101 modes, the paper's basis),
    # with the module's own peak finder
    r = modal[None]
    f = r["frequency_hz"]
    over, mid = r["over_sleeper"], r["mid_span"]
    peaks = receptance_peaks(f, over)
    # track resonance below 100 Hz: 73.0 Hz
    track = peaks[peaks < 150]
    assert track.size == 1 and 60 < track[0] < 100
    # rail-on-pad resonance of a few hundred Hz: 505.6 Hz
    pad = peaks[(peaks > 200) & (peaks < 900)]
    assert pad.size == 1 and 300 < pad[0] < 700
    # pinned-pinned peak near 1070 Hz at mid-span: 1073.1 Hz
    pp = receptance_peaks(f, mid)
    pp = pp[(pp > 900) & (pp < 1300)]
    assert pp.size == 1 and abs(pp[0] - 1070.0) < 5.0
    # ... and an anti-resonance over a sleeper just above it (1146 Hz; Heckl 1110 Hz); at the
    # pinned-pinned frequency the over-sleeper receptance is 6 times below the mid-span one
    dips = receptance_peaks(f, over, minima=True)
    dips = dips[(dips > pp[0]) & (dips < 1.1 * pp[0])]
    assert dips.size == 1
    at_pp = np.argmin(np.abs(f - pp[0]))
    assert abs(mid[at_pp]) > 4 * abs(over[at_pp])
    # phase: a compliance at low frequency, lagging through the (ballast-damped) track
    # resonance: -20 degrees at 50 Hz, -47 at 73 Hz
    assert -0.6 < np.angle(over[0]) < 0.0
    assert -math.pi / 2 < np.angle(over[np.argmin(np.abs(f - track[0]))]) < np.angle(over[0])


# ---------------------------------------------------------------------------------------------
# The API
# ---------------------------------------------------------------------------------------------
def test_track_receptance_fields_and_reciprocity():
    case = half_track_case()
    f = [100.0, 700.0, 1070.0]
    a = track_receptance(case, f, 18.3, [18.0, 18.9])
    b = track_receptance(case, f, 18.9, [18.3])
    assert a["point_receptance_m_per_n"].shape == (3,)
    assert a["transfer_receptance_m_per_n"].shape == (3, 2)
    np.testing.assert_allclose(a["point_magnitude_m_per_n"], np.abs(a["point_receptance_m_per_n"]))
    np.testing.assert_allclose(a["transfer_phase_rad"], np.angle(a["transfer_receptance_m_per_n"]))
    # Maxwell-Betti reciprocity of the symmetric modal system
    np.testing.assert_allclose(
        a["transfer_receptance_m_per_n"][:, 1], b["transfer_receptance_m_per_n"][:, 0], rtol=1e-9
    )
    # the ring is periodic in the bay: the same point one bay on, or one lap on
    c = track_receptance(case, f, 18.3 + 0.6 + 36.0)
    np.testing.assert_allclose(
        c["point_receptance_m_per_n"], a["point_receptance_m_per_n"], rtol=1e-9
    )
    assert a["pinned_pinned_hz"] == pytest.approx(PINNED_PINNED_FREE_HZ, abs=0.05)
    assert a["n_rail_modes"] == 101 and a["ring_length_m"] == pytest.approx(36.0)


@pytest.mark.parametrize(
    "user",
    [
        {"track": {"rails": 1}},
        {"track": {"rails": 1, "bays": 7}, "rail": {"shear_family": True}},
        {"track": {"bays": 10}, "rail": {"max_frequency_hz": 3000.0}},
        {
            "track": {"bays": 10},
            "rail": {"max_frequency_hz": 3000.0},
            "sleeper": {"model": "flexible"},
        },
    ],
    ids=["half-track", "short ring, shear family", "two rails", "flexible sleepers"],
)
@pytest.mark.parametrize("residual", [False, True], ids=["modes", "modes + R"])
def test_cyclic_solution_equals_the_direct_assembly(user, residual):
    # "direct": the kernel's equations assembled literally (rails, pads between T(-h_foot)
    # Phi(x_seat) and the seat shapes, sleepers, supports; with R the equivalent pads over the
    # seats, the head force through r(x) and R_hh) and solved whole; "cyclic" (the default):
    # the same equations split by the ring's bay-to-bay symmetry, the equivalent pads taken
    # per Bloch index.  Equal to round-off: 1e-10 of the largest value (measured 1e-13 to
    # 1e-12), where a wrong phase or sign of the pads' Bloch sum is O(1)
    case = resolve_case(
        {**user, "rail": {**user.get("rail", {}), "residual_flexibility": residual}}
    )
    length = case["track"]["bays"] * case["track"]["bay_length_m"]
    f = [1.0, 75.0, 480.0, 1070.0, 2500.0]
    exc, resp = [0.3, 0.0, 0.41 * length], [0.3, 0.9, 0.0, 0.17, 0.6 * length]
    direct = receptance_matrix(case, f, exc, resp, method="direct")
    cyclic = receptance_matrix(case, f, exc, resp, method="cyclic")
    scale = np.abs(direct).max(axis=(1, 2), keepdims=True)
    assert np.abs(cyclic - direct).max() < 1e-10 * scale.min()
    assert np.all(np.isfinite(direct))


def test_two_rails_load_on_either_rail_by_mirror_symmetry():
    case = resolve_case({"preset": "paper"})
    f = [1.0, 80.0, 600.0]
    left = track_receptance(case, f, 18.3, [18.9], rail=0)
    right = track_receptance(case, f, 18.3, [18.9], rail=1)
    assert left["rails"] == 2 and left["n_rail_modes"] == 303
    np.testing.assert_allclose(
        left["point_receptance_m_per_n"], right["point_receptance_m_per_n"], rtol=1e-8
    )
    # The preset's rigid sleeper has a roll inertia of 166 kg m^2 = M e^2 (294 kg at the seats'
    # e = 0.75 m: 165.4) and its ballast at the seats, so under a load on one rail its two seats
    # move almost independently and the one-rail receptance is the half-track's: measured
    # within 0.3 % at 1, 80 and 600 Hz (the rest: pad shear and the sleeper's longitudinal
    # motion, which the half-track holds fixed).  Held to 1 %.
    half = track_receptance(half_track_case(), f, 18.3)
    np.testing.assert_allclose(
        np.abs(left["point_receptance_m_per_n"]),
        np.abs(half["point_receptance_m_per_n"]),
        rtol=0.01,
    )


def test_write_receptance_files(tmp_path):
    paths = write_receptance(half_track_case(), tmp_path / "out", np.geomspace(50, 2000, 60))
    assert paths["csv"].name == "receptance.csv" and paths["png"].name == "receptance.png"
    assert paths["png"].stat().st_size > 10_000
    header = paths["csv"].read_text().splitlines()[0].split(",")
    assert header[:3] == [
        "frequency_hz",
        "over_sleeper_magnitude_m_per_n",
        "over_sleeper_phase_deg",
    ]
    data = np.loadtxt(paths["csv"], delimiter=",", skiprows=1)
    assert data.shape == (60, len(header)) and len(header) == 9
    assert np.all(data[:, 1::2] > 0) and np.all(np.abs(data[:, 2::2]) <= 180)
    assert paths["pinned_pinned_hz"] == pytest.approx(PINNED_PINNED_FREE_HZ, abs=0.05)


def test_receptance_command(tmp_path, capsys):
    from railcyc.cli import main

    case = tmp_path / "paper.toml"
    case.write_text('preset = "paper"\n')
    assert main(["receptance", str(case), "--out", str(tmp_path)]) == 0
    assert "peaks" in capsys.readouterr().out
    assert (tmp_path / "receptance.csv").exists() and (tmp_path / "receptance.png").exists()


# ---------------------------------------------------------------------------------------------
# The standard preset (its modes below the cut-offs, with R) against Heckl
# ---------------------------------------------------------------------------------------------
def test_the_standard_receptance_agrees_with_heckl(heckl):
    standard = point_and_transfer_over_and_between_sleepers(
        resolve_case({"preset": "standard", "track": {"rails": 1}}), F_ALL
    )
    for key in ("over_sleeper", "mid_span"):
        # the bars: median within 0.02 decades over 50 Hz - 1.6 kHz (measured 0.0017 over a
        # sleeper, 0.0014 at mid-span; the modes-only preset before R: 0.0015, 0.0017) ...
        median, _, _ = log_errors(standard, heckl, key, lo=50.0, hi=1600.0)
        assert median < 0.02, (key, median)
        # ... and every third-octave band's mean magnitude within 0.05 decades (the sharp
        # over-sleeper dip near 1.11 kHz is judged by its band: viscous modal damping and the
        # hysteretic loss factor of the reference differ there by construction).  Measured worst
        # bands 0.016 (891 Hz, over a sleeper) and 0.011 (708 Hz, mid-span); the paper's 101
        # modes alone miss by 0.23 and 0.10 decades, so the test tells the two apart. This bar
        # sets the preset's vertical cut-off: at 1.7 kHz the worst band is 0.045, at 1.15 kHz
        # 0.87 (docs/residual-flexibility.md, "The accuracy bars")
        for lo, hi in nominal_third_octave_bands():
            sel = (F_ALL >= lo) & (F_ALL < hi)
            ratio = np.abs(standard[key][sel]).mean() / np.abs(heckl[key][sel]).mean()
            assert abs(math.log10(ratio)) < 0.05, (key, lo, hi, ratio)
