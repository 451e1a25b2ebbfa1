"""Two-point contact on the profiles (docs/wheel-rail-geometry.md, "In the dynamic model"): each
patch's normal force from Hertz on its own approach, the two balancing the wheel's load along
their normals, and no force while the second gap is open (on S1002 the total force's
continuity across the contact jump is in test_profiled_contact.py)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from railcyc import _core
from railcyc.case import resolve_case
from railcyc.model import build_model

ANGLES = (0.05, 1.1)  # the tread's and the flange's contact angle (rad)
HERTZ = (9.0e10, 6.0e10)  # their Hertz constants (N/m^1.5)
FLANGE_Y = 0.035  # the flange contact's y from the rail's centre line (toward the gauge)


def _flat_model():
    """The standard wheelset without profiles, without creep forces or R: the model whose spec
    the synthetic tables below go into."""
    case = resolve_case(
        {
            "rail": {"residual_flexibility": False},
            "contact": {"tangential": "none"},
            "run": {"duration_s": 1e-3},
        }
    )
    model = build_model(case)
    spec = model.kernel_spec()
    assert "residual" not in spec
    return model, spec


def _table(side: float, gap_m: float, n: int = 5) -> dict:
    """A constant table of one wheel: the tread at angle ANGLES[0] on the crown and, with
    ``gap_m`` finite, the flange at ANGLES[1] that much higher (vertically) on the gauge side."""
    lateral = np.linspace(-0.01, 0.01, n)
    const = lambda v: np.full(n, float(v))  # noqa: E731
    table = {
        "side": side,
        "lateral_m": lateral,
        "rail_lateral_m": const(0.0),
        "height_m": const(0.0),
        "wheel_lateral_m": const(0.0),
        "rolling_radius_m": const(0.46),
        "contact_angle_rad": const(ANGLES[0]),
        "lift_m": const(0.0),
        "hertz_constant_n_per_m1_5": const(HERTZ[0]),
        "semi_axis_rolling_m": const(6e-3),
        "semi_axis_lateral_m": const(4e-3),
        "jumps": [],
        "reference_force_n": 1e5,
        "reference_radius_m": 0.46,
    }
    if gap_m is not None:
        table["second"] = {
            "rail_lateral_m": const(-side * FLANGE_Y),
            "height_m": const(-0.01),
            "wheel_lateral_m": const(-side * 0.04),
            "rolling_radius_m": const(0.47),
            "contact_angle_rad": const(ANGLES[1]),
            "lift_m": const(-gap_m),
            "hertz_constant_n_per_m1_5": const(HERTZ[1]),
            "semi_axis_rolling_m": const(9e-3),
            "semi_axis_lateral_m": const(1e-3),
            "jumps": [],
        }
    return table


def _pressed(core, model, bounce_m: float) -> np.ndarray:
    """The wheelset pressed ``bounce_m`` into undeformed rails, centred, at rest."""
    y = np.zeros(2 * core.n_dof)
    names = model.vehicle.coordinates
    y[core.n_dof - model.vehicle.n + names.index("wheelset_bounce")] = -bounce_m
    return y


def test_each_patch_carries_hertz_on_its_own_approach_along_its_own_normal():
    model, spec = _flat_model()
    gap = 20e-6
    core = _core.Simulation({**spec, "contact_geometry": [_table(s, gap) for s in (1.0, -1.0)]})
    for bounce in (30e-6, 80e-6, 150e-6):
        c = core.contact(0.0, _pressed(core, model, bounce))
        for w, side in ((0, 1.0), (1, -1.0)):
            # closed form: the vertical approaches are the bounce and the bounce less the gap;
            # along each normal N_i = K_i (delta_z,i cos delta_i)^1.5
            n1 = HERTZ[0] * (bounce * math.cos(ANGLES[0])) ** 1.5
            n2 = HERTZ[1] * ((bounce - gap) * math.cos(ANGLES[1])) ** 1.5
            # round-off of a few products and powers
            assert c.normal_force_n[w] == pytest.approx(n1, rel=1e-13)
            assert c.second_normal_force_n[w] == pytest.approx(n2, rel=1e-13)
            assert c.second_contact_angle_rad[w] == ANGLES[1]
            assert c.second_contact_on_rail_m[w] == -side * FLANGE_Y
            # the wheel's track forces are both patches' along their normals, so the two
            # normal forces are what the 2 x 2 balance of Q and Y along the two angles gives
            q, y = c.track_vertical_force_n[w], c.track_lateral_force_n[w]
            det = math.sin(ANGLES[1] - ANGLES[0])
            lateral = -side * y
            b1 = (q * math.sin(ANGLES[1]) - lateral * math.cos(ANGLES[1])) / det
            b2 = (lateral * math.cos(ANGLES[0]) - q * math.sin(ANGLES[0])) / det
            # the 2 x 2 solve's round-off, conditioned by 1 / sin(1.05)
            assert b1 == pytest.approx(n1, rel=1e-12)
            assert b2 == pytest.approx(n2, rel=1e-12)


def test_an_open_gap_carries_nothing_and_the_total_is_continuous_as_it_closes():
    model, spec = _flat_model()
    gap = 40e-6
    one = _core.Simulation({**spec, "contact_geometry": [_table(s, None) for s in (1.0, -1.0)]})
    two = _core.Simulation({**spec, "contact_geometry": [_table(s, gap) for s in (1.0, -1.0)]})
    # while the gap is open the second patch carries nothing and the right-hand side is the
    # one-point table's bit for bit
    for bounce in (10e-6, 39e-6, gap):
        y = _pressed(one, model, bounce)
        assert np.array_equal(two.rhs(0.0, y), one.rhs(0.0, y))
        assert np.all(two.contact(0.0, y).second_normal_force_n == 0.0)
        assert np.all(one.contact(0.0, y).second_normal_force_n == 0.0)
    # as it closes the second patch's force grows from zero as (bounce - gap)^1.5: the total
    # has no step (each side of the closing within 1e-12 m)
    lo = two.contact(0.0, _pressed(two, model, gap - 1e-12))
    hi = two.contact(0.0, _pressed(two, model, gap + 1e-12))
    assert np.all(lo.second_normal_force_n == 0.0)
    assert np.all(hi.second_normal_force_n > 0.0)
    q = lo.track_vertical_force_n
    # the first patch's change over 2e-12 m of approach, 1.5 dz / z ~ 1e-7, and the second's
    # K (1e-12)^1.5 ~ 1e-7 N
    np.testing.assert_allclose(hi.track_vertical_force_n, q, rtol=1e-6)
    np.testing.assert_allclose(hi.track_lateral_force_n, lo.track_lateral_force_n, rtol=1e-6)


def test_with_r_the_wheels_total_force_splits_as_the_two_laws_give():
    # with R the rail's vertical motion under both patches is the same R-softened one, so the
    # two patches' normal forces belong to one vertical approach delta: the first's gives it,
    # and the second's is then Hertz on delta less the gap
    case = resolve_case({"contact": {"tangential": "none"}, "run": {"duration_s": 1e-3}})
    model = build_model(case)
    spec = model.kernel_spec()
    assert "residual" in spec
    gap = 20e-6
    core = _core.Simulation({**spec, "contact_geometry": [_table(s, gap) for s in (1.0, -1.0)]})
    c = core.contact(0.0, _pressed(core, model, 150e-6))
    c1, c2 = math.cos(ANGLES[0]), math.cos(ANGLES[1])
    for w in (0, 1):
        delta = (c.normal_force_n[w] / HERTZ[0]) ** (2.0 / 3.0) / c1
        n2 = HERTZ[1] * ((delta - gap) * c2) ** 1.5
        # Newton's inversion of the two laws to round-off, through a 2/3 power
        assert c.second_normal_force_n[w] == pytest.approx(n2, rel=1e-9)
        # R softens: less force than on rigid rails at the same bounce
        assert delta < 150e-6
