"""The kernel's checked boundary: every array of the spec is checked against the model's counts
(modes, coordinates, seats, supports, wheels) before anything is built, and a kernel object
cannot be changed after it is built (a run resumes through a new one)."""

import copy
import re

import numpy as np
import pytest

from railcyc import _core
from railcyc.case import resolve_case
from railcyc.model import build_model
from railcyc.run.simulate import Simulation

# A small two-rail ring with a moment probe on a flexible sleeper, a ballast probe and a pad
# probe, so that every kind of spec field is present.
# Without R: the standard preset's R needs more than 6 bays and refuses the moment probe (its
# own spec fields are checked by tests/test_residual_kernel.py).
CASE = {
    "track": {"rails": 2, "bays": 6},
    "rail": {"max_frequency_hz": 1500.0, "residual_flexibility": False},
    "sleeper": {"model": "flexible"},
    "output": {"sleeper_moment": [[1, 0.0]], "ballast_force": [2], "pad_force": [3]},
}


@pytest.fixture(scope="module")
def model():
    return build_model(resolve_case(CASE))


@pytest.fixture()
def spec(model):
    return copy.deepcopy(model.kernel_spec())


def _counts(model):
    s = model.sleepers[0]
    n_dof = model.rails * model.n_rail_modes + sum(x.n_q for x in model.sleepers) + model.vehicle.n
    return {
        "n_modes": model.n_rail_modes,
        "n_q": s.n_q,
        "n_seats": s.n_seats,
        "n_supports": len(s.supports.stiffness_n_per_m),
        "n_v": model.vehicle.n,
        "n_wheels": model.vehicle.n_wheels,
        "n_dof": n_dof,
    }


def _field(spec, path):
    """The container and key of a dotted spec path such as ``substructures.0.seat_shapes``."""
    *head, last = path.split(".")
    node = spec
    for key in head:
        node = node[int(key)] if isinstance(node, list) else node[key]
    return node, last


def _grow(a, axis):
    """``a`` with one more entry along ``axis`` (a copy of the last)."""
    a = np.asarray(a)
    if a.shape[axis] == 0:
        pad = np.zeros(a.shape[:axis] + (1,) + a.shape[axis + 1 :], dtype=a.dtype)
    else:
        pad = np.take(a, [-1], axis=axis)
    return np.ascontiguousarray(np.concatenate([a, pad], axis=axis))


# (spec path, name in the message, expected shape from the counts, axis to break): one per kind of
# field - rail mode vectors and tables, substructure coordinate vectors and matrices, seat and
# support arrays, seat indices, 3-d shape tables, vehicle matrices, wheel arrays, the 6x6 pad,
# profile samples are free in length, probes, the state.
FIELDS = [
    ("rails.cos_coef", "rails.cos_coef", lambda c: (c["n_modes"], 5), 1),
    ("rails.sin_coef", "rails.sin_coef", lambda c: (c["n_modes"], 5), 0),
    ("rails.omega_rad_s", "rails.omega_rad_s", lambda c: (c["n_modes"],), 0),
    ("rails.damping_ratio", "rails.damping_ratio", lambda c: (c["n_modes"],), 0),
    ("rails.gravity_force", "rails.gravity_force", lambda c: (c["n_modes"],), 0),
    (
        "substructures.2.damping_matrix",
        "substructures[2].damping_matrix",
        lambda c: (c["n_q"], c["n_q"]),
        1,
    ),
    ("substructures.0.gravity_force", "substructures[0].gravity_force", lambda c: (c["n_q"],), 0),
    ("substructures.0.seat_rail", "substructures[0].seat_rail", lambda c: (c["n_seats"],), 0),
    (
        "substructures.1.seat_shapes",
        "substructures[1].seat_shapes",
        lambda c: (c["n_seats"], 6, c["n_q"]),
        2,
    ),
    (
        "substructures.0.support_compression",
        "substructures[0].support_compression",
        lambda c: (c["n_supports"], c["n_q"]),
        1,
    ),
    (
        "substructures.0.support_gap_m",
        "substructures[0].support_gap_m",
        lambda c: (c["n_supports"],),
        0,
    ),
    ("pad.stiffness", "pad.stiffness", lambda c: (6, 6), 0),
    ("vehicle.mass", "vehicle.mass", lambda c: (c["n_v"], c["n_v"]), 1),
    ("vehicle.stiffness", "vehicle.stiffness", lambda c: (c["n_v"], c["n_v"]), 0),
    ("vehicle.wheel_offset_x_m", "vehicle.wheel_offset_x_m", lambda c: (c["n_wheels"],), 0),
    (
        "vehicle.wheel_attachment",
        "vehicle.wheel_attachment",
        lambda c: (c["n_wheels"], 6, c["n_v"]),
        1,
    ),
    ("probes.0.shape", "probes[0].shape", lambda c: (c["n_q"],), 0),
    ("probes.1.bed_rate", "probes[1].bed_rate", lambda c: (c["n_q"],), 0),
    ("state", "state", lambda c: (2 * c["n_dof"],), 0),
]


@pytest.mark.parametrize("path, name, expected, axis", FIELDS, ids=[f[0] for f in FIELDS])
def test_a_wrong_shape_is_refused_naming_the_field_and_both_shapes(
    model, spec, path, name, expected, axis
):
    node, key = _field(spec, path)
    shape = expected(_counts(model))
    assert np.shape(node[key]) == shape  # the spec is what the counts say
    node[key] = _grow(node[key], axis)
    got = np.shape(node[key])

    def text(dims):
        return "(" + ", ".join(map(str, dims)) + ("," if len(dims) == 1 else "") + ")"

    message = f"{name} has shape {text(got)}, expected {text(shape)}"
    with pytest.raises(ValueError, match=re.escape(message)):
        _core.Simulation(spec)


def test_probe_indices_are_checked(model, spec):
    spec["probes"][2]["seat"] = 2 * len(model.sleepers)
    with pytest.raises(ValueError, match=r"probes\[2\]\.seat = 12: expected a seat index below 12"):
        _core.Simulation(spec)
    spec = copy.deepcopy(model.kernel_spec())
    spec["probes"][0]["sub"] = 99
    with pytest.raises(ValueError, match=r"probes\[0\]\.sub = 99"):
        _core.Simulation(spec)


def test_right_hand_side_arguments_are_checked(model, spec):
    core = _core.Simulation(spec)
    n = core.n_dof
    with pytest.raises(
        ValueError, match=re.escape(f"y has shape ({2 * n - 1},), expected ({2 * n},)")
    ):
        core.rhs(0.0, np.zeros(2 * n - 1))
    with pytest.raises(
        ValueError, match=re.escape(f"displacements has shape ({n + 1},), expected ({n},)")
    ):
        core.static_jacobian(np.zeros(n + 1), -1e-8)


def test_cyclic_basis_tables_are_checked():
    with pytest.raises(ValueError, match=re.escape("sin_coef has shape (2, 4), expected (2, 5)")):
        _core.CyclicBasis(36.0, np.array([0, 1]), np.zeros((2, 5)), np.zeros((2, 4)))


def test_nothing_can_change_a_built_kernel(spec):
    core = _core.Simulation(spec)
    for name, value in [
        ("state", core.state),
        ("steps_done", 3),
        ("quasi_static", True),
        ("time_step_s", 1e-5),
    ]:
        with pytest.raises(AttributeError):
            setattr(core, name, value)


def test_the_spec_sets_the_static_problem(spec):
    assert not _core.Simulation(spec).quasi_static
    spec["quasi_static"] = True
    assert _core.Simulation(spec).quasi_static


def test_a_resumed_run_continues_bit_for_bit():
    """Two chunks equal one run, and a kernel rebuilt from the checkpoint between them equals
    both: the state and the step count go in through the constructor."""
    case = resolve_case(CASE | {"run": {"start": "static"}})
    whole = Simulation(case, check_stability=False)
    records = whole.run_steps(60)
    first = Simulation(case, check_stability=False)
    head = first.run_steps(25)
    resumed = Simulation(case, check_stability=False, checkpoint=first.checkpoint())
    assert resumed.steps_done == 25
    tail = resumed.run_steps(35)
    for key in records:
        joined = np.concatenate([head[key], tail[key]])
        assert np.array_equal(records[key], joined), key


# --------------------------------------------------------------------------------------------
# The strict boundary: a key the kernel does not know is refused by name (a misspelt optional
# key would otherwise be dropped and its default taken), results are typed records.

# (where in the spec, the spec path of the message): one per kind of dict in the spec
UNKNOWN_KEY_PLACES = [
    ((), "spec"),
    (("rails",), "spec['rails']"),
    (("substructures", 2), "spec['substructures'][2]"),
    (("pad",), "spec['pad']"),
    (("vehicle",), "spec['vehicle']"),
    (("contact",), "spec['contact']"),
    (("probes", 1), "spec['probes'][1]"),
]


def _at(spec, where):
    node = spec
    for key in where:
        node = node[key]
    return node


def test_a_misspelt_steps_done_is_refused_not_taken_as_zero(spec):
    spec["steps_don"] = 1000
    with pytest.raises(ValueError, match=r"spec has unknown key 'steps_don': expected only .*"):
        _core.Simulation(spec)
    del spec["steps_don"]
    spec["steps_done"] = 1000
    assert _core.Simulation(spec).steps_done == 1000


@pytest.mark.parametrize("where, path", UNKNOWN_KEY_PLACES, ids=[p for _, p in UNKNOWN_KEY_PLACES])
def test_an_unknown_key_is_refused_with_its_name_and_place(spec, where, path):
    _at(spec, where)["colour"] = 1.0
    with pytest.raises(ValueError, match=re.escape(f"{path} has unknown key 'colour'")):
        _core.Simulation(spec)


def test_unknown_keys_of_a_profile_are_refused_alone_or_in_a_list(spec):
    spec["rail_profile"] = dict(spec["rail_profile"], sample=np.zeros(3))
    message = "spec['rail_profile'] has unknown key 'sample'"
    with pytest.raises(ValueError, match=re.escape(message)):
        _core.Simulation(spec)
    spec["rail_profile"] = [{k: v for k, v in spec["rail_profile"].items() if k != "sample"}] * 2
    spec["wheel_profile"] = [dict(spec["wheel_profile"]), dict(spec["wheel_profile"], x=0)]
    with pytest.raises(ValueError, match=re.escape("spec['wheel_profile'][1] has unknown key 'x'")):
        _core.Simulation(spec)


@pytest.mark.parametrize(
    "where, missing",
    [
        ((), "time_step_s"),
        (("vehicle",), "static_force"),
        (("contact",), "hertz_constant_n_per_m1_5"),
    ],
)
def test_a_missing_key_is_refused_naming_it(spec, where, missing):
    # pyo3 names a missing item of a nested table only in the cause of its error: the boundary
    # turns the chain into one ValueError that names the key, wherever it is
    del _at(spec, where)[missing]
    with pytest.raises(ValueError, match=rf"kernel spec is incomplete .*'{missing}'"):
        _core.Simulation(spec)


def test_every_unknown_key_is_named_at_once_and_the_allowed_ones_listed(spec):
    spec["quasistatic"] = True
    spec[3] = "not a name"
    with pytest.raises(ValueError) as err:
        _core.Simulation(spec)
    message = str(err.value)
    assert "unknown keys 'quasistatic', 3:" in message
    assert "'quasi_static'" in message and "'steps_done'" in message


def _stub_typed_dicts() -> dict:
    """The TypedDicts of _core.pyi: class name -> field names, in order."""
    import ast
    from pathlib import Path

    import railcyc

    tree = ast.parse((Path(railcyc.__file__).parent / "_core.pyi").read_text())
    out = {}
    for node in tree.body:
        if isinstance(node, ast.ClassDef) and any(
            isinstance(b, ast.Name) and b.id == "TypedDict" for b in node.bases
        ):
            out[node.name] = [s.target.id for s in node.body if isinstance(s, ast.AnnAssign)]
    return out


def test_the_stubs_declare_the_keys_the_kernel_takes():
    assert _stub_typed_dicts() == {name: keys for name, keys in _core.spec_keys()}


def test_a_static_solve_comes_back_as_a_typed_record(model):
    from railcyc.run.simulate import _kernel

    v = model.vehicle
    core = _kernel(model)
    ground = np.ascontiguousarray(v.ground_stiffness, dtype=float)
    load = v.total_wheel_load_n / v.n_wheels
    solved = core.static_equilibrium(load, ground, 60)
    assert isinstance(solved, _core.StaticSolved)
    assert solved.displacements.shape == (core.n_dof,) and solved.iterations >= 1
    # one Newton step from the linearised start does not reach 1e-10 of the residual
    stopped = core.static_equilibrium(load, ground, 1)
    assert isinstance(stopped, _core.StaticNotConverged)
    assert stopped.iterations == 1 and stopped.largest_residual > 0.0
    assert not hasattr(stopped, "displacements")


def test_a_singular_static_problem_names_its_free_coordinate(model):
    spec = copy.deepcopy(model.kernel_spec())
    spec["pad"]["stiffness"] = np.zeros((6, 6))  # nothing holds the rails
    core = _core.Simulation(spec)
    v = model.vehicle
    out = core.static_equilibrium(
        v.total_wheel_load_n / v.n_wheels, np.ascontiguousarray(v.ground_stiffness), 60
    )
    assert isinstance(out, _core.StaticSingular)
    assert 0 <= out.coordinate < model.rails * model.n_rail_modes
    assert not hasattr(out, "displacements")


def test_contact_is_evaluated_at_the_state_given_nothing_kept(model, spec):
    """contact(t, y) reads no earlier evaluation: the same (t, y) gives the same record
    whatever was evaluated in between, and its normal force is Hertz's law
    N = K_H (u_rail - u_wheel)^(3/2) of its own displacements (smooth rail and wheels)."""
    for key in ("rail_profile", "wheel_profile"):  # smooth: penetration is the approach
        spec[key] = {"period_m": 1.0, "samples": np.zeros(4)}
    core = _core.Simulation(spec)
    n = core.n_dof
    y = np.zeros(2 * n)
    y[n - model.vehicle.n] = -2e-4  # the vehicle's first coordinate, bounce: into the rails
    first = core.contact(0.0, y)
    pressed = core.contact(0.0, 2.0 * y)
    core.rhs(0.0, np.zeros(2 * n))
    again = core.contact(0.0, y)
    for name in _core.ContactStates.FIELDS:
        # (the contact geometry's fields are NaN without the profiles)
        assert np.array_equal(getattr(first, name), getattr(again, name), equal_nan=True), name
    k_h = spec["contact"]["hertz_constant_n_per_m1_5"]
    for c in (first, pressed):
        approach = c.rail_displacement_at_contact_m - c.wheel_displacement_m
        assert np.all(approach > 0)
        # the law evaluated once more in numpy: round-off only
        np.testing.assert_allclose(c.normal_force_n, k_h * approach**1.5, rtol=1e-14)
    assert np.all(pressed.normal_force_n > first.normal_force_n)


def test_the_simulation_gives_the_studies_what_they_need():
    case = resolve_case(CASE | {"run": {"start": "static"}})
    sim = Simulation(case, check_stability=False)
    sim.run_steps(10)
    assert sim.steps_done == 10 and sim.state.shape == (2 * sim.core.n_dof,)
    point = sim.checkpoint()
    assert tuple(point) == Simulation.CHECKPOINT_KEYS
    # what a corrugation folder stores: the checkpoint among other arrays
    stored = {"profile_m": np.zeros(3), **point}
    assert Simulation.checkpoint_from(stored).keys() == point.keys()
    with pytest.raises(RuntimeError, match="start_wear"):
        sim.take_wear()
