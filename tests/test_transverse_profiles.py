"""The built-in wheel and rail profiles against their standards' key dimensions, the profile
readers (two-column text, Simpack-style .prw/.prr) and their errors, and the refusal of profile
keys by the commands that do not use them (docs/wheel-rail-geometry.md)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.optimize import brentq

from railcyc.case import resolve_case
from railcyc.cli import main
from railcyc.errors import CaseError
from railcyc.model.assembly import build_model
from railcyc.model.transverse_profiles import (
    MIN_POINTS,
    built_in_profile,
    read_profile,
    s1002_height_mm,
)


# --- S1002 (EN 13715): flange height 28 mm, flange thickness 32.5 mm, qR 10.8 mm -------------
def test_s1002_key_dimensions():
    wheel = built_in_profile("S1002", "wheel")
    depth_mm = -wheel.z_m * 1e3
    # flange height: the flange tip below the taping line (the standard's 28 mm)
    assert depth_mm.max() == pytest.approx(28.0, abs=1e-6)
    # flange thickness: from the back face (70 mm inside the taping line) to the flange's
    # flank 10 mm below the taping line; the standard gives 32.5 mm
    flank_10 = brentq(lambda s: s1002_height_mm(s) - 10.0, -50.0, -30.0)
    assert flank_10 + 70.0 == pytest.approx(32.5, abs=1e-3)
    # qR: from that point to the flank 2 mm above the flange tip; the standard gives 10.8 mm
    tip = float(wheel.s_m[np.argmax(depth_mm)]) * 1e3
    flank_26 = brentq(lambda s: s1002_height_mm(s) - 26.0, tip, -35.0)
    assert flank_10 - flank_26 == pytest.approx(10.8, abs=0.01)  # 10.8 is given to 0.1 mm


def test_s1002_sections_join():
    # the standard's sections meet without a step (to the 1e-4 mm its coefficients carry)
    bounds = [-62.764705882, -49.662510381, -39.764473993, -38.426669071, -35.0, -26.0, 32.15796]
    for b in bounds:
        assert abs(s1002_height_mm(b - 1e-9) - s1002_height_mm(b + 1e-9)) < 2e-4


# --- 60E1 (EN 13674-1): head radii 300, 80, 13 mm; head 72 mm wide; 1:20 flanks -----------------
@pytest.mark.parametrize(
    "s_mm, radius_mm", [(0.0, 300.0), (8.0, 300.0), (15.0, 80.0), (24.0, 80.0), (30.0, 13.0)]
)
def test_60e1_head_radii(s_mm, radius_mm):
    rail = built_in_profile("60E1", "rail")
    for side in (1.0, -1.0):
        # the spline through samples every 0.02 mm: its curvature to 1e-4 inside an arc
        radius = 1.0 / float(rail.convexity(side * s_mm * 1e-3))
        assert radius * 1e3 == pytest.approx(radius_mm, rel=1e-4)


def test_60e1_head_width_and_flank():
    rail = built_in_profile("60E1", "rail")
    # the top at z = 0 (the nearest sample is 0.01 mm off the centre: 2e-10 m lower)
    assert rail.z_m.max() == pytest.approx(0.0, abs=1e-9)
    for side in (1.0, -1.0):
        depth_mm = -rail.z_m * 1e3
        s_mm = side * rail.s_m * 1e3
        flank = (s_mm > 0) & (depth_mm > 16.0) & (depth_mm < 29.0)
        slope, half_width_at_top = np.polyfit(depth_mm[flank], s_mm[flank], 1)
        assert slope == pytest.approx(1.0 / 20.0, rel=1e-9)  # the flanks run at 1:20
        # the head is 72 mm wide where the flank leaves the R13 corner, 14.26 mm down
        assert half_width_at_top + slope * 14.264 == pytest.approx(36.0, abs=1e-3)


# --- readers ---------------------------------------------------------------------------------
def _write(tmp_path, name, text):
    path = tmp_path / name
    path.write_text(text)
    return path


def _text_file(points_mm) -> str:
    return "# y_mm z_mm (z down)\n" + "".join(f"{y:.9g} {z:.9g}\n" for y, z in points_mm)


def _circle_points(radius_mm=300.0, half_width_mm=30.0, n=61):
    y = np.linspace(-half_width_mm, half_width_mm, n)
    return np.c_[y, radius_mm - np.sqrt(radius_mm**2 - y**2)]


def test_text_reader_converts_units_and_sign(tmp_path):
    path = _write(tmp_path, "rail.txt", _text_file(_circle_points()))
    rail = read_profile(path, "rail", "track.rail_profile")
    assert rail.s_m[-1] == pytest.approx(0.030)
    assert rail.z_m.max() == pytest.approx(0.0)  # z down in the file: the top is the highest
    assert rail.z_m[0] < 0.0
    # a circle of 300 mm read back: the spline's curvature at the centre (points every 1 mm)
    assert 1.0 / float(rail.convexity(0.0)) == pytest.approx(0.300, rel=1e-3)


def test_simpack_reader_applies_mirror_and_units(tmp_path):
    points = _circle_points()
    body = "".join(f"{-y / 1000:.9e}  {z / 1000:.9e}\n" for y, z in points)
    text = (
        "  header.begin\n    version = 1\n    type = 0  ! rail\n  header.end\n"
        "  spline.begin\n    mirror.y = 1\n    units.len.f = 1.0 ! metres\n"
        "    point.begin\n" + body + "    point.end\n  spline.end\n"
    )
    rail = read_profile(_write(tmp_path, "r.prr", text), "rail")
    assert rail.s_m[0] == pytest.approx(-0.030)
    assert rail.z_m.max() == pytest.approx(0.0, abs=1e-12)
    with pytest.raises(CaseError, match="header type = 0"):
        read_profile(_write(tmp_path, "r.prw", text), "wheel")


@pytest.mark.parametrize(
    "points, message",
    [
        (_circle_points(n=MIN_POINTS - 1), "expected at least"),
        (_circle_points() / 1000.0, "are they in metres"),
        (np.r_[_circle_points()[:30], [[-5.0, 0.5]], _circle_points()[31:]], "goes back to"),
        (np.r_[_circle_points()[:30], _circle_points()[29:30], _circle_points()[31:]], "repeats"),
    ],
)
def test_bad_files_name_file_line_and_fault(tmp_path, points, message):
    path = _write(tmp_path, "bad.txt", _text_file(points))
    with pytest.raises(CaseError, match=message) as error:
        read_profile(path, "rail", "track.rail_profile")
    assert "track.rail_profile" in str(error.value) and "bad.txt" in str(error.value)


def test_self_intersection_is_named(tmp_path):
    # a bow tie: the curve crosses itself between two segments
    y = np.r_[np.linspace(0.0, 20.0, 8), np.linspace(20.0, 0.0, 8)[1:], [10.0]]
    z = np.r_[np.zeros(8), np.linspace(0.0, 5.0, 8)[1:], [-3.0]]
    path = _write(tmp_path, "bow.txt", _text_file(np.c_[y, z]))
    with pytest.raises(CaseError, match="intersects itself.*line"):
        read_profile(path, "rail")


def test_garbage_line_is_named(tmp_path):
    text = _text_file(_circle_points()).replace("\n", "\nnot numbers here\n", 3).split("\n")
    path = _write(tmp_path, "g.txt", "\n".join(text))
    with pytest.raises(CaseError, match=r"line 2: 'not numbers here'"):
        read_profile(path, "rail")


@settings(max_examples=40, deadline=None)
@given(
    radius_mm=st.floats(20.0, 1000.0),
    n=st.integers(MIN_POINTS, 300),
    reverse=st.booleans(),
    separator=st.sampled_from([" ", "\t", ", ", ";"]),
)
def test_text_reader_property(tmp_path_factory, radius_mm, n, reverse, separator):
    # any monotone sampling, in either direction and with any separator, reads back to the same
    # points in metres with z turned up
    points = _circle_points(radius_mm, min(15.0, 0.9 * radius_mm), n)
    rows = points[::-1] if reverse else points
    text = "".join(f"{float(y)!r}{separator}{float(z)!r}\n" for y, z in rows)
    path = tmp_path_factory.mktemp("p") / "p.txt"
    path.write_text(text)
    rail = read_profile(path, "rail")
    np.testing.assert_allclose(rail.s_m, points[:, 0] * 1e-3, rtol=0, atol=1e-15)
    np.testing.assert_allclose(rail.z_m, -points[:, 1] * 1e-3, rtol=0, atol=1e-15)


@settings(max_examples=40, deadline=None)
@given(
    y=st.lists(st.floats(-80.0, 80.0, allow_nan=False), min_size=0, max_size=40),
)
def test_text_reader_never_crashes(tmp_path_factory, y):
    # any point list is read or refused with a CaseError, never another exception
    z = [math.sin(v) for v in y]
    path = tmp_path_factory.mktemp("q") / "q.txt"
    path.write_text(_text_file(zip(y, z)))
    try:
        profile = read_profile(path, "wheel")
    except CaseError:
        return
    assert np.all(np.diff(profile.s_m) > 0)


# --- the keys ----------------------------------------------------------------------------------
# each key alone, and the profile it still needs
PROFILE_CASES = [
    ({"vehicle": {"wheel_profile": "S1002"}}, "track.rail_profile"),
    ({"track": {"rail_profile": ["60E1", "60E1"]}}, "vehicle.wheel_profile"),
    ({"track": {"rail_inclination": "1:20"}}, "vehicle.wheel_profile"),
    ({"track": {"gauge_m": 1.435}}, "vehicle.wheel_profile"),
    ({"vehicle": {"flange_back_distance_m": 1.36}}, "vehicle.wheel_profile"),
]


@pytest.mark.parametrize("user, missing", PROFILE_CASES)
def test_the_dynamic_model_needs_both_profiles(user, missing):
    # a placing key or one profile alone would give a run that looks as if it used them
    case = resolve_case(user)
    with pytest.raises(CaseError, match=rf"{missing} is missing: the dynamic model"):
        build_model(case)


def test_the_dynamic_model_needs_a_rigid_wheelset_with_profiles():
    from railcyc.case.checks import UnusedKeyWarning

    with pytest.warns(UnusedKeyWarning, match="vehicle.wheel_profile is not used"):
        case = resolve_case(
            {
                "vehicle": {"model": "quarter_car", "wheel_profile": "S1002"},
                "track": {"rail_profile": "60E1"},
            }
        )
    with pytest.raises(CaseError, match="vehicle.model = 'quarter_car': the dynamic model"):
        build_model(case)


def test_run_command_refuses_half_profiles_before_any_work(tmp_path, capsys):
    case = tmp_path / "c.toml"
    case.write_text('[vehicle]\nwheel_profile = "S1002"\n')
    out = tmp_path / "out"
    assert main(["run", str(case), "--out", str(out)]) == 2
    assert "track.rail_profile is missing" in capsys.readouterr().err
    assert not out.exists()


def test_profile_key_values_are_checked():
    with pytest.raises(CaseError, match="track.rail_inclination = '1:30'"):
        resolve_case({"track": {"rail_inclination": "1:30"}})
    with pytest.raises(CaseError, match="track.gauge_m = 1435"):
        resolve_case({"track": {"gauge_m": 1435}})


@pytest.mark.parametrize(
    "command",
    [
        ["modes", "CASE"],
        ["receptance", "CASE", "--out", "OUT"],
        ["corrugation", "CASE", "--out", "OUT"],
        ["settlement", "CASE", "--out", "OUT"],
        ["zones", "CASE", "--out", "OUT"],
    ],
)
def test_every_command_but_run_refuses_profile_keys(tmp_path, capsys, command):
    case = tmp_path / "c.toml"
    case.write_text(
        '[track]\nrail_profile = "60E1"\n[[excitation.rail]]\nkind = "harmonic"\n'
        "amplitude_m = 1e-6\n"
    )
    out = tmp_path / "out"
    args = [str(case) if a == "CASE" else str(out) if a == "OUT" else a for a in command]
    assert main(args) == 2
    err = capsys.readouterr().err
    assert "track.rail_profile = '60E1'" in err and "only `railcyc run`" in err
    assert not out.exists()  # refused before any folder is made


def test_a_sweep_refuses_half_profiles_before_running(tmp_path, capsys):
    # a sweep's base with one profile: refused with the missing key named before any case runs
    (tmp_path / "base.toml").write_text('[track]\nrail_profile = "60E1"\n')
    sweep = tmp_path / "sweep.toml"
    sweep.write_text(
        'base = "base.toml"\nduration_s = 0.001\n[grid]\n"vehicle.axle_load_n" = [1.0e5]\n'
    )
    out = tmp_path / "out"
    assert main(["sweep", str(sweep), "--out", str(out), "--workers", "1", "--no-progress"]) == 2
    assert "vehicle.wheel_profile is missing" in capsys.readouterr().err
    assert not out.exists()


def _prw_text(points_m, settings: dict, kind: str) -> str:
    # laid out as the Manchester benchmark's files are: the spline block names its original
    # data file and gives that file's own ``type`` (0), whatever the header's
    lines = "".join(f"  {y:.12e}  {z:.12e}\n" for y, z in points_m)
    keys = "".join(f"    {k} = {v!r}\n" for k, v in settings.items())
    return (
        "! a profile\n  header.begin\n    version = 1\n"
        f"    type = {1 if kind == 'wheel' else 0}   ! 0=rail profile, 1=wheel profile\n"
        "  header.end\n  spline.begin\n"
        "    file = 'data.txt'   ! Original data file\n"
        "    comment = 'a = b, for the tests'\n"
        "    type = 0   ! Original data file type\n"
        + keys
        + "    point.begin\n"
        + lines
        + "    point.end\n  spline.end\n"
    )


def test_s1002_as_a_simpack_file_reads_back(tmp_path):
    # the file's own frame: y = -S (flange to positive y), data in m, listed from the field
    # side; mirror.y, inversion and the length unit bring it back to S1002's own
    s_mm = np.linspace(-70.0, 60.0, 1301)
    data = np.c_[-s_mm, s1002_height_mm(s_mm)][::-1] / 1000.0
    text = _prw_text(data, {"mirror.y": 1, "inversion": 1, "units.len.f": 1.0}, "wheel")
    wheel = read_profile(_write(tmp_path, "s1002.prw", text), "wheel")
    built = built_in_profile("S1002", "wheel")
    probe = np.linspace(-0.069, 0.059, 500)
    # a spline through points every 0.1 mm against one every 0.02 mm: they part most where the
    # curvature steps between sections (a 0.02 /mm step over 0.1 mm: a few 1e-7 m)
    np.testing.assert_allclose(wheel.height(probe), built.height(probe), atol=5e-7)


@settings(max_examples=40, deadline=None)
@given(
    shift=st.tuples(st.floats(-20.0, 20.0), st.floats(-5.0, 5.0)),
    angle=st.floats(-0.05, 0.05),
    mirror=st.booleans(),
    invert=st.booleans(),
    metres=st.booleans(),
)
def test_simpack_settings_property(tmp_path_factory, shift, angle, mirror, invert, metres):
    # whatever the processing settings, the points read are the data shifted, rotated about the
    # origin, mirrored and put in order, in the file's unit: the format's order of operations
    base = _circle_points(80.0, 30.0, 121)
    factor = 1.0 if metres else 1000.0
    data = base * factor / 1000.0
    settings_ = {
        "shift.y": shift[0] * factor / 1000.0,
        "shift.z": shift[1] * factor / 1000.0,
        "rotate": angle,
        "mirror.y": int(mirror),
        "inversion": int(invert),
        "units.len.f": factor,
    }
    path = tmp_path_factory.mktemp("s") / "r.prr"
    path.write_text(_prw_text(data, settings_, "rail"))
    rail = read_profile(path, "rail")
    expected = base + np.array(shift)
    c, s = math.cos(angle), math.sin(angle)
    expected = expected @ np.array([[c, s], [-s, c]])
    if mirror:
        expected[:, 0] = -expected[:, 0]
    expected = expected[np.argsort(expected[:, 0])]
    np.testing.assert_allclose(rail.s_m, expected[:, 0] * 1e-3, atol=1e-12)
    np.testing.assert_allclose(rail.z_m, -expected[:, 1] * 1e-3, atol=1e-12)
