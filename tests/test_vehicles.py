"""Vehicle presets, creepage signs and wheel defects in runs (docs/model.md sections 6 and 7)."""

import numpy as np
import pytest

from railcyc.case import resolve_case
from railcyc.run.simulate import Simulation

# The paper's step: with every direction to 2.25 kHz the creep forces' damping of the torsion
# modes bounds the step below the standard preset's (docs/model.md section 7).
SHORT = {
    "track": {"bays": 20},
    "rail": {"max_frequency_hz": 2254.3},
    "run": {"time_step_s": 2e-5},
}


def short_case(**tables):
    user = {k: dict(v) for k, v in SHORT.items()}
    for t, v in tables.items():
        user.setdefault(t, {}).update(v)
    return resolve_case(user)


@pytest.mark.parametrize(
    "model, wheels", [("wheel", 2), ("quarter_car", 2), ("wheelset", 2), ("bogie", 4)]
)
def test_static_wheel_loads_add_up_to_the_axle_load(model, wheels):
    sim = Simulation(short_case(vehicle={"model": model}))
    loads = sim.static_contact.normal_force_n
    assert loads.size == wheels
    axles = 2 if model == "bogie" else 1
    # docs/model.md section 6: weights plus the make-up load give exactly the axle load per axle,
    # to the static start's convergence. With R (the standard preset) the bogie's four wheels
    # end 1.8e-7 of the load off (measured; the wheel and the wheelset within 1e-12), so 1e-6;
    # a wrong weight or make-up load would be off by percent
    assert loads.sum() == pytest.approx(2.0e5 * axles, rel=1e-6)


def test_traction_gives_a_forward_force_on_the_wheel():
    # traction_creepage = (Omega R - V) / V > 0: the wheel material at the contact moves
    # backwards, xi < 0, F_x = -G c^2 C11 xi > 0 (forward, on the wheel)
    sim = Simulation(short_case(vehicle={"traction_creepage": 1e-3}))
    contact = sim.contact()  # before the first step: the static start
    assert np.all(contact.longitudinal_creepage < 0)
    assert np.all(contact.longitudinal_force_n > 0)


def test_angle_of_attack_gives_the_lateral_creepage_of_the_paper_case():
    # docs/paper-case.md: a 2 mrad yaw angle gives a lateral creepage of about -2e-3
    sim = Simulation(short_case(vehicle={"yaw_angle_rad": 2e-3}))
    contact = sim.contact()  # before the first step: the static start
    eta = contact.lateral_creepage
    # 0.2 %: the wheelset's own static yaw under the creep moment (its primary yaw stiffness
    # is finite) adds ~1.5e-6 rad to the imposed 2 mrad
    assert eta == pytest.approx([-2e-3, -2e-3], rel=2e-3)
    assert np.all(contact.lateral_force_n > 0)


def test_a_wheel_flat_strikes_once_per_revolution():
    radius, speed = 0.46, 20.0
    case = short_case(
        track={"rails": 1},
        run={"speed_m_per_s": speed, "record_every": 2},
        excitation={"wheel": [{"kind": "flat", "length_m": 0.05, "depth_m": 2e-4}]},
    )
    sim = Simulation(case)
    out = sim.run(2.5 * 2 * np.pi * radius / speed)
    force, t = out["normal_force_n"][:, 0], out["time_s"]
    # the flat unloads the wheel (it may lose contact), then it strikes the rail
    assert force.min() < 0.75e5 and force.max() > 1.25e5
    strikes = t[np.flatnonzero(force > 1.25e5)]
    groups = strikes[np.r_[True, np.diff(strikes) > 0.01]]
    assert len(groups) >= 2
    # one revolution apart: 2 pi R / V = 0.1445 s (within a few records)
    np.testing.assert_allclose(np.diff(groups), 2 * np.pi * radius / speed, atol=5e-3)


def test_every_vehicle_names_its_coordinates_body_then_motion():
    # one scheme for every model: <body>[_<k>]_<motion>, so that a wheelset's bounce is
    # wheelset_bounce alone and wheelset_1_bounce in a bogie or a car (a channel name is the
    # coordinate's name and its unit, docs/case-format.md)
    import re
    import warnings

    from railcyc.case.schema import choices
    from railcyc.model import build_model

    scheme = re.compile(
        r"^(?P<body>wheel|sprung|wheelset|bogie|car_body)(?:_(?P<k>\d+))?"
        r"_(?P<motion>bounce|roll|lateral|yaw|pitch)$"
    )
    seen = {}
    for model in choices("vehicle", "model"):
        if model == "file":  # its names are the file's own
            continue
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # a car on the 36 m ring: the train note
            names = build_model(resolve_case({"vehicle": {"model": model}})).vehicle.coordinates
        matches = [scheme.match(n) for n in names]
        assert all(matches), (model, names)
        seen[model] = [m.group("body", "k", "motion") for m in matches]
    wheelset = [("wheelset", None, m) for m in ("bounce", "roll", "lateral", "yaw")]
    assert seen["wheelset"] == wheelset
    for model, count in (("bogie", 2), ("car", 4)):
        first = [c for c in seen[model] if c[0] == "wheelset" and c[1] == "1"]
        assert [(b, None, m) for b, _, m in first] == wheelset, model
        assert {c[1] for c in seen[model] if c[0] == "wheelset"} == {
            str(k) for k in range(1, count + 1)
        }
