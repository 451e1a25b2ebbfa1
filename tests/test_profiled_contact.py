"""The dynamic model on the wheel and rail profiles (docs/wheel-rail-geometry.md, "In the dynamic
model"): the contact forces against the geometry's own relations, a flat table against the
cylindrical wheel, kinematic hunting at Klingel's wavelength, and the flange's steep lateral
force."""

from __future__ import annotations

import math

import numpy as np
import pytest

from railcyc import _core
from railcyc.case import resolve_case
from railcyc.model import build_model
from railcyc.model.contact_geometry import Wheelset, contact_table
from railcyc.model.transverse_profiles import read_profile
from railcyc.run.simulate import GEOMETRY_CHANNELS, WHEEL_CHANNELS, Simulation, _kernel

CONE = 0.2  # the conical wheel's conicity
HEAD_MM = 100.0  # the circular rail head's radius


def _cone_files(folder) -> tuple[str, str]:
    """A cone of conicity CONE and a rail with a circular head, as two-column files (mm, depth
    down, as profile files are written)."""
    s = np.linspace(-70.0, 60.0, 131)
    wheel = folder / "cone.txt"
    wheel.write_text("# a cone, y z in mm, z down\n" + "".join(f"{v} {-CONE * v}\n" for v in s))
    s = np.linspace(-60.0, 60.0, 241)
    depth = HEAD_MM - np.sqrt(HEAD_MM**2 - s**2)
    rail = folder / "circle.txt"
    rail.write_text("# a circular head\n" + "".join(f"{a} {b}\n" for a, b in zip(s, depth)))
    return str(wheel), str(rail)


def _state_at(core, model, lateral_m: float, bounce_m: float) -> np.ndarray:
    """A state with the rails undeformed and the wheelset moved by ``lateral_m``, pressed
    ``bounce_m`` down, and (with the profiles) rolled so that both wheels stand as high as
    their lifts there (both then touch)."""
    y = np.zeros(2 * core.n_dof)
    v0 = core.n_dof - model.vehicle.n
    names = model.vehicle.coordinates
    y[v0 + names.index("wheelset_lateral")] = lateral_m
    y[v0 + names.index("wheelset_bounce")] = -bounce_m
    if model.contact_geometry:
        lifts = [np.interp(lateral_m, t["lateral_m"], t["lift_m"]) for t in model.contact_geometry]
        roll = names.index("wheelset_roll")
        half = model.vehicle.wheel_attachment[0, 2, roll]  # u_z = z + e phi
        y[v0 + roll] = (lifts[0] - lifts[1]) / (2.0 * half)
    return y


def test_without_profile_keys_nothing_reaches_the_kernel_and_no_channel_is_added():
    # the bit-for-bit promise rests on the kernel's old path: no table in the spec, and no
    # geometry channel in the records
    model = build_model(resolve_case({"run": {"duration_s": 1e-3}}))
    assert model.contact_geometry == []
    assert "contact_geometry" not in model.kernel_spec()
    assert set(GEOMETRY_CHANNELS) <= set(_core.wheel_channels())
    assert not set(GEOMETRY_CHANNELS) & set(WHEEL_CHANNELS)
    core = _kernel(model)
    contact = core.contact(0.0, _state_at(core, model, 0.0, 1e-4))
    assert np.all(np.isnan(contact.contact_angle_rad))


@pytest.fixture(scope="module")
def s1002():
    """S1002 on 60E1 at 1:40 on the standard track, the wheelset alone (no creep forces, so
    that the contact forces are the normal force's alone)."""
    case = resolve_case(
        {
            "vehicle": {"wheel_profile": "S1002"},
            "track": {"rail_profile": "60E1", "rail_inclination": "1:40"},
            "contact": {"tangential": "none"},
        }
    )
    model = build_model(case)
    return model, _kernel(model)


def test_the_normal_force_acts_along_the_contact_normal(s1002):
    model, core = s1002
    tables = model.contact_geometry
    for lateral in (-3e-3, 0.0, 2e-3, 5.5e-3, 7e-3):
        c = core.contact(0.0, _state_at(core, model, lateral, 1e-4))
        for w, side in ((0, 1.0), (1, -1.0)):
            angle, angle2 = c.contact_angle_rad[w], c.second_contact_angle_rad[w]
            n, q, y = c.normal_force_n[w], c.track_vertical_force_n[w], c.track_lateral_force_n[w]
            n2 = c.second_normal_force_n[w]  # 0 with no second contact or its gap open
            if np.isnan(angle2):
                angle2 = 0.0
            # Q = sum N_i cos(delta_i), Y = -side sum N_i sin(delta_i), each patch along its own
            # normal: round-off of a product and a sum
            assert q == pytest.approx(n * math.cos(angle) + n2 * math.cos(angle2), rel=1e-14)
            lateral = -side * (n * math.sin(angle) + n2 * math.sin(angle2))
            assert y == pytest.approx(lateral, rel=1e-14, abs=1e-9)
            # the contact angle is the table's at the wheel's place (rows 0.1 mm apart or
            # closer; a jump's nearer row): within the table's own values there
            table = tables[w]
            place = c.lateral_position_m[w]  # the wheelset's y plus the roll's R phi
            near = np.abs(table["lateral_m"] - place) <= 1e-4 + 1e-12
            assert table["contact_angle_rad"][near].min() - 1e-12 <= angle
            assert angle <= table["contact_angle_rad"][near].max() + 1e-12


def test_the_flange_pushes_back_steeply(s1002):
    # the lateral force on the wheelset at a given axle load: on the tread a few per cent of the
    # load, in flange contact the flange's Y/Q = tan(delta) (about 2.7 on S1002's 70 degree
    # flank); the force to push the wheelset further grows tenfold and more across the flange's
    # onset
    model, core = s1002
    axle_load = model.vehicle.total_wheel_load_n

    def holding_force(lateral):
        # the bounce at which the wheels carry the axle load: by bisection on the kernel's own
        # contact (the rails held undeformed)
        lo, hi = 0.0, 1e-3
        for _ in range(60):
            mid = 0.5 * (lo + hi)
            c = core.contact(0.0, _state_at(core, model, lateral, mid))
            lo, hi = (mid, hi) if c.track_vertical_force_n.sum() < axle_load else (lo, mid)
        c = core.contact(0.0, _state_at(core, model, lateral, hi))
        return -c.track_lateral_force_n.sum(), c

    tread = [holding_force(y)[0] for y in (3e-3, 3.5e-3)]
    flange = [holding_force(y)[0] for y in (7.0e-3, 7.05e-3)]
    force, c = holding_force(7.0e-3)
    # the flanging wheel's Y/Q is its tan(delta) (no friction), the other's a few per cent
    assert -c.track_lateral_force_n[0] / c.track_vertical_force_n[0] == pytest.approx(
        math.tan(c.contact_angle_rad[0]), rel=1e-12
    )
    assert math.tan(c.contact_angle_rad[0]) > 2.0
    assert abs(tread[0]) < 0.15 * axle_load  # the tread's contact angles stay below 0.13
    assert force > 0.3 * axle_load
    stiff_tread = (tread[1] - tread[0]) / 0.5e-3
    stiff_flange = (flange[1] - flange[0]) / 0.05e-3
    assert stiff_flange > 10.0 * abs(stiff_tread)


def _jump(table: dict) -> float:
    """The lateral place of the left wheel's jump from its tread to its flange root (the jump
    interval's middle, between 4 and 6 mm)."""
    y = table["lateral_m"]
    jumps = [j for j in table["jumps"] if 4e-3 < y[j] < 6e-3]
    assert len(jumps) == 1
    return 0.5 * (y[jumps[0]] + y[jumps[0] + 1])


def test_on_s1002_the_total_force_is_continuous_across_the_contact_jump(s1002):
    model, core = s1002
    table = model.contact_geometry[0]
    assert "second" in table
    place = _jump(table)
    names = model.vehicle.coordinates
    v0 = core.n_dof - model.vehicle.n

    def at(lateral_on_rail: float, spec_core):
        # the left wheel at `lateral_on_rail` relative to its rail head: the wheelset's y less
        # the roll's part R phi (zero roll here), pressed 0.1 mm below its lift
        y = np.zeros(2 * spec_core.n_dof)
        y[v0 + names.index("wheelset_lateral")] = lateral_on_rail
        lift = np.interp(lateral_on_rail, table["lateral_m"], table["lift_m"])
        y[v0 + names.index("wheelset_bounce")] = lift - 1e-4
        return spec_core.contact(0.0, y)

    before, after = at(place - 2e-8, core), at(place + 2e-8, core)
    assert before.contact_angle_rad[0] < 0.2 < after.contact_angle_rad[0]  # tread, flange
    # both sides are in two-point contact: the patches swap roles, the totals stay (the
    # bracketing rows' second gap is below 0.01 um against an approach of 0.1 mm, and the
    # lift changes by as little over the 0.1 um bracket)
    for key in ("track_vertical_force_n", "track_lateral_force_n"):
        a, b = getattr(before, key)[0], getattr(after, key)[0]
        assert abs(b - a) < 1e-3 * abs(a), key
    assert before.second_normal_force_n[0] > 0.0 and after.second_normal_force_n[0] > 0.0
    # without the second contact the total jumps (the test can fail)
    spec = model.kernel_spec()
    spec["contact_geometry"] = [
        {k: v for k, v in t.items() if k != "second"} for t in spec["contact_geometry"]
    ]
    single = _core.Simulation(spec)
    a = at(place - 2e-8, single).track_lateral_force_n[0]
    b = at(place + 2e-8, single).track_lateral_force_n[0]
    assert abs(b - a) > 0.3 * abs(a)


def test_a_flat_table_is_the_cylindrical_wheel(tmp_path):
    # a table that holds the cylinder on the crown (no lift, no angle, the case's Hertz law at
    # every row) gives the right-hand side of the model without profiles, to round-off: the
    # geometry's path and the old one compute the same physics apart
    case = resolve_case({"vehicle": {"yaw_angle_rad": 0.004}, "run": {"duration_s": 1e-3}})
    plain = build_model(case)
    spec = plain.kernel_spec()
    contact = spec["contact"]
    lateral = np.linspace(-0.01, 0.01, 5)
    n = lateral.size
    flat = [
        {
            "side": side,
            "lateral_m": lateral,
            "rail_lateral_m": np.zeros(n),
            "height_m": np.zeros(n),
            "wheel_lateral_m": np.zeros(n),
            "rolling_radius_m": np.full(n, 0.46),
            "contact_angle_rad": np.zeros(n),
            "lift_m": np.zeros(n),
            "hertz_constant_n_per_m1_5": np.full(n, contact["hertz_constant_n_per_m1_5"]),
            "semi_axis_rolling_m": np.full(n, contact["semi_axis_rolling_ref_m"]),
            "semi_axis_lateral_m": np.full(n, contact["semi_axis_lateral_ref_m"]),
            "jumps": [],
            "reference_force_n": contact["reference_force_n"],
            "reference_radius_m": 0.46,
        }
        for side in (1.0, -1.0)
    ]
    old = _core.Simulation(spec)
    new = _core.Simulation({**spec, "contact_geometry": flat})
    rng = np.random.default_rng(3)
    size = 2 * old.n_dof
    for trial in range(3):
        y = 1e-7 * rng.standard_normal(size)
        y[old.n_dof - plain.vehicle.n] = -1e-4  # the wheelset's bounce: into the rails
        a, b = old.rhs(0.0, y), new.rhs(0.0, y)
        # sums of a few hundred modal terms in another order: round-off of the largest
        scale = np.abs(a).max()
        np.testing.assert_allclose(b, a, rtol=0, atol=1e-11 * scale, err_msg=f"{trial}")
        ca, cb = old.contact(0.0, y), new.contact(0.0, y)
        np.testing.assert_allclose(cb.normal_force_n, ca.normal_force_n, rtol=1e-12)
        np.testing.assert_allclose(cb.lateral_force_n, ca.lateral_force_n, rtol=1e-9)


def _klingel_case(folder, duration_s: float) -> tuple[dict, float]:
    wheel, rail = _cone_files(folder)
    user = {
        "vehicle": {
            "wheel_profile": wheel,
            # weak primary springs, no dampers: the creep forces guide the wheelset alone
            "primary_lateral_stiffness_n_per_m": 1.0e3,
            "primary_lateral_damping_n_s_per_m": 0.0,
            "primary_longitudinal_stiffness_n_per_m": 1.0e3,
            "primary_longitudinal_damping_n_s_per_m": 0.0,
        },
        "track": {"rail_profile": rail, "rail_inclination": "none"},
        # the creep forces' damping of the rail's torsion modes grows as 1 / V: the step RK4
        # allows at 20 m/s
        "run": {
            "speed_m_per_s": 20.0,
            "time_step_s": 4e-5,
            "start": "static",
            "duration_s": duration_s,
        },
        "output": {"vehicle": ["wheelset_lateral"]},
    }
    case = resolve_case(user)
    wheels = [read_profile(wheel, "wheel"), read_profile(rail, "rail")]
    table = contact_table(
        Wheelset(wheels[0], wheels[0], wheels[1], wheels[1], case["vehicle"]["wheel_radius_m"]),
        0.002,
        1e-4,
        solve_roll=False,
    )
    centre = int(np.argmin(np.abs(table["lateral_displacement_m"])))
    r0 = table["rolling_radius_m_left"][centre]
    b = table["contact_y_m_left"][centre]  # half the distance between the contact points
    gamma = np.polyfit(table["lateral_displacement_m"], table["rolling_radius_difference_m"], 1)[0]
    # Klingel: lambda = 2 pi sqrt(r0 b / gamma_e), gamma_e the slope of dr over 2
    return case, 2.0 * math.pi * math.sqrt(r0 * b / (gamma / 2.0))


def test_kinematic_hunting_has_klingels_wavelength(tmp_path):
    # start: the static equilibrium with the wheelset moved 1 mm to the left, at rest; run
    # length: 1.1 s at 20 m/s, 22 m, 2.7 of Klingel's 8.2 m wavelengths. The wavelength is twice
    # the mean distance between the zero crossings of the lateral displacement (measured: 2 %
    # above Klingel's)
    case, klingel = _klingel_case(tmp_path, 1.1)
    sim = Simulation(case)
    checkpoint = sim.checkpoint()
    state = np.array(checkpoint["state"])
    v0 = sim.n_dof_from_model() - sim.model.vehicle.n
    state[v0 + sim.model.vehicle.coordinates.index("wheelset_lateral")] += 1e-3
    checkpoint["state"] = state
    moved = Simulation(case, checkpoint=checkpoint)
    out = moved.run(1.1)
    t, y = out["time_s"], out["wheelset_lateral_m"]
    at = np.flatnonzero(np.sign(y[:-1]) != np.sign(y[1:]))
    crossings = t[at] - y[at] * (t[at + 1] - t[at]) / (y[at + 1] - y[at])
    assert crossings.size >= 4
    # the zero crossings are half a wavelength apart
    wavelength = 2.0 * float(np.mean(np.diff(crossings))) * case["run"]["speed_m_per_s"]
    # 5 %: Klingel's is the kinematic limit; the wheelset's inertia against the creep forces'
    # finite stiffness (m omega^2 y against f22 psi, a few per cent at 20 m/s) and the flexible
    # rails under the contact lengthen it (measured: 2 %)
    assert wavelength == pytest.approx(klingel, rel=0.05)
    # the creep forces' frictional work is never negative: F opposes the creepage (in linear
    # theory T gamma = G a b (C11 xi_x^2 + C22 xi_y^2 + a b C33 phi^2)), up to the round-off of
    # sums of products of its size
    wear = out["wear_number_n"]
    assert wear.max() > 0.0
    assert wear.min() >= -1e-9 * wear.max()


def test_a_run_on_the_profiles_writes_its_channels_and_summary(tmp_path):
    # railcyc run end to end on the default preset: the geometry channels and Y/Q in the
    # series, and the summary's track forces are those of the series
    import json

    from railcyc.cli import main

    case = tmp_path / "s1002.toml"
    case.write_text('[vehicle]\nwheel_profile = "S1002"\n[track]\nrail_profile = "60E1"\n')
    out = tmp_path / "run"
    args = ["run", str(case), "--out", str(out), "--duration", "0.003", "--no-plot"]
    assert main([*args, "--no-progress"]) == 0
    series = np.load(out / "series.npz")
    for name in (*GEOMETRY_CHANNELS, "y_over_q"):
        assert series[name].shape == series["normal_force_n"].shape, name
    y, q = series["track_lateral_force_n"], series["track_vertical_force_n"]
    np.testing.assert_array_equal(series["y_over_q"], y / q)
    summary = json.loads((out / "summary.json").read_text())["track_forces"]
    np.testing.assert_array_equal(summary["max_abs_y_over_q"], np.abs(y / q).max(axis=0))
    # wheel 0 on rail 0 (left), wheel 1 on rail 1
    assert summary["max_lateral_force_n_per_rail"] == list(np.abs(y).max(axis=0))
    # centred on the tread: both wheels touch at S1002's tread angle, well below the flange's
    assert np.all(np.abs(series["contact_angle_rad"]) < 0.1)


def test_the_rail_takes_the_contact_force_at_the_contact_point():
    # the rail's modal forces from the contact, in flange contact (7 mm) and on the tread:
    # Phi(x)^T A with the force (-Y, -Q) at the contact point, y_c from the rail's centre line
    # and z_c below the top of rail: A = (-Y, -Q, (z_head + z_c) Y - y_c Q, 0, 0) in (w_y, w_z,
    # psi_x, psi_y, psi_z), torsion's arm from the point itself (no creep forces; the paper's
    # track without R, the rails undeformed and at rest, so the pads carry nothing)
    case = resolve_case(
        {
            "preset": "paper",
            "vehicle": {"wheel_profile": "S1002"},
            "track": {"rail_profile": "60E1"},
            "contact": {"tangential": "none"},
        }
    )
    model = build_model(case)
    core = _kernel(model)
    spec = model.kernel_spec()
    n_modes, z_head = model.n_rail_modes, spec["rails"]["head_above_axis_m"]
    gravity = model.gravity_m_per_s2 * spec["rails"]["gravity_force"]
    for lateral in (7e-3, -2e-3):
        y = _state_at(core, model, lateral, 1e-4)
        dv = core.rhs(0.0, y)[core.n_dof :]
        c = core.contact(0.0, y)
        for w in range(2):
            rail = int(model.vehicle.wheel_rail[w])
            x = model.start_position_m + model.vehicle.wheel_offset_x_m[w]
            table = model.contact_geometry[w]
            z_c = np.interp(c.lateral_position_m[w], table["lateral_m"], table["height_m"])
            y_c = c.contact_on_rail_m[w]
            big_y, big_q = c.track_lateral_force_n[w], c.track_vertical_force_n[w]
            a = np.array([-big_y, -big_q, (z_head + z_c) * big_y - y_c * big_q, 0.0, 0.0])
            phi = model.basis.shapes(x)[0][0]  # (n_modes, 5)
            modal = dv[rail * n_modes : (rail + 1) * n_modes] - gravity
            expected = phi @ a
            # sums over the five components of the shapes: round-off of the largest term
            scale = np.abs(phi).max() * np.abs(a).max()
            np.testing.assert_allclose(modal, expected, rtol=0, atol=1e-12 * scale)
        # in flange contact the torsion arm is the flange's: the lateral force's arm reaches
        # about 10 mm down the gauge face
        if lateral > 0:
            assert c.contact_angle_rad[0] > 1.0
            table = model.contact_geometry[0]
            assert np.interp(c.lateral_position_m[0], table["lateral_m"], table["height_m"]) < -5e-3
