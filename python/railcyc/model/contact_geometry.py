"""Contact geometry of a rigid wheelset on two rigid rails, tabulated over its lateral
displacement (docs/wheel-rail-geometry.md).

Frames: the track's ``y`` to the left, ``z`` up; each side is worked in its own coordinates,
``u`` toward its field side (``u = y`` on the left, ``u = -y`` on the right).  A wheelset
displaced by ``y_w`` (to the left) and rolled by ``phi`` (left side up) is lowered vertically
onto the rails; the gap of each wheel is the vertical distance between its surface and the rail
below, and its contact point is where that gap is least.  With the roll solved both wheels
touch; with the roll held at zero each wheel is lowered on its own.

A second contact (on the flange) is the least gap of the wheel's surface more than
``SECOND_CONTACT_SEPARATION_M`` from the first point and behind a rise of the gap; its gap is
tabulated (zero: two-point contact).

The principal curvatures at a contact give the Hertz constant and the semi-axes by
``railcyc.model.contact.hertz`` (the kernel's formulas, docs/contact.md): a wheel of radius
``1 / k_rolling`` on a crown of radius ``1 / (k_wheel + k_rail)`` across, the semi-axes at the
``reference_normal_force_n`` (they grow as its cube root); where the lateral curvatures add up
to zero or less (a conformal contact) Hertz's theory does not apply and they are NaN.

The table is computed on a grid of ``y_w`` and every jump of a contact point is then bracketed
by bisection to ``JUMP_RESOLUTION_M``: both sides of the jump are rows, and nothing between them
is smoothed.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Optional

import numpy as np
from scipy.interpolate import CubicSpline
from scipy.optimize import brentq, minimize_scalar

from ..errors import CaseError
from .contact import hertz
from .transverse_profiles import (
    TAPING_LINE_FROM_BACK_M,
    TransverseProfile,
    built_in_profile,
    read_profile,
)

__all__ = [
    "INCLINATIONS",
    "PER_WHEEL",
    "GAUGE_DEPTH_M",
    "Wheelset",
    "case_wheelsets",
    "contact_table",
    "kernel_geometry_spec",
    "equivalent_conicity",
    "flange_contact_onset_m",
    "FLANGE_CONTACT_ANGLE_RAD",
    "TABLE_COLUMNS",
]

#: ``track.rail_inclination``: the rail's lean toward the track centre, as a slope.
INCLINATIONS = {"1:20": 1.0 / 20.0, "1:40": 1.0 / 40.0, "none": 0.0}
#: The gauge is measured this far below the top of rail.
GAUGE_DEPTH_M = 0.014
#: A second contact lies at least this far (on the wheel) from the first.
SECOND_CONTACT_SEPARATION_M = 0.002
#: A contact point that moves on the wheel by more than ``JUMP_STEP_M + JUMP_RATE dy`` while the
#: wheelset moves by ``dy`` may have jumped: the interval is halved until it is a jump
#: ``JUMP_RESOLUTION_M`` wide or moves less (on S1002 and 60E1 the point moves up to about 10 mm
#: per mm of displacement between its jumps).
JUMP_STEP_M = 1.0e-5
JUMP_RATE = 20.0
#: A jump is bracketed to this width in the wheelset's displacement.
JUMP_RESOLUTION_M = 1.0e-7
#: The rail heads are resampled at this spacing once inclined.
RAIL_SPACING_M = 1.0e-5
#: The roll angle is sought within +- this (a wheelset in flange contact rolls by ~0.01 rad).
MAX_ROLL_RAD = 0.05
#: Flange contact: the contact angle of a wheel above this (the flank of its flange).
FLANGE_CONTACT_ANGLE_RAD = math.radians(45.0)

#: The columns of a table for the wheelset ...
TABLE_COLUMNS = (
    "lateral_displacement_m",
    "roll_rad",
    "rolling_radius_difference_m",
)
#: ... and for each wheel, with the suffix ``_left`` or ``_right`` (docs/wheel-rail-geometry.md,
#: "The tables", says what each is).
PER_WHEEL = (
    "axle_height_m",
    "wheel_contact_m",
    "rail_contact_m",
    "contact_y_m",
    "contact_z_m",
    "rolling_radius_m",
    "contact_angle_rad",
    "wheel_curvature_lateral_per_m",
    "rail_curvature_lateral_per_m",
    "wheel_curvature_rolling_per_m",
    "hertz_constant_n_per_m1_5",
    "semi_axis_rolling_m",
    "semi_axis_lateral_m",
    "second_gap_m",
    "second_wheel_contact_m",
    "second_rail_contact_m",
    "second_contact_angle_rad",
    "second_rolling_radius_m",
    "second_contact_y_m",
    "second_contact_z_m",
    "second_hertz_constant_n_per_m1_5",
    "second_semi_axis_rolling_m",
    "second_semi_axis_lateral_m",
)


@dataclass
class _Side:
    """One wheel over its rail, in the side's coordinates (``u`` to the field side)."""

    sign: int  # +1 left, -1 right
    wheel: TransverseProfile
    rail: TransverseProfile
    rail_graph: CubicSpline  # rail height over u (inclined and placed)
    rail_u_range: tuple[float, float]
    rail_shift: tuple[float, float]  # (u, z) of the inclined rail's own origin
    inclination: float  # rad
    taping_u_m: float  # the taping line's distance from the wheelset centre
    radius_m: float
    wheel_samples: np.ndarray = field(default_factory=lambda: np.zeros(0))
    wheel_radius_at_taping: float = 0.0  # the wheel profile's height at its taping line

    def wheel_points(self, s, y_w: float, phi: float):
        """(u, z) of wheel parameters ``s`` (z at zero axle height)."""
        s = np.asarray(s, dtype=float)
        zw = -self.radius_m + self.wheel.spline(s) - self.wheel_radius_at_taping
        lever = self.taping_u_m + s
        u = self.sign * y_w + lever * math.cos(phi) - self.sign * zw * math.sin(phi)
        z = self.sign * lever * math.sin(phi) + zw * math.cos(phi)
        return u, z

    def gaps(self, s, y_w: float, phi: float):
        u, z = self.wheel_points(s, y_w, phi)
        lo, hi = self.rail_u_range
        rail = np.where((u >= lo) & (u <= hi), self.rail_graph(np.clip(u, lo, hi)), np.nan)
        return z - rail, u

    def lowest(self, y_w: float, phi: float) -> tuple[float, float, np.ndarray]:
        """(least gap, its wheel parameter, the sampled gaps) at zero axle height."""
        g, _ = self.gaps(self.wheel_samples, y_w, phi)
        g = np.where(np.isfinite(g), g, np.inf)
        i = int(np.argmin(g))
        if not np.isfinite(g[i]):
            raise CaseError(
                f"y_w = {y_w:g} m: the wheel is not above its rail: expected a lateral range "
                "within the rail head"
            )
        s_best, g_best = self._refine(i, y_w, phi)
        return g_best, s_best, g

    def _refine(self, i: int, y_w: float, phi: float) -> tuple[float, float]:
        samples = self.wheel_samples
        lo = samples[max(i - 1, 0)]
        hi = samples[min(i + 1, samples.size - 1)]

        def gap(s: float) -> float:
            value = float(self.gaps(np.array([s]), y_w, phi)[0][0])
            return value if math.isfinite(value) else math.inf

        if hi <= lo:
            return float(samples[i]), gap(float(samples[i]))
        found = minimize_scalar(gap, bounds=(lo, hi), method="bounded", options={"xatol": 1e-10})
        return float(found.x), float(found.fun)


def _rail_graph(rail: TransverseProfile, inclination: float, gauge_half_m: float):
    """The inclined rail as a height over ``u``, placed: its top at ``z = 0`` and its gauge
    point (``GAUGE_DEPTH_M`` below the top, on the inner side) at ``u = gauge_half_m``."""
    s = np.arange(rail.s_m[0], rail.s_m[-1], RAIL_SPACING_M)
    z = rail.spline(s)
    c, sn = math.cos(inclination), math.sin(inclination)
    u, h = s * c - z * sn, s * sn + z * c
    top = int(np.argmax(h))
    left = top
    while left > 0 and u[left - 1] < u[left]:
        left -= 1
    right = top
    while right < u.size - 1 and u[right + 1] > u[right]:
        right += 1
    u, h = u[left : right + 1], h[left : right + 1]
    top -= left
    h_top = h[top]
    inner = h[: top + 1] - h_top + GAUGE_DEPTH_M
    below = np.nonzero(inner < 0.0)[0]
    if below.size == 0:
        raise CaseError(
            f"rail profile {rail.name!r}: its gauge side does not reach {GAUGE_DEPTH_M * 1e3:g} "
            "mm below the top of rail (once inclined): expected a head that does, to measure "
            "the gauge"
        )
    k = int(below[-1])
    frac = -inner[k] / (inner[k + 1] - inner[k])
    gauge_u = u[k] + frac * (u[k + 1] - u[k])
    du, dz = gauge_half_m - gauge_u, -h_top
    return CubicSpline(u + du, h + dz), (float(u[0] + du), float(u[-1] + du)), (du, dz)


@dataclass
class Wheelset:
    """A rigid wheelset over two rails: the four profiles, the rolling radius at the taping
    lines, the flange-back distance, the gauge (14 mm below the top of rail) and the rails'
    inclination (``"1:20"``, ``"1:40"`` or ``"none"``), the steel's elasticity and the normal
    force of the Hertz semi-axes; ``wheel_spacing_m`` samples the wheels for the contact search.
    ``contact_table(wheelset)`` tabulates it."""

    wheel_left: TransverseProfile
    wheel_right: TransverseProfile
    rail_left: TransverseProfile
    rail_right: TransverseProfile
    wheel_radius_m: float
    flange_back_distance_m: float = 1.360
    gauge_m: float = 1.435
    inclination: str = "1:40"
    youngs_modulus_pa: float = 2.1e11
    poisson_ratio: float = 0.3
    reference_normal_force_n: float = 1.0e5
    wheel_spacing_m: float = 2.0e-5
    sides: list = field(init=False, repr=False)

    def __post_init__(self) -> None:
        if self.inclination not in INCLINATIONS:
            raise CaseError(
                f"track.rail_inclination = {self.inclination!r}: expected one of "
                f"{', '.join(map(repr, INCLINATIONS))}"
            )
        angle = math.atan(INCLINATIONS[self.inclination])
        taping = self.flange_back_distance_m / 2.0 + TAPING_LINE_FROM_BACK_M
        self.sides = []
        for sign, wheel, rail in (
            (1, self.wheel_left, self.rail_left),
            (-1, self.wheel_right, self.rail_right),
        ):
            if not wheel.s_m[0] <= 0.0 <= wheel.s_m[-1]:
                raise CaseError(
                    f"wheel profile {wheel.name!r}: spans {wheel.s_m[0] * 1e3:.6g} to "
                    f"{wheel.s_m[-1] * 1e3:.6g} mm: expected its taping line, 0, inside"
                )
            graph, u_range, shift = _rail_graph(rail, angle, self.gauge_m / 2.0)
            side = _Side(
                sign, wheel, rail, graph, u_range, shift, angle, taping, self.wheel_radius_m
            )
            n = max(int(round((wheel.s_m[-1] - wheel.s_m[0]) / self.wheel_spacing_m)), 10)
            side.wheel_samples = np.linspace(wheel.s_m[0], wheel.s_m[-1], n + 1)
            side.wheel_radius_at_taping = float(wheel.spline(0.0))
            self.sides.append(side)

    def _state(self, y_w: float, phi: Optional[float]) -> dict:
        """The contact state at displacement ``y_w``: ``phi`` given, or ``None`` to solve it."""
        left, right = self.sides
        if phi is None:

            def mismatch(p: float) -> float:
                return left.lowest(y_w, p)[0] - right.lowest(y_w, p)[0]

            low, high = -MAX_ROLL_RAD, MAX_ROLL_RAD
            if mismatch(low) * mismatch(high) > 0.0:
                raise CaseError(
                    f"lateral displacement {y_w:g} m: no roll within +-{MAX_ROLL_RAD:g} rad "
                    "puts both wheels on their rails: expected a smaller lateral range"
                )
            phi = float(brentq(mismatch, low, high, xtol=1e-12))
        row: dict = {"lateral_displacement_m": y_w, "roll_rad": phi}
        for side, name in ((left, "left"), (right, "right")):
            gap, s_c, gaps = side.lowest(y_w, phi)
            row.update(
                {f"{k}_{name}": v for k, v in self._wheel(side, y_w, phi, gap, s_c, gaps).items()}
            )
        row["rolling_radius_difference_m"] = (
            row["rolling_radius_m_left"] - row["rolling_radius_m_right"]
        )
        return row

    def _point(self, side: _Side, y_w: float, phi: float, s_c: float) -> dict:
        u, _ = side.wheel_points(np.array([s_c]), y_w, phi)
        u_c = float(u[0])
        slope = float(side.rail_graph(u_c, 1))
        # back to the rail's own profile coordinate
        c, sn = math.cos(side.inclination), math.sin(side.inclination)
        du, dz = side.rail_shift
        uu, hh = u_c - du, float(side.rail_graph(u_c)) - dz
        s_rail = uu * c + hh * sn
        radius = side.radius_m - float(side.wheel.spline(s_c)) + side.wheel_radius_at_taping
        return {
            "wheel_contact_m": s_c,
            "rail_contact_m": s_rail,
            "contact_y_m": side.sign * u_c,
            "contact_z_m": float(side.rail_graph(u_c)),
            "rolling_radius_m": radius,
            "contact_angle_rad": math.atan(slope),
        }

    def _wheel(self, side, y_w, phi, gap, s_c, gaps) -> dict:
        out = {"axle_height_m": -gap}
        point = self._point(side, y_w, phi, s_c)
        out.update(point)
        curvatures = self._curvatures(side, s_c, point)
        out.update(
            wheel_curvature_lateral_per_m=curvatures[1],
            rail_curvature_lateral_per_m=curvatures[2],
            wheel_curvature_rolling_per_m=curvatures[0],
        )
        out.update(self._hertz(curvatures[0], curvatures[1] + curvatures[2]))
        out.update(self._second(side, y_w, phi, gap, s_c, gaps))
        return out

    @staticmethod
    def _curvatures(side: _Side, s_c: float, point: dict) -> tuple[float, float, float]:
        """The wheel's rolling curvature and the wheel's and rail's lateral convexities at the
        contact ``point`` (wheel parameter ``s_c``)."""
        wheel_slope = float(side.wheel.spline(s_c, 1))
        k_roll = math.cos(math.atan(wheel_slope)) / point["rolling_radius_m"]
        k_wheel = float(side.wheel.convexity(s_c))
        k_rail = float(side.rail.convexity(point["rail_contact_m"]))
        return k_roll, k_wheel, k_rail

    def _hertz(self, k_roll: float, k_lateral: float) -> dict:
        nan = {
            "hertz_constant_n_per_m1_5": math.nan,
            "semi_axis_rolling_m": math.nan,
            "semi_axis_lateral_m": math.nan,
        }
        if not (k_roll > 0.0 and k_lateral > 0.0):
            return nan  # conformal or concave: Hertz's theory does not apply
        try:
            h = hertz(
                wheel_radius_m=1.0 / k_roll,
                crown_radius_m=1.0 / k_lateral,
                youngs_modulus_pa=self.youngs_modulus_pa,
                poisson_ratio=self.poisson_ratio,
                normal_force_n=self.reference_normal_force_n,
            )
        except CaseError:
            return nan
        return {k: h[k] for k in nan}

    def _second(self, side, y_w, phi, gap, s_c, gaps) -> dict:
        out = {
            "second_gap_m": math.nan,
            "second_wheel_contact_m": math.nan,
            "second_rail_contact_m": math.nan,
            "second_contact_angle_rad": math.nan,
            "second_rolling_radius_m": math.nan,
            "second_contact_y_m": math.nan,
            "second_contact_z_m": math.nan,
            "second_hertz_constant_n_per_m1_5": math.nan,
            "second_semi_axis_rolling_m": math.nan,
            "second_semi_axis_lateral_m": math.nan,
        }
        s = side.wheel_samples
        g = gaps
        interior = (g[1:-1] <= g[:-2]) & (g[1:-1] <= g[2:]) & np.isfinite(g[1:-1])
        candidates = np.nonzero(interior)[0] + 1
        far = np.abs(s[candidates] - s_c) > SECOND_CONTACT_SEPARATION_M
        best = None
        for i in candidates[far][np.argsort(g[candidates[far]])]:
            between = g[min(i, np.searchsorted(s, s_c)) : max(i, np.searchsorted(s, s_c)) + 1]
            if between.size and np.nanmax(between) > g[i] + 1e-7:
                best = int(i)
                break
        if best is None:
            return out
        s2, g2 = side._refine(best, y_w, phi)
        point = self._point(side, y_w, phi, s2)
        out.update(
            second_gap_m=g2 - gap,
            second_wheel_contact_m=s2,
            second_rail_contact_m=point["rail_contact_m"],
            second_contact_angle_rad=point["contact_angle_rad"],
            second_rolling_radius_m=point["rolling_radius_m"],
            second_contact_y_m=point["contact_y_m"],
            second_contact_z_m=point["contact_z_m"],
        )
        k_roll, k_wheel, k_rail = self._curvatures(side, s2, point)
        out.update({f"second_{k}": v for k, v in self._hertz(k_roll, k_wheel + k_rail).items()})
        return out


def contact_table(
    wheelset: Wheelset,
    lateral_range_m: float = 0.010,
    step_m: float = 5.0e-5,
    solve_roll: bool = True,
) -> dict:
    """The contact geometry over ``y_w`` from ``-lateral_range_m`` to ``+lateral_range_m``
    every ``step_m``, each jump of a contact point bracketed by two rows
    ``JUMP_RESOLUTION_M`` apart.  Returns a dict of arrays, the columns of
    ``TABLE_COLUMNS`` and of ``PER_WHEEL`` with ``_left``/``_right``."""
    if not (lateral_range_m > 0 and 0 < step_m <= lateral_range_m):
        raise CaseError(
            f"lateral range {lateral_range_m!r} m and step {step_m!r} m: expected 0 < step <= range"
        )
    n = int(round(lateral_range_m / step_m))
    grid = np.linspace(-n * step_m, n * step_m, 2 * n + 1)
    roll = None if solve_roll else 0.0
    rows = [wheelset._state(float(y), roll) for y in grid]
    out_rows = [rows[0]]
    for a, b in zip(rows[:-1], rows[1:]):
        out_rows.extend(_inner(wheelset, a, b, roll))
        out_rows.append(b)
    keys = [*TABLE_COLUMNS, *(f"{k}_{w}" for w in ("left", "right") for k in PER_WHEEL)]
    return {k: np.array([r[k] for r in out_rows]) for k in keys}


def _jumped(a: dict, b: dict) -> bool:
    """Whether a contact point moved between rows ``a`` and ``b`` by more than a continuous
    motion would: ``JUMP_STEP_M`` plus ``JUMP_RATE`` times the change of displacement."""
    dy = abs(b["lateral_displacement_m"] - a["lateral_displacement_m"])
    return any(
        abs(a[f"{c}_{w}"] - b[f"{c}_{w}"]) > JUMP_STEP_M + JUMP_RATE * dy
        for w in ("left", "right")
        for c in ("wheel_contact_m",)
    )


def _bracket_jumps(wheelset: Wheelset, a: dict, b: dict, roll) -> list:
    """Rows between ``a`` and ``b`` that bracket each jump of a contact point to
    ``JUMP_RESOLUTION_M`` (both sides of the jump, nothing between), by bisection into every
    half that still moved faster than a continuous motion."""
    if not _jumped(a, b):
        return []
    if b["lateral_displacement_m"] - a["lateral_displacement_m"] <= JUMP_RESOLUTION_M:
        return [a, b]
    mid = wheelset._state(0.5 * (a["lateral_displacement_m"] + b["lateral_displacement_m"]), roll)
    rows = _bracket_jumps(wheelset, a, mid, roll) + _bracket_jumps(wheelset, mid, b, roll)
    return rows


def _inner(wheelset: Wheelset, a: dict, b: dict, roll) -> list:
    """The rows that bracket the jumps between grid rows ``a`` and ``b``, without them."""
    rows, seen = [], set()
    for row in _bracket_jumps(wheelset, a, b, roll):
        y = row["lateral_displacement_m"]
        if row is not a and row is not b and y not in seen:
            seen.add(y)
            rows.append(row)
    return rows


def equivalent_conicity(table: dict, amplitude_m: float, samples: int = 20000) -> float:
    """Equivalent conicity by harmonic linearisation (EN 15302): the first harmonic of the
    rolling-radius difference over ``y = A sin t``, over ``2 A``:
    ``gamma_e = (1 / (2 pi A)) int_0^2pi dr(A sin t) sin t dt``."""
    y = table["lateral_displacement_m"]
    if amplitude_m <= 0 or amplitude_m > max(-y[0], y[-1]) + 1e-12:
        raise CaseError(
            f"amplitude {amplitude_m!r} m: expected > 0 and within the table's lateral range "
            f"{min(-y[0], y[-1]):g} m"
        )
    t = (np.arange(samples) + 0.5) * (2.0 * math.pi / samples)
    dr = np.interp(amplitude_m * np.sin(t), y, table["rolling_radius_difference_m"])
    return float(np.mean(dr * np.sin(t)) / amplitude_m)


def flange_contact_onset_m(table: dict) -> dict:
    """The least displacement to each side at which the leading wheel's contact angle exceeds
    ``FLANGE_CONTACT_ANGLE_RAD`` (None: not within the table)."""
    y = table["lateral_displacement_m"]
    out: dict = {}
    for name, side, sign in (("left", "left", 1.0), ("right", "right", -1.0)):
        angle = table[f"contact_angle_rad_{side}"]
        hit = np.nonzero((sign * y > 0) & (angle > FLANGE_CONTACT_ANGLE_RAD))[0]
        out[f"toward_{name}_m"] = float(abs(y[hit]).min()) if hit.size else None
    return out


#: Wheels per vehicle model that has wheelsets.
_WHEELS = {"wheelset": 2, "bogie": 4, "car": 8}


def _profile(value: str, kind: str, key: str) -> TransverseProfile:
    if value in ("S1002", "60E1"):
        return built_in_profile(value, kind)
    return read_profile(value, kind, key)


def _listed(value, count: int, key: str) -> list:
    if isinstance(value, str):
        return [value] * count
    if not isinstance(value, list) or len(value) != count:
        raise CaseError(
            f"{key} = {value!r}: expected one profile, or a list of {count} (one per "
            f"{'wheel' if 'wheel' in key else 'rail'})"
        )
    return list(value)


def case_wheelsets(case: dict, what: str = "railcyc geometry") -> list[Wheelset]:
    """The wheelsets of a resolved case with profile keys, wheel ``2k`` left and ``2k + 1``
    right of wheelset ``k`` (the kernel's order); ``what`` names the command in the errors."""
    vehicle, track = case["vehicle"], case["track"]
    model = vehicle["model"]
    if model not in _WHEELS:
        raise CaseError(
            f"vehicle.model = {model!r}: {what} needs a rigid wheelset with the wheel and rail "
            "profiles: expected "
            "one of 'wheelset', 'bogie', 'car'"
        )
    if track["rails"] != 2:
        raise CaseError(f"track.rails = {track['rails']}: {what} needs two rails with the profiles")
    for table, key in (("vehicle", "wheel_profile"), ("track", "rail_profile")):
        if case[table].get(key) is None:
            raise CaseError(
                f"{table}.{key} is missing: {what} needs the wheels' and the rails' "
                'profiles (built in: vehicle.wheel_profile = "S1002", track.rail_profile = '
                '"60E1")'
            )
    wheels = _listed(vehicle["wheel_profile"], _WHEELS[model], "vehicle.wheel_profile")
    rails = _listed(track["rail_profile"], 2, "track.rail_profile")
    rail_shapes = [_profile(r, "rail", "track.rail_profile") for r in rails]
    cache: dict = {}
    out = []
    for k in range(len(wheels) // 2):
        shapes = []
        for name in wheels[2 * k : 2 * k + 2]:
            if name not in cache:
                cache[name] = _profile(name, "wheel", "vehicle.wheel_profile")
            shapes.append(cache[name])
        out.append(
            Wheelset(
                shapes[0],
                shapes[1],
                rail_shapes[0],
                rail_shapes[1],
                wheel_radius_m=vehicle["wheel_radius_m"],
                flange_back_distance_m=vehicle.get("flange_back_distance_m") or 1.360,
                gauge_m=track.get("gauge_m") or 1.435,
                inclination=track.get("rail_inclination") or "1:40",
                youngs_modulus_pa=case["rail"]["youngs_modulus_pa"],
                poisson_ratio=case["rail"]["poisson_ratio"],
                reference_normal_force_n=vehicle["axle_load_n"] / 2.0,
            )
        )
    return out


#: The kernel's tables span the wheel's lateral position relative to its rail by this either
#: side, every ``KERNEL_STEP_M`` (jumps bracketed as in ``contact_table``).
KERNEL_RANGE_M = 0.010
KERNEL_STEP_M = 1.0e-4


def _filled(values: np.ndarray) -> np.ndarray:
    """``values`` with every NaN row (a conformal contact, where Hertz's theory does not apply)
    given the value of the nearest row where it does (docs/wheel-rail-geometry.md)."""
    good = np.flatnonzero(np.isfinite(values))
    if good.size == 0:
        raise CaseError(
            "contact geometry: no row of the table has a Hertz contact (every one is conformal): "
            "expected profiles whose lateral curvatures add up to more than zero somewhere"
        )
    rows = np.arange(values.size)
    nearest = good[np.abs(rows[:, None] - good[None, :]).argmin(axis=1)]
    return values[nearest]


def kernel_geometry_spec(
    wheelset: Wheelset, lateral_range_m: float = KERNEL_RANGE_M, step_m: float = KERNEL_STEP_M
) -> list:
    """What the kernel takes for the two wheels of ``wheelset`` (left, then right): each wheel's
    table over its lateral position relative to its rail head, with the roll held at zero (each
    wheel then touches on its own, so a row depends on that wheel and rail alone), in the track
    frame (docs/wheel-rail-geometry.md, "In the dynamic model")."""
    table = contact_table(wheelset, lateral_range_m, step_m, solve_roll=False)
    y = table["lateral_displacement_m"]
    centre = int(np.argmin(np.abs(y)))
    reference_radius = 0.5 * sum(
        float(np.interp(0.0, y, table[f"rolling_radius_m_{w}"])) for w in ("left", "right")
    )
    out = []
    for name, sign in (("left", 1.0), ("right", -1.0)):
        col = {k: table[f"{k}_{name}"] for k in PER_WHEEL}
        moved = np.abs(np.diff(col["wheel_contact_m"]))
        jumps = np.flatnonzero(moved > JUMP_STEP_M + JUMP_RATE * np.diff(y))
        height = col["axle_height_m"]
        out.append(
            {
                "side": sign,
                "lateral_m": np.ascontiguousarray(y),
                "rail_lateral_m": sign * col["rail_contact_m"],
                "height_m": np.ascontiguousarray(col["contact_z_m"]),
                "wheel_lateral_m": sign * col["wheel_contact_m"],
                "rolling_radius_m": np.ascontiguousarray(col["rolling_radius_m"]),
                "contact_angle_rad": np.ascontiguousarray(col["contact_angle_rad"]),
                "lift_m": height - height[centre],
                "hertz_constant_n_per_m1_5": _filled(col["hertz_constant_n_per_m1_5"]),
                "semi_axis_rolling_m": _filled(col["semi_axis_rolling_m"]),
                "semi_axis_lateral_m": _filled(col["semi_axis_lateral_m"]),
                "jumps": [int(i) for i in jumps],
                "reference_force_n": float(wheelset.reference_normal_force_n),
                "reference_radius_m": reference_radius,
            }
        )
        second = _second_spec(col, height - height[centre], sign, y)
        if second is not None:
            out[-1]["second"] = second
    return out


def _second_spec(col: dict, lift: np.ndarray, sign: float, y: np.ndarray) -> Optional[dict]:
    """The kernel's second contact of one wheel (docs/wheel-rail-geometry.md, "In the dynamic
    model", two-point contact), row by row with its first: NaN in the rows without one; None
    where no row has one. Its lift is the first's minus its vertical gap, so its approach is the
    first's minus that gap; a conformal second contact takes the Hertz values of the nearest
    second contact that has them."""
    gap = col["second_gap_m"]
    present = np.isfinite(gap)
    if not present.any():
        return None
    hertz_keys = ("hertz_constant_n_per_m1_5", "semi_axis_rolling_m", "semi_axis_lateral_m")
    if not np.isfinite(col[f"second_{hertz_keys[0]}"][present]).any():
        return None  # every second contact conformal: none the kernel can take

    def only(values: np.ndarray) -> np.ndarray:
        return np.ascontiguousarray(np.where(present, values, np.nan))

    def hertz(key: str) -> np.ndarray:
        values = np.asarray(col[f"second_{key}"], float)
        filled = values.copy()
        filled[present] = _filled(values[present])
        return only(filled)

    wheel = col["second_wheel_contact_m"]
    moved = np.abs(np.diff(wheel))
    jumps = np.flatnonzero(
        present[:-1] & present[1:] & (moved > JUMP_STEP_M + JUMP_RATE * np.diff(y))
    )
    return {
        "rail_lateral_m": only(sign * col["second_rail_contact_m"]),
        "height_m": only(col["second_contact_z_m"]),
        "wheel_lateral_m": only(sign * wheel),
        "rolling_radius_m": only(col["second_rolling_radius_m"]),
        "contact_angle_rad": only(col["second_contact_angle_rad"]),
        "lift_m": only(lift - gap),
        **{key: hertz(key) for key in hertz_keys},
        "jumps": [int(i) for i in jumps],
    }
