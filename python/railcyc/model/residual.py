"""The residual flexibility R of a rail's truncated modes (docs/residual-flexibility.md).

A ring keeps its modes up to a cut-off (docs/model.md section 2). The modes left out answer a
load almost statically, so their part of the rail's compliance between two points is

    R(x, x') = G(x - x') - sum over the retained elastic modes of Phi_r(x) Phi_r(x')^T / omega_r^2

with ``G`` the exact static flexibility of the free ring without its rigid modes (the rigid
modes stay in the basis): a Timoshenko beam in each bending plane (both of its families) and
St Venant torsion. ``G`` is summed over every harmonic in closed form (Bernoulli polynomials),
so R is the whole tail, to every frequency, with no modal sum cut anywhere. Both terms depend
only on the distance ``d = x - x'`` between the two points, and reciprocity gives
``R(-d) = R(d)^T``.

Everything here is on one rail, in axis components ``a = (w_y, w_z, psi_x, psi_y, psi_z)``
(motion at ``x`` per axis force or moment at ``x'``), or mapped to two section points at heights
``z`` and ``z'`` with ``T(z)`` of docs/model.md section 3: ``T(z) R T(z')^T``, motion
``(u_x, u_y, u_z, theta_x, theta_y, theta_z)`` per force and moment 6-vector.

``residual_table`` tabulates R between the rail's foot (where the pads act) and head (where the
wheels act) points over a band of distances, with its slope for cubic interpolation and a taper
that ends it smoothly.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Iterable

import numpy as np

from .. import _core
from ..errors import check_finite_number
from .modal import DIRECTIONS, PSI_X, PSI_Y, PSI_Z, W_Y, W_Z, ModalBasis
from .rail import RailSection

__all__ = [
    "DIRECTION_COMPONENTS",
    "ResidualTable",
    "ring_static_flexibility",
    "retained_static_flexibility",
    "residual_flexibility",
    "section_matrix",
    "residual_table",
    "head_coupling",
    "wrap_distance",
    "residual_moment_per_force",
]

#: Axis components of each direction: bending (displacement, rotation), torsion (rotation).
DIRECTION_COMPONENTS = {"vertical": (W_Z, PSI_Y), "lateral": (W_Y, PSI_Z), "torsion": (PSI_X,)}
# the rotation component against the Timoshenko rotation Psi (docs/model.md section 2)
_ROTATION_SIGN = {"vertical": -1.0, "lateral": 1.0}


def _bernoulli_sums(theta: np.ndarray) -> dict:
    """Sums over n >= 1 at t = theta mod 2 pi, as polynomials in t on [0, 2 pi):
    s1 = sum sin(n t)/n, c2 = sum cos(n t)/n^2, s3 = sum sin(n t)/n^3, c4 = sum cos(n t)/n^4.
    At t = 0 the odd sums take their limit from t > 0 (s1 = pi / 2, the side ``d >= 0`` uses)."""
    t = np.mod(theta, 2.0 * math.pi)
    p = math.pi
    return {
        "s1": (p - t) / 2.0,
        "c2": p * p / 6.0 - p * t / 2.0 + t * t / 4.0,
        "s3": p * p * t / 6.0 - p * t * t / 4.0 + t**3 / 12.0,
        "c4": p**4 / 90.0 - p * p * t * t / 12.0 + p * t**3 / 12.0 - t**4 / 48.0,
    }


def _directions(directions: Iterable[str]) -> tuple:
    out = tuple(directions)
    for d in out:
        if d not in DIRECTIONS:
            raise ValueError(f"direction = {d!r}: expected one of {DIRECTIONS}")
    return out


def ring_static_flexibility(
    rail: RailSection,
    length_m: float,
    distance_m,
    directions: Iterable[str] = DIRECTIONS,
    slope: bool = False,
) -> np.ndarray:
    """G(d): (n, 5, 5) axis motion at ``x`` per axis force at ``x - d``, the static flexibility
    of the free ring of ``length_m`` without its rigid modes (both Timoshenko families).

    Per harmonic ``k = 2 pi n / L`` a bending plane (W, Psi) has the static stiffness
    ``[[kAG k^2, i k kAG], [-i k kAG, EI k^2 + kAG]]`` (for ``exp(i k x)``), whose inverse is
    ``[[1/(EI k^4) + 1/(kAG k^2), -i/(EI k^3)], [i/(EI k^3), 1/(EI k^2)]]``; ``n = 0`` keeps
    the uniform shear rotation ``1/kAG`` (the rigid translation is left out). Torsion:
    ``1/(GJ k^2)``, its rigid rotation left out. ``G = (1/L) sum over n != 0 of
    exp(i k d) K^-1`` (+ the n = 0 rotation), summed in closed form.

    ``slope=True`` returns ``dG/dd`` instead (at ``d = 0``, the limit from ``d > 0``).
    """
    length_m = check_finite_number("length_m", length_m, low=0.0, low_inclusive=False)
    d = np.atleast_1d(np.asarray(distance_m, dtype=float))
    s = _bernoulli_sums(2.0 * math.pi * d / length_m)
    scale = length_m / (2.0 * math.pi)
    if slope:  # d/dd = (1/scale) d/dt: c2' = -s1, s3' = c2, c4' = -s3
        s = {"c2": -s["s1"] / scale, "s3": s["c2"] / scale, "c4": -s["s3"] / scale}
    g = np.zeros(d.shape + (5, 5))
    for direction in _directions(directions):
        if direction == "torsion":
            gj = rail.shear_modulus * rail.torsion_constant_m4
            g[..., PSI_X, PSI_X] = 2.0 * s["c2"] * scale**2 / (gj * length_m)
            continue
        c = rail.bending_constants(direction)
        ei, kag = c["bending_stiffness_n_m2"], c["shear_stiffness_n"]
        w, rot = DIRECTION_COMPONENTS[direction]
        sign = _ROTATION_SIGN[direction]
        ww = 2.0 * (s["c4"] * scale**4 / ei + s["c2"] * scale**2 / kag) / length_m
        # (1/L) sum over n != 0 of exp(i n t) (-i) / (EI k^3) = (2 / L) scale^3 s3 / EI
        wpsi = 2.0 * s["s3"] * scale**3 / (ei * length_m)
        psipsi = 2.0 * s["c2"] * scale**2 / (ei * length_m)
        if not slope:
            psipsi = psipsi + 1.0 / (kag * length_m)  # n = 0: the uniform shear rotation
        g[..., w, w] = ww
        g[..., w, rot] = sign * wpsi
        g[..., rot, w] = -sign * wpsi
        g[..., rot, rot] = psipsi
    return g


def _retained_and_slope(basis: ModalBasis, distance_m) -> tuple[np.ndarray, np.ndarray]:
    """``retained_static_flexibility`` and its slope from one evaluation of the shapes."""
    d = np.atleast_1d(np.asarray(distance_m, dtype=float))
    shape, slope_shape = basis.shapes(np.r_[0.0, d.ravel()])
    elastic = basis.omega_rad_s > 0.0
    # Phi_r(0)^T / omega_r^2, (modes, 5)
    right = shape[0, elastic] / basis.omega_rad_s[elastic, None] ** 2
    value, slope = (
        (np.swapaxes(x[1:, elastic], 1, 2) @ right).reshape(d.shape + (5, 5))
        for x in (shape, slope_shape)
    )
    return value, slope


def retained_static_flexibility(basis: ModalBasis, distance_m, slope: bool = False) -> np.ndarray:
    """(n, 5, 5): the retained elastic modes' ``sum Phi_r(d) Phi_r(0)^T / omega_r^2`` (or its
    slope in ``d``), which for the ring's sine/cosine pairs depends on ``d`` alone."""
    return _retained_and_slope(basis, distance_m)[1 if slope else 0]


def _residual_and_slope(
    rail: RailSection, basis: ModalBasis, distance_m
) -> tuple[np.ndarray, np.ndarray]:
    """``residual_flexibility`` and its slope, the shapes evaluated once."""
    directions = [d for d in DIRECTIONS if d in set(basis.direction)]
    value, slope = _retained_and_slope(basis, distance_m)
    g, dg = (
        ring_static_flexibility(rail, basis.length_m, distance_m, directions, slope=s)
        for s in (False, True)
    )
    return g - value, dg - slope


def residual_flexibility(
    rail: RailSection, basis: ModalBasis, distance_m, slope: bool = False
) -> np.ndarray:
    """R(d) (or dR/dd): (n, 5, 5) in axis components, in the directions ``basis`` holds."""
    return _residual_and_slope(rail, basis, distance_m)[1 if slope else 0]


def section_matrix(z_m: float) -> np.ndarray:
    """T(z) (6, 5): u = T(z) a, the motion of the section point at height ``z_m`` above the rail
    axis (docs/model.md section 3), from the kernel (its one implementation)."""
    return np.asarray(_core.section_matrix(float(z_m)))


def _taper(d: np.ndarray, band_m: float, taper_m: float) -> tuple[np.ndarray, np.ndarray]:
    """w(d) = 1 up to ``band_m``, cos^2 down to 0 at ``band_m + taper_m``; and dw/dd."""
    u = np.clip((d - band_m) / taper_m, 0.0, 1.0) if taper_m > 0.0 else (d > band_m) * 1.0
    w = np.cos(0.5 * math.pi * u) ** 2
    inside = (d > band_m) & (d < band_m + taper_m)
    dw = np.where(inside, -0.5 * math.pi / max(taper_m, 1e-300) * np.sin(math.pi * u), 0.0)
    return w, dw


@dataclass(frozen=True)
class ResidualTable:
    """R of one rail between its foot and head points, tapered over a band of distances.

    ``distance_m`` (n_d,): d = x_motion - x_force from 0 to ``band_m + taper_m``, uniform.
    ``blocks[a][b]`` (n_d, 6, 6): motion at point a per force at point b, a and b ``"foot"``
    (z = -rail.foot_below_axis_m) or ``"head"`` (z = +rail.head_above_axis_m), times the
    taper w(d); ``slopes[a][b]`` its derivative in d. For d < 0 use ``R_ab(-d) = R_ba(d)^T``.
    """

    distance_m: np.ndarray
    band_m: float
    taper_m: float
    blocks: dict
    slopes: dict

    def evaluate(self, a: str, b: str, distance_m) -> np.ndarray:
        """(n, 6, 6) at any distances (both signs), by cubic Hermite interpolation of the
        table; zero beyond the band and its taper."""
        d = np.atleast_1d(np.asarray(distance_m, dtype=float))
        out = np.zeros(d.shape + (6, 6))
        for sign, (p, q) in ((1.0, (a, b)), (-1.0, (b, a))):
            sel = (d >= 0.0) if sign > 0 else (d < 0.0)
            x = np.abs(d[sel])
            values = _hermite(self.distance_m, self.blocks[p][q], self.slopes[p][q], x)
            out[sel] = values if sign > 0 else np.swapaxes(values, -1, -2)
        return out


def _hermite(grid: np.ndarray, values: np.ndarray, slopes: np.ndarray, x: np.ndarray):
    h = grid[1] - grid[0]
    out = np.zeros(x.shape + values.shape[1:])
    inside = x < grid[-1]
    i = np.minimum((x[inside] / h).astype(int), grid.size - 2)
    s = (x[inside] - grid[i]) / h
    s = s.reshape(s.shape + (1,) * (values.ndim - 1))
    h00 = 2 * s**3 - 3 * s**2 + 1
    h10 = s**3 - 2 * s**2 + s
    h01 = -2 * s**3 + 3 * s**2
    h11 = s**3 - s**2
    out[inside] = (
        h00 * values[i] + h10 * h * slopes[i] + h01 * values[i + 1] + h11 * h * slopes[i + 1]
    )
    return out


def residual_table(
    rail: RailSection,
    basis: ModalBasis,
    band_m: float,
    taper_m: float,
    spacing_m: float = 5.0e-3,
) -> ResidualTable:
    """R between the foot and head points of one rail over ``0 <= d <= band_m + taper_m``
    (every ``spacing_m``, rounded so the grid ends on the band's end), with the taper of
    ``_taper``: kept whole up to ``band_m``, brought to zero smoothly over ``taper_m`` (a moving
    wheel's coupling to a seat then never jumps)."""
    band_m = check_finite_number("band_m", band_m, low=0.0)
    taper_m = check_finite_number("taper_m", taper_m, low=0.0)
    spacing_m = check_finite_number("spacing_m", spacing_m, low=0.0, low_inclusive=False)
    end = band_m + taper_m
    if end >= 0.5 * basis.length_m:
        raise ValueError(
            f"band_m + taper_m = {end:g} m: expected less than half the ring ({basis.length_m:g} m)"
        )
    n = max(2, int(math.ceil(end / spacing_m)) + 1)
    d = np.linspace(0.0, end, n)
    r, dr = _residual_and_slope(rail, basis, d)
    w, dw = _taper(d, band_m, taper_m)
    t = {
        "foot": section_matrix(-rail.foot_below_axis_m),
        "head": section_matrix(rail.head_above_axis_m),
    }
    blocks: dict = {}
    slopes: dict = {}
    for a, ta in t.items():
        blocks[a], slopes[a] = {}, {}
        for b, tb in t.items():
            value = ta @ r @ tb.T
            slope = ta @ dr @ tb.T
            blocks[a][b] = w[:, None, None] * value
            slopes[a][b] = w[:, None, None] * slope + dw[:, None, None] * value
    return ResidualTable(distance_m=d, band_m=band_m, taper_m=taper_m, blocks=blocks, slopes=slopes)


#: The kernel's band (docs/residual-flexibility.md, "The band"), in bays: R whole up to
#: ``BAND_BAYS``, tapered to zero over ``TAPER_BAYS``; the equivalent pads kept within
#: ``PAD_BAND_BAYS`` of each other.
BAND_BAYS = 2.0
TAPER_BAYS = 1.0
PAD_BAND_BAYS = 2.0


def wrap_distance(d, length_m: float) -> np.ndarray:
    """Distances on the ring taken to the nearest image, in [-length_m / 2, length_m / 2)."""
    return (np.asarray(d) + 0.5 * length_m) % length_m - 0.5 * length_m


def residual_moment_per_force(
    rail: RailSection, basis: ModalBasis, bay_length_m: float, distance_m, z_m: float
) -> np.ndarray:
    """(n, 6): R's part of the rail's vertical bending moment (N m, sagging positive, as
    ``railcyc.model.modal.vertical_moment_shapes``) at ``x`` per force and moment 6-vector on
    the rail at height ``z_m`` at ``x - d``: ``-EI dR/dd`` of the rotation ``psi_y``, mapped by
    ``T(z)``, within the kernel's band and tapered as R is (docs/residual-flexibility.md,
    "Outputs with R"). At ``d = 0`` a moment load makes the bending moment jump; there it is the
    mean of both sides, as the modal sum gives."""
    d = np.atleast_1d(np.asarray(distance_m, dtype=float))
    slope = residual_flexibility(rail, basis, d, slope=True)
    # the side d < 0 of d = 0: dR/dd(0-) = -dR/dd(0+)^T (R(-d) = R(d)^T)
    at_load = d == 0.0
    slope[at_load] = 0.5 * (slope[at_load] - np.swapaxes(slope[at_load], 1, 2))
    band, taper = BAND_BAYS * bay_length_m, TAPER_BAYS * bay_length_m
    weight, _ = _taper(np.abs(d), band, taper)
    bending_stiffness = rail.youngs_modulus_pa * rail.second_moment_vertical_m4
    per_axis_force = -bending_stiffness * slope[:, PSI_Y, :]  # (n, 5)
    return weight[:, None] * (per_axis_force @ section_matrix(z_m).T)


def equivalent_pads(
    table: ResidualTable, seat_x_m, seat_rail, stiffness, damping, length_m, band_m: float
):
    """The pads in series with R, without an internal state: over the seats of each rail,
    ``K_eff = K (I + R K)^-1`` and ``C_eff = (I + K R)^-1 C (I + R K)^-1`` (block matrices over
    the seats, R between their foot points), exact statically and to first order in frequency
    (docs/residual-flexibility.md, "The kernel's form"). Returns ``(pairs (n, 2) int, K (n, 6, 6),
    C (n, 6, 6))``: the blocks between seat k and seat j on one rail at most ``band_m`` apart
    (pad force at k per relative foot motion at j)."""
    x = np.asarray(seat_x_m, dtype=float)
    rail_of = np.asarray(seat_rail, dtype=np.int64)
    k6, c6 = np.asarray(stiffness, dtype=float), np.asarray(damping, dtype=float)
    pairs, k_out, c_out = [], [], []
    # rails with their seats at the same places have the same equivalent pads
    done: dict = {}
    for rail in np.unique(rail_of):
        seats = np.flatnonzero(rail_of == rail)
        n = seats.size
        d = wrap_distance(np.subtract.outer(x[seats], x[seats]), length_m)
        near = np.nonzero(np.abs(d) <= band_m + 1e-9)
        key = x[seats].tobytes()
        if key not in done:
            blocks = table.evaluate("foot", "foot", d.ravel()).reshape(n, n, 6, 6)
            r = blocks.transpose(0, 2, 1, 3).reshape(6 * n, 6 * n)
            k = np.kron(np.eye(n), k6)
            c = np.kron(np.eye(n), c6)
            # R and the pads are symmetric (reciprocity), so (I + K R)^-1 = ((I + R K)^-1)^T
            right = np.linalg.inv(np.eye(6 * n) + r @ k)
            k_eff = (k @ right).reshape(n, 6, n, 6)
            c_eff = (right.T @ c @ right).reshape(n, 6, n, 6)
            # the blocks (a, b) within the band, a then b: (len, 6, 6)
            done[key] = (k_eff[near[0], :, near[1], :], c_eff[near[0], :, near[1], :])
        k_near, c_near = done[key]
        pairs.append(np.stack([seats[near[0]], seats[near[1]]], axis=1))
        k_out.append(k_near)
        c_out.append(c_near)
    return (
        np.concatenate(pairs, dtype=np.int64).reshape(-1, 2),
        np.concatenate(k_out, dtype=float).reshape(-1, 6, 6),
        np.concatenate(c_out, dtype=float).reshape(-1, 6, 6),
    )


def kernel_residual_spec(
    rail: RailSection,
    basis: ModalBasis,
    bay_length_m: float,
    seat_x_m,
    seat_rail,
    pad_stiffness,
    pad_damping,
) -> dict:
    """What the kernel takes for ``rail.residual_flexibility``: the equivalent pads over the
    seats (global seat order), and the head's R on a grid of distances d = x_seat - x_wheel
    (or x_wheel' - x_wheel) over both signs: the foot motion per unit vertical head force
    (6 per distance) and the head's vertical motion per unit vertical head force, with their
    slopes for cubic Hermite interpolation."""
    band, taper = BAND_BAYS * bay_length_m, TAPER_BAYS * bay_length_m
    table = residual_table(rail, basis, band, taper)
    pairs, k_eff, c_eff = equivalent_pads(
        table,
        seat_x_m,
        seat_rail,
        pad_stiffness,
        pad_damping,
        basis.length_m,
        PAD_BAND_BAYS * bay_length_m,
    )
    # the grid over both signs: d >= 0 from the table, d < 0 by R_ab(-d) = R_ba(d)^T
    grid = table.distance_m
    d = np.r_[-grid[:0:-1], grid]
    foot_head = np.concatenate(
        [np.swapaxes(table.blocks["head"]["foot"][:0:-1], 1, 2), table.blocks["foot"]["head"]]
    )[:, :, 2]
    # d/d(d) of R_fh(d) for d < 0: R_fh(d) = R_hf(-d)^T, so its slope is -R_hf'(-d)^T
    foot_head_slope = np.concatenate(
        [-np.swapaxes(table.slopes["head"]["foot"][:0:-1], 1, 2), table.slopes["foot"]["head"]]
    )[:, :, 2]
    hh = table.blocks["head"]["head"][:, 2, 2]
    hh_slope = table.slopes["head"]["head"][:, 2, 2]
    return {
        "distance_m": np.ascontiguousarray(d),
        "foot_per_head": np.ascontiguousarray(foot_head),
        "foot_per_head_slope": np.ascontiguousarray(foot_head_slope),
        "head_per_head": np.ascontiguousarray(np.r_[hh[:0:-1], hh]),
        "head_per_head_slope": np.ascontiguousarray(np.r_[-hh_slope[:0:-1], hh_slope]),
        "pad_pairs": np.ascontiguousarray(pairs),
        "pad_stiffness": np.ascontiguousarray(k_eff),
        "pad_damping": np.ascontiguousarray(c_eff),
    }


def head_coupling(spec: dict, distance_m) -> tuple[np.ndarray, np.ndarray]:
    """The head's R from a kernel spec (``kernel_residual_spec``) at any distances
    d = x_motion - x_head_force, interpolated as the kernel does (cubic Hermite on the spec's
    grid, zero beyond it): ``(foot_per_head (n, 6), head_per_head (n,))``, the foot motion at a
    seat d away and the head's vertical motion d away, per unit upward vertical head force."""
    d = np.atleast_1d(np.asarray(distance_m, dtype=float))
    grid = np.asarray(spec["distance_m"])
    # the spec's grid runs from -end to +end; shift it to start at 0 for _hermite
    x = d - grid[0]
    inside = (x >= 0.0) & (d < grid[-1])
    foot = np.zeros(d.shape + (6,))
    head = np.zeros(d.shape)
    foot[inside] = _hermite(
        grid - grid[0], spec["foot_per_head"], spec["foot_per_head_slope"], x[inside]
    )
    head[inside] = _hermite(
        grid - grid[0], spec["head_per_head"], spec["head_per_head_slope"], x[inside]
    )
    return foot, head
