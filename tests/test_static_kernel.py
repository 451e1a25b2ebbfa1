"""The kernel's static start (Newton on the assembled tangent, factorised by faer) against an
independent finite-difference Newton (tests/oracle_static.py), its tangent against finite
differences of the right-hand side, and singular static problems as bad input."""

import numpy as np
import pytest

from oracle_static import finite_difference_static_equilibrium
from railcyc.case import resolve_case
from railcyc.cli import main
from railcyc.errors import CaseError
from railcyc.model import build_model
from railcyc.run.simulate import _kernel, check_rails_held, static_equilibrium

# Smaller rails than the paper's (the oracle costs n_dof right-hand sides per Newton step); the
# track, sleepers, pads, ballast, vehicle and contact are the presets'. Without R: the kernel's
# static tangent is that of the modes alone (docs/residual-flexibility.md, "What is open"), so
# with R it is not the right-hand side's derivative; tests/test_residual_kernel.py checks the
# static start with R against its own references.
SMALL_RAIL = {
    "modes_vertical": 40,
    "modes_lateral": 40,
    "modes_torsion": 40,
    "residual_flexibility": False,
}

CASES = {
    "wheelset": {},
    "wheelset, yawed and tractive (FASTSIM forces in the static state)": {
        "vehicle": {"yaw_angle_rad": 0.004, "traction_creepage": 0.002}
    },
    "wheel, one rail": {"track": {"rails": 1}, "vehicle": {"model": "wheel"}},
    "quarter car": {"vehicle": {"model": "quarter_car"}},
    "bogie": {"vehicle": {"model": "bogie"}},
    "hanging sleeper, reaches the ballast": {
        "ballast": {"gap": [{"sleeper": 30, "gap_m": 2e-4}]},
        "run": {"start_position_m": 30.5 * 0.6},
    },
    "hanging sleeper, hangs free": {
        "ballast": {"gap": [{"sleeper": 30, "gap_m": 5e-3}]},
        "run": {"start_position_m": 30.5 * 0.6},
    },
}
# A short track: fewer seat motions than rail modes, so the kernel solves each Newton step
# through the rail points (the 60-bay cases above take the dense route, which is cheaper there).
CASES["short track, through the rail points"] = {"track": {"bays": 12}}
CASES["short track, flexible sleepers, yawed and tractive, through the rail points"] = {
    "track": {"bays": 12},
    "sleeper": {"model": "flexible"},
    "vehicle": {"yaw_angle_rad": 0.004, "traction_creepage": 0.002},
}
for _d in "abcdef":
    CASES[f"flexible sleepers, ballast type {_d}"] = {
        "sleeper": {"model": "flexible"},
        "ballast": {"distribution": _d},
    }


def _model(user: dict):
    user = {k: dict(v) for k, v in user.items()}
    user.setdefault("rail", {}).update(SMALL_RAIL)
    return build_model(resolve_case(user))


@pytest.mark.parametrize("name", sorted(CASES))
def test_kernel_static_start_equals_the_finite_difference_newton(name):
    model = _model(CASES[name])
    d, _ = static_equilibrium(model)
    oracle = finite_difference_static_equilibrium(model)
    # both Newtons stop within 1e-10 of the starting residual (quadratic convergence puts the
    # last iterate far closer); the required agreement is 1e-9 of the solution's max norm
    assert np.abs(d - oracle).max() <= 1e-9 * np.abs(oracle).max()
    if "hanging" in name:
        # the state the test meant: with the wide gap the sleeper's supports stay open, with the
        # narrow one some close
        o = model.rails * model.n_rail_modes + sum(s.n_q for s in model.sleepers[:30])
        s = model.sleepers[30]
        compression = s.supports.compression_shapes.reshape(-1, s.n_q) @ d[o : o + s.n_q]
        closed = compression > s.supports.gap_m
        assert not closed.any() if "hangs free" in name else closed.any()


def _central_jacobian(core, d, eps):
    """Central differences from the kernel's one-sided static Jacobian (error O(eps^2))."""
    return 0.5 * (core.static_jacobian(d, eps) + core.static_jacobian(d, -eps))


@pytest.mark.parametrize(
    "name",
    [
        "wheelset",
        "wheelset, yawed and tractive (FASTSIM forces in the static state)",
        "flexible sleepers, ballast type c",
        "wheel, one rail",
    ],
)
def test_tangent_equals_finite_differences_of_the_right_hand_side(name):
    model = _model(CASES[name])
    d, _ = static_equilibrium(model)
    core = _kernel(
        model, static_force=model.vehicle.static_force(model.gravity_m_per_s2), quasi_static=True
    )
    tangent = core.static_tangent(d)
    fd = _central_jacobian(core, d, 1e-9)
    scale = np.abs(fd).max(axis=1, keepdims=True)
    # central differences of step 1e-9 m: truncation ~ (1e-9 / 1e-4 m of Hertz approach)^2 and
    # round-off ~ 1e-16 |a| / 1e-9 leave ~1e-8 of each row's largest entry (FASTSIM's own
    # differences in the kernel about as much); a missing coupling term (pad, support, Hertz,
    # creep) is 1e-3 of its row or more
    assert np.all(np.abs(tangent - fd) <= 1e-7 * scale)


# 60 bays take the dense route, 12 the step through the rail points (which hands a singular
# problem to the dense route to name its free coordinate)
ROUTES = pytest.mark.parametrize("track", [{}, {"bays": 12}], ids=["dense", "points"])


@ROUTES
def test_a_free_vehicle_coordinate_is_bad_input_naming_its_key(track):
    model = _model({"track": track, "vehicle": {"primary_lateral_stiffness_n_per_m": 0.0}})
    with pytest.raises(CaseError, match=r"vehicle\.primary_lateral_stiffness_n_per_m = 0\.0"):
        static_equilibrium(model)


@ROUTES
def test_zero_pads_are_bad_input_naming_the_pad_stiffness(track):
    model = _model({"track": track, "pad": {"stiffness": [0.0] * 6}})
    with pytest.raises(CaseError, match=r"pad\.stiffness = \[0\.0, "):
        static_equilibrium(model)


def test_singular_static_problem_exits_with_bad_input(tmp_path, capsys):
    case = tmp_path / "free.toml"
    case.write_text(
        "[vehicle]\nprimary_lateral_stiffness_n_per_m = 0.0\n"
        "[run]\nduration_s = 1e-4\n"
        "[rail]\nmodes_vertical = 20\nmodes_lateral = 20\nmodes_torsion = 20\n"
    )
    assert main(["run", str(case), "--out", str(tmp_path / "out")]) == 2
    assert "primary_lateral_stiffness_n_per_m" in capsys.readouterr().err


@pytest.mark.parametrize(
    "user",
    [
        {"contact": {"tangential": "none"}},
        {"contact": {"tangential": "none"}, "sleeper": {"model": "flexible"}},
    ],
    ids=["rigid sleepers", "flexible sleepers"],
)
def test_frequency_domain_track_equals_the_kernel_tangent_at_the_static_state(user):
    """``receptance.assemble_linear_track`` (pads, supports, sleepers, both rails, built in
    numpy) against the kernel's tangent assembled from the compiled model at the static state,
    once the wheels' Hertz springs (computed here from the static loads) are taken out."""
    from railcyc.studies.receptance import assemble_linear_track

    model = _model(user)
    d, static_force = static_equilibrium(model)
    core = _kernel(model, static_force=static_force)
    loads = core.contact(0.0, np.concatenate([d, np.zeros_like(d)])).normal_force_n
    tangent = core.static_tangent(d)
    track = assemble_linear_track(model)
    k_track = track["stiffness"]
    n_t = k_track.shape[0]
    assert model.rails == 2 and n_t == tangent.shape[0] - model.vehicle.n
    # every support is compressed at the static state, as the linear track assumes
    o = model.rails * model.n_rail_modes
    for s in model.sleepers:
        sup = s.supports
        c = sup.compression_shapes.reshape(-1, s.n_q) @ d[o : o + s.n_q]
        assert np.all((c > sup.gap_m) | ~np.asarray(sup.unilateral, dtype=bool))
        o += s.n_q
    # the Hertz springs: -k_w phi_w phi_w^T on each wheel's rail, phi_w = w_z shapes there
    hertz = np.zeros_like(k_track)
    k_h = model.contact["hertz_constant_n_per_m1_5"]
    n_r = model.n_rail_modes
    v = model.vehicle
    for w in range(v.n_wheels):
        x = model.start_position_m + v.wheel_offset_x_m[w]
        phi = model.basis.shapes([x])[0][0, :, 1]
        rail = int(v.wheel_rail[w])
        k_w = 1.5 * k_h ** (2.0 / 3.0) * loads[w] ** (1.0 / 3.0)
        r = slice(rail * n_r, (rail + 1) * n_r)
        hertz[r, r] += k_w * np.outer(phi, phi)
    difference = tangent[:n_t, :n_t] + k_track + hertz
    # two assemblies of the same sums in different orders: round-off of the largest entry
    assert np.abs(difference).max() <= 1e-11 * np.abs(k_track).max()


@pytest.mark.parametrize("component, direction", [(1, "lateral"), (2, "vertical"), (3, "torsion")])
def test_a_pad_that_leaves_a_rail_direction_free_is_refused_before_the_static_solve(
    component, direction
):
    # a zero pad stiffness in the component that holds the rail's rigid ring mode: refused by
    # the structural check at once, with the message the kernel's solve gives after factorising
    # (the kernel finds the roll case too: with the lateral pad alone the rail rolls about its
    # foot)
    stiffness = [40e6, 40e6, 300e6, 225e3, 225e3, 150e3]
    stiffness[component] = 0.0
    model = _model({"track": {"bays": 12}, "pad": {"stiffness": stiffness}})
    with pytest.raises(CaseError, match=rf"pad\.stiffness = .*rail 0's {direction} mode n = 0"):
        check_rails_held(model)
    with pytest.raises(CaseError, match=r"pad\.stiffness = .*the static problem is singular"):
        static_equilibrium(model)
    held = _model({"track": {"bays": 12}})
    check_rails_held(held)  # the default pads hold every direction
