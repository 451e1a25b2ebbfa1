"""The residual flexibility R of the truncated rail modes (railcyc.model.residual,
docs/residual-flexibility.md) against independent references: the static Timoshenko and St Venant
equations of the ring with their jump conditions, the supported track's finite-element solution
(the rail modes + R in series with the pads and sleepers must reproduce it), and the band its
table keeps."""

import math

import numpy as np
import pytest
import scipy.linalg

from railcyc.case import resolve_case
from railcyc.model import build_model
from railcyc.model.modal import rail_modal_basis
from railcyc.model.rail import RailSection
from railcyc.model.residual import (
    DIRECTION_COMPONENTS,
    residual_flexibility,
    residual_table,
    retained_static_flexibility,
    ring_static_flexibility,
    section_matrix,
)
from railcyc.studies.references import fe_head_response

BAY_M = 0.6
RAIL = RailSection()  # UIC60, docs/paper-case.md


# ---------------------------------------------------------------------------------------------
# G: the closed form solves the ring's static equations
# ---------------------------------------------------------------------------------------------
def _derivatives(f, d, h):
    """First and second derivatives of f at d by five-point differences (step h), exact for
    polynomials up to degree 5: G is a quartic in d between the loads, so only round-off is
    left."""
    f2, f1, f0, fm1, fm2 = f(d + 2 * h), f(d + h), f(d), f(d - h), f(d - 2 * h)
    first = (-f2 + 8.0 * f1 - 8.0 * fm1 + fm2) / (12.0 * h)
    second = (-f2 + 16.0 * f1 - 30.0 * f0 + 16.0 * fm1 - fm2) / (12.0 * h * h)
    return first, second


@pytest.mark.parametrize("direction", ["vertical", "lateral"])
def test_the_closed_form_solves_the_static_timoshenko_equations_of_the_ring(direction):
    # Independent of the Fourier sums: G's columns must satisfy, between the load points, the
    # static Timoshenko equations with the inertia relief of the rigid translation (a uniform
    # load -1/L per unit force), -kAG (W' - Psi)' = p and EI Psi'' + kAG (W' - Psi) = -mu,
    # jump by the unit load at d = 0, and be mass-orthogonal to the rigid translation.
    length = 7.2
    c = RAIL.bending_constants(direction)
    ei, kag = c["bending_stiffness_n_m2"], c["shear_stiffness_n"]
    w, rot = DIRECTION_COMPONENTS[direction]
    sign = -1.0 if direction == "vertical" else 1.0  # psi = sign Psi (docs/model.md 2)

    def column(load):  # (W, Psi) at d per unit force (load "p") or unit Psi-moment ("mu")
        def f(d):
            g = ring_static_flexibility(RAIL, length, d, [direction])
            j = w if load == "p" else rot
            s = 1.0 if load == "p" else sign
            return np.stack([g[..., w, j] * s, sign * g[..., rot, j] * s], axis=-1)

        return f

    d = np.linspace(0.05, length - 0.05, 37)
    h = 1e-2  # the round-off of the differences, ~ 1e-16 G / h^2, is below 1e-10 of each term
    for load, p_relief in (("p", -1.0 / length), ("mu", 0.0)):
        f = column(load)
        (dw, dpsi), (ddw, ddpsi) = (np.moveaxis(x, -1, 0) for x in _derivatives(f, d, h))
        psi = f(d)[..., 1]
        shear = kag * (dw - psi)
        # -kAG (W'' - Psi') = p between the loads: the relief only
        np.testing.assert_allclose(-kag * (ddw - dpsi), p_relief, atol=1e-6 * abs(1.0 / length))
        # EI Psi'' + kAG (W' - Psi) = 0 between the loads (no distributed moment)
        scale = np.abs(shear).max() + 1e-30
        np.testing.assert_allclose(ei * ddpsi + shear, 0.0, atol=1e-6 * max(scale, 1.0 / length))

        # jumps across the load at d = 0 (from d = L- to d = 0+): shear force by -1 under the
        # unit force, EI Psi' by -1 under the unit moment
        def one_sided(x0, step, f=f):  # second-order one-sided derivative, stepping by step
            f0, f1, f2 = (f(np.array([x0 + i * step]))[0] for i in range(3))
            return (-3.0 * f0 + 4.0 * f1 - f2) / (2.0 * step)

        hj, eps = 1e-3, 1e-9
        dw0, dpsi0 = one_sided(eps, hj)
        dw1, dpsi1 = one_sided(length - eps, -hj)
        psi0, psi1 = f(np.array([eps]))[0, 1], f(np.array([length - eps]))[0, 1]
        shear_jump = kag * ((dw0 - psi0) - (dw1 - psi1))
        moment_jump = ei * (dpsi0 - dpsi1)
        expect = (-1.0, 0.0) if load == "p" else (0.0, -1.0)
        # one-sided differences of second order: their error ~ h^2 G''' kAG, below 1e-4
        assert abs(shear_jump - expect[0]) < 1e-4, (load, shear_jump)
        assert abs(moment_jump - expect[1]) < 1e-4, (load, moment_jump)
        # mass-orthogonal to the rigid translation: the mean of W over the ring is zero
        x = np.linspace(0.0, length, 4001)
        mean_w = np.trapezoid(f(x)[..., 0], x) / length
        # the trapezoid rule's error on a quartic with a kink at the ends: ~ h^2 of max|W|
        assert abs(mean_w) < 1e-6 * np.abs(f(x)[..., 0]).max()


def test_the_closed_form_solves_st_venant_torsion_of_the_ring():
    # GJ psi'' = 1/L between the loads (the relief of the rigid rotation), GJ psi' jumps by -1,
    # zero mean
    length = 7.2
    gj = RAIL.shear_modulus * RAIL.torsion_constant_m4

    def f(d):
        return ring_static_flexibility(RAIL, length, d, ["torsion"])[..., 2, 2]

    d = np.linspace(0.05, length - 0.05, 37)
    _, dd = _derivatives(f, d, 1e-2)
    np.testing.assert_allclose(gj * dd, 1.0 / length, rtol=1e-6)
    h, eps = 1e-4, 1e-9
    jump = gj * ((f(eps + h) - f(eps)) - (f(length - eps) - f(length - eps - h)))[0] / h
    assert abs(jump + 1.0) < 1e-3, jump  # one-sided differences on a quadratic: O(h / L)
    x = np.linspace(0.0, length, 4001)
    # the trapezoid rule's own error on a quadratic, L h^2 f'' / 12, is 6e-8 of max|f| L
    assert abs(np.trapezoid(f(x), x)) < 1e-6 * np.abs(f(x)).max() * length


def test_the_slope_is_the_derivative_of_the_flexibility():
    # the slope's closed form (derivatives of the Bernoulli polynomials) against differences
    basis = rail_modal_basis(RAIL, 12.0)
    d = np.linspace(0.01, 2.0, 15)
    h = 1e-5
    numeric = residual_flexibility(RAIL, basis, d + h) - residual_flexibility(RAIL, basis, d - h)
    numeric /= 2.0 * h
    exact = residual_flexibility(RAIL, basis, d, slope=True)
    scale = np.abs(exact).max(axis=0) + 1e-30
    # central differences of step 1e-5 m: truncation ~ h^2 R''' / 6, round-off ~ 1e-16 R / h;
    # both below 1e-6 of each entry's scale
    assert (np.abs(numeric - exact).max(axis=0) / scale).max() < 1e-6


def test_reciprocity_r_of_minus_d_is_the_transpose():
    basis = rail_modal_basis(RAIL, 12.0)
    d = np.array([0.13, 0.6, 1.7])
    r_plus, r_minus = residual_flexibility(RAIL, basis, d), residual_flexibility(RAIL, basis, -d)
    np.testing.assert_allclose(
        r_minus, np.swapaxes(r_plus, -1, -2), atol=1e-12 * np.abs(r_plus).max()
    )


def test_more_retained_modes_take_their_own_part_out_of_r():
    # R(few) - R(many) = the modes between the two cut-offs (the closed form cancels): a check
    # that the retained sum is the basis's own, mode for mode; and R falls as modes are added
    length = 12.0
    d = np.array([0.0, 0.3, 0.9])
    few = rail_modal_basis(RailSection(max_frequency_hz=2000.0), length)
    many = rail_modal_basis(RailSection(max_frequency_hz=8000.0), length)
    r_few = residual_flexibility(RAIL, few, d)
    r_many = residual_flexibility(RAIL, many, d)
    between = retained_static_flexibility(many, d) - retained_static_flexibility(few, d)
    np.testing.assert_allclose(r_few - r_many, between, atol=1e-12 * np.abs(between).max())
    for i in range(5):
        assert 0.0 < r_many[0, i, i] < r_few[0, i, i]


# ---------------------------------------------------------------------------------------------
# The supported track: the rail modes + R reproduce the finite-element track
# ---------------------------------------------------------------------------------------------
def static_head_response_with_r(case: dict, x_load_m: float, force: str, r_foot_foot, r_head_foot):
    """The static head response of rail 0 under a head force at ``x_load_m`` (the loads of
    ``fe_head_response``), the rail's compliance at the seats' foot points and at the head =
    its retained modes + R. ``r_foot_foot(d)``, ``r_head_foot(d)``: (n, 6, 6) R between two
    foot points and from a foot force to the head motion at distances d (None: no R).

    A mixed system in the modal coordinates q, the sleeper coordinates s and the pad forces on
    the rail g: Omega^2 q - A^T g = A_h^T f, K_s s + S^T g = 0,
    g + K_p (A q + R_pp g + R_pf f - S s) = 0 (R_pf: head force to foot motion)."""
    model = build_model(case)
    basis, rails, length = model.basis, model.rails, model.length_m
    n_r = basis.n_modes
    t_foot = section_matrix(-model.rail.foot_below_axis_m)
    t_head = section_matrix(model.rail.head_above_axis_m)
    seats = []
    for j, s in enumerate(model.sleepers):
        for seat in range(s.n_seats):
            seats.append((int(s.seat_rail[seat]), (j + 0.5) * BAY_M, j, seat))
    n_p = 6 * len(seats)
    sub_offset = np.r_[0, np.cumsum([s.n_q for s in model.sleepers])]
    n_s = int(sub_offset[-1])
    a = np.zeros((n_p, rails * n_r))
    sm = np.zeros((n_p, n_s))
    phi_seat, _ = basis.shapes([x for _, x, _, _ in seats])
    for p, (r, _, j, seat) in enumerate(seats):
        a[6 * p : 6 * p + 6, r * n_r : (r + 1) * n_r] = t_foot @ phi_seat[p].T
        sm[6 * p : 6 * p + 6, sub_offset[j] : sub_offset[j + 1]] = model.sleepers[j].seat_shapes[
            seat
        ]
    phi_h, _ = basis.shapes([x_load_m])
    a_h = np.zeros((6, rails * n_r))
    a_h[:, :n_r] = t_head @ phi_h[0].T
    f = np.zeros(6)
    row, value = (1, 1.0e4) if force == "lateral" else (2, -1.0e5)
    f[row] = value
    r_pp = np.zeros((n_p, n_p))
    r_pf = np.zeros((n_p, 6))
    r_hp = np.zeros((6, n_p))
    r_hh = np.zeros((6, 6))

    def wrap(d):
        return (d + 0.5 * length) % length - 0.5 * length

    if r_foot_foot is not None:
        for p, (rp, xp, _, _) in enumerate(seats):
            same = [q for q, (rq, *_) in enumerate(seats) if rq == rp]
            blocks = r_foot_foot(np.array([wrap(xp - seats[q][1]) for q in same]))
            for q, block in zip(same, blocks):
                r_pp[6 * p : 6 * p + 6, 6 * q : 6 * q + 6] = block
            if rp == 0:
                hp = r_head_foot(np.array([wrap(x_load_m - xp)]))[0]
                r_hp[:, 6 * p : 6 * p + 6] = hp
                r_pf[6 * p : 6 * p + 6] = hp.T  # reciprocity
        r_hh = r_head_foot.head_head(np.array([0.0]))[0]
    k_s = scipy.linalg.block_diag(*[s.linear_stiffness_matrix() for s in model.sleepers])
    k_p = scipy.linalg.block_diag(*[np.asarray(model.pad_stiffness)] * len(seats))
    omega2 = np.diag(np.tile(basis.omega_rad_s, rails) ** 2)
    n_q = rails * n_r
    m = np.zeros((n_q + n_s + n_p,) * 2)
    rhs = np.zeros(n_q + n_s + n_p)
    iq, i_s, i_p = slice(0, n_q), slice(n_q, n_q + n_s), slice(n_q + n_s, None)
    m[iq, iq], m[iq, i_p] = omega2, -a.T
    rhs[iq] = a_h.T @ f
    m[i_s, i_s], m[i_s, i_p] = k_s, sm.T
    m[i_p, iq], m[i_p, i_s] = k_p @ a, -k_p @ sm
    m[i_p, i_p] = np.eye(n_p) + k_p @ r_pp
    rhs[i_p] = -k_p @ r_pf @ f
    x = np.linalg.solve(m, rhs)
    q, g = x[iq], x[i_p]
    motion = a_h @ q + r_hp @ g + r_hh @ f
    roll = phi_h[0][:, 2] @ q[:n_r] + (r_hp @ g + r_hh @ f)[3]
    return {"lateral_m": motion[1], "vertical_m": motion[2], "roll_rad": roll}


class _Whole:
    """R untabulated and uncut, between foot and head points."""

    def __init__(self, rail, basis):
        self.rail, self.basis = rail, basis
        self.t_f = section_matrix(-rail.foot_below_axis_m)
        self.t_h = section_matrix(rail.head_above_axis_m)

    def foot_foot(self, d):
        return self.t_f @ residual_flexibility(self.rail, self.basis, d) @ self.t_f.T

    def __call__(self, d):  # head motion per foot force
        return self.t_h @ residual_flexibility(self.rail, self.basis, d) @ self.t_f.T

    def head_head(self, d):
        return self.t_h @ residual_flexibility(self.rail, self.basis, d) @ self.t_h.T


class _Tabled:
    def __init__(self, table):
        self.table = table

    def foot_foot(self, d):
        return self.table.evaluate("foot", "foot", d)

    def __call__(self, d):
        return self.table.evaluate("head", "foot", d)

    def head_head(self, d):
        return self.table.evaluate("head", "head", d)


STATIC_CASE = {"preset": "paper", "track": {"bays": 20}, "run": {"gravity_m_per_s2": 0.0}}
POSITIONS = {"over a sleeper": 10.5 * BAY_M, "mid-span": 10.0 * BAY_M}
LOADS = [
    (w, f, q)
    for w in POSITIONS
    for f, qs in (("lateral", ("lateral_m", "roll_rad")), ("vertical", ("vertical_m", "roll_rad")))
    for q in qs
]


@pytest.fixture(scope="module")
def paper_content_case():
    # the paper's content on a 20-bay ring (its 60-bay cut-offs: 35 modes per direction), as
    # in tests/test_standard_preset.py
    case = resolve_case(STATIC_CASE)
    case["rail"].update(modes_vertical=34, modes_lateral=34, modes_torsion=34)
    return case


@pytest.fixture(scope="module")
def fe_reference(paper_content_case):
    out = {}
    for where, force in {(w, f) for w, f, _ in LOADS}:
        out[(where, force)] = fe_head_response(paper_content_case, POSITIONS[where], force)
    return out


def _errors(case, fe, r_ff, r_hf):
    out = {}
    for where, force in {(w, f) for w, f, _ in LOADS}:
        res = static_head_response_with_r(case, POSITIONS[where], force, r_ff, r_hf)
        for w, f, q in LOADS:
            if (w, f) == (where, force):
                out[(w, f, q)] = res[q] / fe[(w, f)][q] - 1.0
    return out


def test_the_modes_plus_the_whole_r_are_the_exact_track(paper_content_case, fe_reference):
    # The retained modes + R are the exact static ring, so the supported track is the FE
    # track's (exact Timoshenko and St Venant elements between the seats) to round-off, in every
    # direction, with 35 modes per direction; the modes alone are off by up to 9.4 %.
    model = build_model(paper_content_case)
    whole = _Whole(model.rail, model.basis)
    with_r = _errors(paper_content_case, fe_reference, whole.foot_foot, whole)
    modes = _errors(paper_content_case, fe_reference, None, None)
    assert max(abs(e) for e in modes.values()) > 0.05, modes  # the check can see the modes
    # the two solutions are exact to the conditioning of two dense solves (1e-9 is 1e7 times
    # the round-off of the entries and 1e-7 of the modes' own error)
    assert max(abs(e) for e in with_r.values()) < 1e-9, with_r


def test_the_band_of_the_table_keeps_the_static_response_within_0p1_percent(
    paper_content_case, fe_reference
):
    # The table keeps R whole up to 2 bays and tapers it to zero at 3 bays (the kernel's band,
    # docs/residual-flexibility.md, "The band"). Measured on this ring, the largest of the eight
    # errors (paper's content; band + taper in bays): 1 + 1 -0.45 %, 1.5 + 1 -0.21 %,
    # 2 + 0 -0.23 %, 2 + 1 -0.083 %, 3 + 1 +0.042 %, 4 + 1 +0.043 % (the floor: R has zero mean
    # over the ring, and any cut leaves the mean of what it drops); the modes alone -9.4 %.
    # Held to 0.1 %, a fifth of the static bar (0.5 %); 1 + 1 is outside it.
    model = build_model(paper_content_case)
    errs = {}
    for band in (1, 2):
        table = residual_table(model.rail, model.basis, band * BAY_M, BAY_M)
        tabled = _Tabled(table)
        e = _errors(paper_content_case, fe_reference, tabled.foot_foot, tabled)
        errs[band] = max(abs(v) for v in e.values())
    assert errs[2] < 1e-3, errs
    assert errs[1] > 1e-3, errs


def test_the_table_interpolates_r_to_1e_6():
    # cubic Hermite on the 5 mm grid against R itself at points off the grid, inside the band
    # (the taper is 1 there): R is a quartic in d plus the retained modes' sines, whose
    # shortest wavelength (the 2.3 kHz mode, 0.3 m) spans 60 grid steps: the interpolation error
    # (h / lambda)^4 ~ 1e-7 of the entry
    basis = rail_modal_basis(RAIL, 36.0)
    table = residual_table(RAIL, basis, 2 * BAY_M, BAY_M)
    d = np.array([-1.1, -0.4037, -0.0021, 0.0013, 0.29, 0.7771, 1.19])
    whole = _Whole(RAIL, basis)
    for a, b, exact in (
        ("foot", "foot", whole.foot_foot(d)),
        ("head", "foot", whole(d)),
        ("head", "head", whole.head_head(d)),
    ):
        got = table.evaluate(a, b, d)
        scale = np.abs(exact).max()
        assert np.abs(got - exact).max() < 1e-6 * scale, (a, b)
    assert np.all(table.evaluate("foot", "foot", [3 * BAY_M + 0.01, -3 * BAY_M - 0.01]) == 0.0)


def test_a_band_beyond_half_the_ring_is_refused():
    basis = rail_modal_basis(RAIL, 3.0)
    with pytest.raises(ValueError, match="band_m \\+ taper_m = 1.8 m"):
        residual_table(RAIL, basis, 1.2, 0.6)


def test_both_families_sum_to_the_closed_form_at_the_foot_and_head():
    # mapped to the section points: a converged modal sum (both families, to 100 kHz) against
    # the closed form at the foot-head pair, each entry against its block's scale
    length = 6.0
    rail = RailSection(max_frequency_hz=1.0e5, shear_family=True)
    basis = rail_modal_basis(rail, length)
    d = np.array([0.0, 0.3, 1.2])
    t_f, t_h = section_matrix(-rail.foot_below_axis_m), section_matrix(rail.head_above_axis_m)
    exact = t_h @ ring_static_flexibility(rail, length, d) @ t_f.T
    modal = t_h @ retained_static_flexibility(basis, d) @ t_f.T
    scale = np.abs(exact).max(axis=0)
    rel = np.abs(modal - exact).max(axis=0) / np.where(scale > 0, scale, 1.0)
    # the 1/N tail (tests/test_ring_flexibility.py): 5e-3 at 100 kHz on the axis; held to 1e-2
    assert rel.max() < 1e-2, rel
    assert math.isfinite(rel.max())


# ---------------------------------------------------------------------------------------------
# The case key
# ---------------------------------------------------------------------------------------------
def test_the_key_is_false_in_the_paper_preset_true_in_the_standard_and_gives_the_kernel_r():
    from railcyc.errors import CaseError
    from railcyc.studies.receptance import track_receptance

    # the paper's model has no R; the standard preset is the paper's track with R
    # (docs/residual-flexibility.md, "The accuracy bars")
    assert resolve_case({"preset": "paper"})["rail"]["residual_flexibility"] is False
    assert resolve_case({"preset": "standard"})["rail"]["residual_flexibility"] is True
    small = {"preset": "paper", "track": {"bays": 10}}
    assert build_model(resolve_case(small)).kernel_spec().get("residual") is None
    case = resolve_case({**small, "rail": {"residual_flexibility": True}})
    spec = build_model(case).kernel_spec()["residual"]
    assert spec["pad_pairs"].shape[0] == 20 * 5  # 20 seats, each to the seats within 2 bays
    with pytest.raises(CaseError, match="rail.residual_flexibility"):
        resolve_case({"rail": {"residual_flexibility": 1}})
    # R reaches 3 bays either side of a load, within half the ring: a shorter ring is refused
    # naming the key before any work
    with pytest.raises(CaseError, match=r"track.bays = 6: expected more than 6 with rail.resid"):
        build_model(resolve_case({**small, "track": {"bays": 6}, "rail": case["rail"]}))
    # the receptance's cyclic split carries the equivalent pads per Bloch index: the same
    # receptance as the assembled system, to round-off (1e-10, as
    # tests/test_receptance.py's equality; measured 1e-13)
    cyclic, direct = (
        track_receptance(case, [100.0, 1070.0], 0.3, method=m)["point_receptance_m_per_n"]
        for m in ("cyclic", "direct")
    )
    assert np.abs(cyclic - direct).max() < 1e-10 * np.abs(direct).min()


# ---------------------------------------------------------------------------------------------
# The kernel's form: equivalent pads, no internal state
# ---------------------------------------------------------------------------------------------
def static_vertical_head_with_equivalent_pads(case: dict, x_load_m: float, pad_band_m: float):
    """The static vertical head displacement of rail 0 under 100 kN down at its head, in the
    kernel's form (docs/residual-flexibility.md, "The kernel's form"): the pads in series with R
    replaced by the equivalent pads K_eff over the seats (kept within ``pad_band_m``), the head
    force reaching the feet through the table's R and the head through its own R.

    Pad force on the sleeper F = K_eff (A q - S s + R_fh f); Omega^2 q = A_h^T f - A^T F;
    K_s s = S^T F; head motion A_h q + R_hh f - sum_k R_hf F_k."""
    from railcyc.model.residual import BAND_BAYS, TAPER_BAYS, equivalent_pads

    model = build_model(case)
    basis, rails, length = model.basis, model.rails, model.length_m
    n_r = basis.n_modes
    table = residual_table(model.rail, basis, BAND_BAYS * BAY_M, TAPER_BAYS * BAY_M)
    t_foot = section_matrix(-model.rail.foot_below_axis_m)
    t_head = section_matrix(model.rail.head_above_axis_m)
    seats = [
        (int(s.seat_rail[seat]), (j + 0.5) * BAY_M, j, seat)
        for j, s in enumerate(model.sleepers)
        for seat in range(s.n_seats)
    ]
    x_seat = np.array([x for _, x, _, _ in seats])
    rail_of = np.array([r for r, *_ in seats])
    pairs, k_eff, _ = equivalent_pads(
        table, x_seat, rail_of, model.pad_stiffness, model.pad_damping, length, pad_band_m
    )
    n_p = 6 * len(seats)
    k_big = np.zeros((n_p, n_p))
    for (a, b), block in zip(pairs, k_eff):
        k_big[6 * a : 6 * a + 6, 6 * b : 6 * b + 6] = block
    sub_offset = np.r_[0, np.cumsum([s.n_q for s in model.sleepers])]
    n_s = int(sub_offset[-1])
    a_mat = np.zeros((n_p, rails * n_r))
    s_mat = np.zeros((n_p, n_s))
    phi_seat, _ = basis.shapes(x_seat)
    for p, (r, _, j, seat) in enumerate(seats):
        a_mat[6 * p : 6 * p + 6, r * n_r : (r + 1) * n_r] = t_foot @ phi_seat[p].T
        cols = slice(sub_offset[j], sub_offset[j + 1])
        s_mat[6 * p : 6 * p + 6, cols] = model.sleepers[j].seat_shapes[seat]
    phi_h, _ = basis.shapes([x_load_m])
    a_h = np.zeros((6, rails * n_r))
    a_h[:, :n_r] = t_head @ phi_h[0].T
    f = np.array([0.0, 0.0, -1.0e5, 0.0, 0.0, 0.0])

    def wrap(d):
        return (d + 0.5 * length) % length - 0.5 * length

    r_fh = np.zeros((n_p, 6))
    for p in np.flatnonzero(rail_of == 0):
        r_fh[6 * p : 6 * p + 6] = table.evaluate("foot", "head", [wrap(x_seat[p] - x_load_m)])[0]
    r_hh = table.evaluate("head", "head", [0.0])[0]
    k_s = scipy.linalg.block_diag(*[s.linear_stiffness_matrix() for s in model.sleepers])
    n_q = rails * n_r
    b = np.hstack([a_mat, -s_mat])  # relative foot motion per (q, s)
    m = b.T @ k_big @ b
    m[:n_q, :n_q] += np.diag(np.tile(basis.omega_rad_s, rails) ** 2)
    m[n_q:, n_q:] += k_s
    rhs = np.r_[a_h.T @ f, np.zeros(n_s)] - b.T @ k_big @ r_fh @ f
    x = np.linalg.solve(m, rhs)
    pad = k_big @ (b @ x + r_fh @ f)
    motion = a_h @ x[:n_q] + r_hh @ f - r_fh.T @ pad  # R_hf(x_h - x_k) = R_fh(x_k - x_h)^T
    return motion[2]


def test_the_equivalent_pads_keep_the_static_response(paper_content_case, fe_reference):
    # The kernel's form, against the FE track: statically the equivalent pads are exact, so
    # with every block kept the vertical head displacement is the tabulated R's (its band and
    # taper). Measured, over a sleeper and at mid-span: every block -0.0035 %, -0.0186 %; the
    # blocks within 1 bay -0.050 %, -0.064 %; within 2 bays (the kernel's PAD_BAND_BAYS)
    # -0.0033 %, -0.0184 %. Held to 0.1 %, a fifth of the static bar (0.5 %).
    from railcyc.model.residual import PAD_BAND_BAYS

    for where in POSITIONS:
        fe = fe_reference[(where, "vertical")]["vertical_m"]
        whole = static_vertical_head_with_equivalent_pads(
            paper_content_case, POSITIONS[where], 100.0
        )
        banded = static_vertical_head_with_equivalent_pads(
            paper_content_case, POSITIONS[where], PAD_BAND_BAYS * BAY_M
        )
        assert abs(whole / fe - 1.0) < 1e-3, (where, whole / fe - 1.0)
        assert abs(banded / fe - 1.0) < 1e-3, (where, banded / fe - 1.0)


def test_the_kernel_tables_are_r_over_both_signs_of_the_distance():
    # kernel_residual_spec's foot-per-head and head-per-head rows against the table read at
    # the same distances (both signs through R_ab(-d) = R_ba(d)^T), and their slopes against
    # differences of the rows (cubic Hermite needs both)
    from railcyc.model.residual import kernel_residual_spec

    basis = rail_modal_basis(RAIL, 12.0)
    x = (np.arange(20) + 0.5) * BAY_M
    pads = np.diag([4.0e7, 4.0e7, 3.0e8, 2.25e5, 2.25e5, 1.5e5])
    spec = kernel_residual_spec(RAIL, basis, BAY_M, x, np.zeros(20, int), pads, 0.1 * pads)
    d = spec["distance_m"]
    assert d[0] == -d[-1] and np.allclose(np.diff(d), d[1] - d[0])
    table = residual_table(RAIL, basis, 2 * BAY_M, BAY_M)
    np.testing.assert_allclose(
        spec["foot_per_head"], table.evaluate("foot", "head", d)[:, :, 2], rtol=0, atol=1e-20
    )
    np.testing.assert_allclose(
        spec["head_per_head"], table.evaluate("head", "head", d)[:, 2, 2], rtol=0, atol=1e-20
    )
    h = d[1] - d[0]
    for rows, slopes in (
        ("foot_per_head", "foot_per_head_slope"),
        ("head_per_head", "head_per_head_slope"),
    ):
        v, s = spec[rows], spec[slopes]
        numeric = (v[2:] - v[:-2]) / (2 * h)
        mid = 0.5 * (s[2:] + s[:-2])
        # central differences on the 5 mm grid and the mean of the neighbours' slopes, both
        # second order in h, away from the kink at d = 0 (the shear deflection's |d|): largest
        # next to it, where R curves most, measured 2.9e-3 (foot) and 8e-4 (head) of the
        # largest slope; a slope of the wrong sign or side would be off by 1
        away = np.abs(d[1:-1]) > 2 * h
        scale = np.abs(s).max()
        assert np.abs(numeric - s[1:-1])[away].max() < 1e-2 * scale, rows
        assert np.abs(mid - s[1:-1])[away].max() < 1e-2 * scale, rows
    # every block pairs seats of one rail at most PAD_BAND_BAYS apart, both ways
    pairs = {tuple(p) for p in spec["pad_pairs"]}
    assert (0, 2) in pairs and (2, 0) in pairs and (0, 3) not in pairs and (0, 18) in pairs


# ---------------------------------------------------------------------------------------------
# The standard preset's static bar (docs/residual-flexibility.md, "The accuracy bars")
# ---------------------------------------------------------------------------------------------
@pytest.fixture(scope="module")
def standard_static():
    # the standard preset (its cut-offs: 99 modes per rail on this 20-bay ring) with R's table
    # (band and taper of the kernel), the loads and positions above
    from railcyc.model.residual import BAND_BAYS, TAPER_BAYS

    case = resolve_case(
        {"preset": "standard", **{k: v for k, v in STATIC_CASE.items() if k != "preset"}}
    )
    model = build_model(case)
    tabled = _Tabled(residual_table(model.rail, model.basis, BAND_BAYS * BAY_M, TAPER_BAYS * BAY_M))
    out = {}
    for where, force in {(w, f) for w, f, _ in LOADS}:
        fe = fe_head_response(case, POSITIONS[where], force)
        with_r = static_head_response_with_r(
            case, POSITIONS[where], force, tabled.foot_foot, tabled
        )
        modes = static_head_response_with_r(case, POSITIONS[where], force, None, None)
        out[(where, force)] = (fe, with_r, modes)
    return case, out


@pytest.mark.parametrize("where, force, quantity", LOADS)
def test_the_standard_static_head_response_is_within_half_a_percent_of_the_fe_track(
    standard_static, where, force, quantity
):
    # The 3D static bar: head displacement and roll under 10 kN lateral and 100 kN
    # vertical at the head, over a sleeper and at mid-span, within 0.5 % of the FE track, for
    # the model's static flexibility: the modes + R (tabulated, banded as in the kernel) at
    # every seat and at the load. Measured: within 0.17 % (the roll under the lateral load over
    # a sleeper the largest); the modes alone miss by 0.7-17 % (the roll under the lateral load
    # at mid-span the largest), so the bar can tell.
    _, out = standard_static
    fe, with_r, modes = out[(where, force)]
    error = with_r[quantity] / fe[quantity] - 1.0
    assert abs(error) < 5e-3, (where, force, quantity, error)
    assert abs(modes[quantity] / fe[quantity] - 1.0) > 2.0 * abs(error)


def test_what_a_run_takes_of_the_static_bar(standard_static):
    # A run applies R to the normal contact force only (docs/residual-flexibility.md,
    # "What the kernel approximates"). The vertical head displacement in the kernel's form
    # (equivalent pads, the head force through R) meets the bar (measured -0.009 % over a
    # sleeper and at mid-span); a lateral head force, which in a run is a creep force, reaches
    # the rail through the modes alone while the pads see R: its head displacement misses the
    # FE track by 3.6-7.1 % and the roll by 7.0-15.3 % (measured), outside the bar, as the page
    # says.
    from railcyc.model.residual import PAD_BAND_BAYS
    from railcyc.studies.convergence import modal_head_responses

    case, out = standard_static
    for where in POSITIONS:
        fe = out[(where, "vertical")][0]["vertical_m"]
        kernel = static_vertical_head_with_equivalent_pads(
            case, POSITIONS[where], PAD_BAND_BAYS * BAY_M
        )
        assert abs(kernel / fe - 1.0) < 1e-3, (where, kernel / fe - 1.0)
    (lateral,) = modal_head_responses(case, [(POSITIONS["mid-span"], "lateral")])
    fe = out[("mid-span", "lateral")][0]
    assert lateral["roll_rad"] / fe["roll_rad"] - 1.0 < -0.05
    assert lateral["lateral_m"] / fe["lateral_m"] - 1.0 < -0.02
