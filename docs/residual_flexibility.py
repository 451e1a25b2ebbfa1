"""A residual-flexibility (static) correction for the truncated rail modes, at every seat and at
the load together: the tables of docs/validation.md,
"A residual-flexibility correction instead of modes".

    nice python docs/residual_flexibility.py    # every table, printed (2-3 min on one core)
    python docs/page_numbers.py regenerate residual_flexibility   # the page's blocks

The rail of a ring keeps its modes up to a cut-off (rigid modes included); the modes left out
answer a load at the seats and at the head almost statically, so they are represented by the
residual flexibility R between every pair of load points (the foot point of every seat, the 6
components the pads act on, and the head point):

    R(x, x') = G(x, x') - sum over the retained elastic modes of Phi_r(x) Phi_r(x')^T / omega_r^2

with G the exact static flexibility of the free ring without its rigid modes, in closed form per
harmonic (a Timoshenko beam in each plane, St Venant torsion; Fourier series summed by Bernoulli
polynomials, so R is the whole tail, to every frequency).  The supported track is then solved
with the rail's compliance at the load points = retained modes + R, the pads and the rigid
sleepers as in railcyc's linear track
(railcyc.studies.receptance.assemble_linear_track), written as a
mixed system in the modal coordinates q, the sleeper coordinates s and the pad forces g:

    (Omega^2 - w^2 + i w C_r) q - A^T g = Phi(x_h) f
    (K_s - w^2 + i w C_s) s + S^T g = 0
    g + Z_p (A q + R_pp g - S s) = -Z_p R_ph f,        Z_p = K_p + i w C_p

(A: the retained modes at the seats' foot points; S: the seat shapes; f: the load at the head
point as a force on the rail axis).  The head's motion is Phi(x_h)^T q + R_hp g + R_hh f.
With R = 0 this is railcyc's linear track (checked below to round-off).

1. The static head response (tests/test_standard_preset.py) against the independent FE track,
   for the paper's modal content and cut-offs of 3 to 10 kHz, with R in full, in parts, and
   with its cross terms kept only up to a distance.
2. The half-track's receptance (tests/test_receptance.py) against Heckl, R quasi-static.
3. R's structure: its cross terms against the seat distance per direction, the pad + R and
   Hertz + R series stiffnesses and the internal state's rates against the RK4 step.
"""

from __future__ import annotations

import math
import os
import sys
import time
from pathlib import Path

# one core: small dense solves, which threaded BLAS only slows down on a shared machine
for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import numpy as np  # noqa: E402
import scipy.linalg  # noqa: E402

sys.path.insert(0, str(Path(__file__).resolve().parent))  # docs/, this script's folder
from page_numbers import sci, script_main  # noqa: E402

from railcyc.case import resolve_case  # noqa: E402
from railcyc.model import build_model  # noqa: E402
from railcyc.model.modal import (  # noqa: E402
    bending_frequencies_rad_s,
    bending_rotation_ratio,
    rail_modal_basis,
)
from railcyc.model.rail import RailSection  # noqa: E402
from railcyc.model.residual import (  # noqa: E402
    DIRECTION_COMPONENTS,
    retained_static_flexibility,
    ring_static_flexibility,
)
from railcyc.studies.convergence import modal_head_responses  # noqa: E402
from railcyc.studies.receptance import point_and_transfer_over_and_between_sleepers  # noqa: E402
from railcyc.studies.references import ALL_HZ as F_ALL  # noqa: E402
from railcyc.studies.references import BAND_HZ as F_BAND  # noqa: E402
from railcyc.studies.references import (  # noqa: E402
    fe_head_response,
    heckl_receptance,
    nominal_third_octave_bands,
    section_matrix,
)

BAY_M = 0.6
#: The static bar of tests/test_standard_preset.py, in % of the FE answer.
STATIC_BAR_PCT = 0.5
#: What the printing functions measured, besides their tables: the page's findings (measure()).
FINDINGS: dict = {}


# ---------------------------------------------------------------------------------------------
# The residual flexibility
# ---------------------------------------------------------------------------------------------
def retained_flexibility(basis, xa, xb) -> np.ndarray:
    """(n_a, n_b, 5, 5): sum over the basis's elastic modes of Phi_r(xa) Phi_r(xb)^T / omega^2."""
    return retained_static_flexibility(
        basis, np.subtract.outer(np.atleast_1d(xa), np.atleast_1d(xb))
    )


def shear_family_flexibility(rail: RailSection, length_m: float, xa, xb, n_max: int = 200000):
    """(n_a, n_b, 5, 5): the part of ``ring_static_flexibility`` that the thickness-shear family of
    the bending planes carries (harmonics 0..n_max; the rest is below 1e-4 of it), the modes
    of docs/model.md section 2 with ``rail.shear_family``: a basis without that family never
    holds it, whatever its cut-off."""
    xa, xb = np.atleast_1d(xa), np.atleast_1d(xb)
    d = np.subtract.outer(xa, xb) % length_m
    values, inverse = np.unique(np.round(d, 12), return_inverse=True)
    n = np.arange(1, n_max + 1)
    k = 2.0 * math.pi * n / length_m
    g = np.zeros((values.size, 5, 5))
    for direction in ("vertical", "lateral"):
        c = rail.bending_constants(direction)
        beam = (c["bending_stiffness_n_m2"], c["shear_stiffness_n"])
        beam += (c["mass_per_length_kg_per_m"], c["rotary_inertia_kg_m"])
        _, omega = bending_frequencies_rad_s(k, *beam)
        dr = bending_rotation_ratio(k, omega, *beam)
        b2 = 2.0 / (length_m * (beam[2] + beam[3] * dr * dr)) / omega**2
        cos, sin = np.cos(np.outer(values, k)), np.sin(np.outer(values, k))
        w, rot = DIRECTION_COMPONENTS[direction]
        sign = -1.0 if direction == "vertical" else 1.0
        g[:, w, w] = cos @ b2
        g[:, w, rot] = sign * (sin @ (b2 * dr))
        g[:, rot, w] = -sign * (sin @ (b2 * dr))
        g[:, rot, rot] = cos @ (b2 * dr * dr) + 1.0 / (beam[1] * length_m)  # + n = 0
    return g[inverse.reshape(d.shape)]


def residual_flexibility(model, xa, xb, shear_family: bool = True) -> np.ndarray:
    """R between the points (axis components): the exact ring minus the retained modes, in the
    directions the basis has; ``shear_family=False`` leaves out the thickness-shear family's
    part (the bending modes' tail alone) when the basis has no shear family."""
    directions = sorted(set(model.basis.direction))
    g = ring_static_flexibility(
        model.rail,
        model.length_m,
        np.subtract.outer(np.atleast_1d(xa), np.atleast_1d(xb)),
        directions,
    )
    r = g - retained_flexibility(model.basis, xa, xb)
    if not shear_family and not model.rail.shear_family:
        shear = shear_family_flexibility(model.rail, model.length_m, xa, xb)
        mask = np.zeros(5, dtype=bool)
        for d in set(directions) - {"torsion"}:
            mask[list(DIRECTION_COMPONENTS[d])] = True
        r -= shear * np.outer(mask, mask)
    return r


# ---------------------------------------------------------------------------------------------
# The supported track with the rail's compliance = retained modes + R
# ---------------------------------------------------------------------------------------------
def _cyclic_distance(model, xa, xb) -> np.ndarray:
    d = np.abs(np.subtract.outer(xa, xb)) % model.length_m
    return np.minimum(d, model.length_m - d)


class Track:
    """The linear track of a case with the residual flexibility at the seats and one head
    point ``x_load_m`` on rail 0: assembled once, solved for any part of R and frequency."""

    def __init__(self, case: dict, x_load_m: float):
        model = build_model(case)
        self.model = model
        basis, rails = model.basis, model.rails
        n_r = basis.n_modes
        self.n_r, self.rails = n_r, rails
        bay = model.case["track"]["bay_length_m"]
        t_foot = section_matrix(-model.rail.foot_below_axis_m)
        self.t_head = section_matrix(model.rail.head_above_axis_m)
        seats = []  # (rail, x, sleeper index, seat index)
        for j, s in enumerate(model.sleepers):
            for seat in range(s.n_seats):
                x = (j + 0.5) * bay + float(s.seat_offset_x_m[seat])
                seats.append((int(s.seat_rail[seat]), x, j, seat))
        self.seats = seats
        n_p = 6 * len(seats)
        n_sub = [s.n_q for s in model.sleepers]
        sub_offset = np.r_[0, np.cumsum(n_sub)]
        n_s = int(sub_offset[-1])
        # the rail modes and the seats: A (n_p, rails n_r), S (n_p, n_s)
        a = np.zeros((n_p, rails * n_r))
        sm = np.zeros((n_p, n_s))
        x_seat = np.array([x for _, x, _, _ in seats])
        phi_seat, _ = basis.shapes(x_seat)
        for p, (r, _, j, seat) in enumerate(seats):
            a[6 * p : 6 * p + 6, r * n_r : (r + 1) * n_r] = t_foot @ phi_seat[p].T
            cols = slice(sub_offset[j], sub_offset[j + 1])
            sm[6 * p : 6 * p + 6, cols] = np.asarray(model.sleepers[j].seat_shapes[seat])
        self.a, self.sm = a, sm
        self.k_s = scipy.linalg.block_diag(*[s.linear_stiffness_matrix() for s in model.sleepers])
        self.c_s = scipy.linalg.block_diag(*[s.linear_damping_matrix() for s in model.sleepers])
        self.k_p = np.asarray(model.pad_stiffness)
        self.c_p = np.asarray(model.pad_damping)
        self.omega = np.tile(basis.omega_rad_s, rails)
        self.xi = np.tile(basis.damping_ratio, rails)
        # the head point on rail 0
        phi_h, _ = basis.shapes([x_load_m])
        self.phi_h = np.zeros((rails * n_r, 5))
        self.phi_h[:n_r] = phi_h[0]
        # R between every pair of points on one rail (axis components), and their distances
        x_all = np.r_[x_seat, x_load_m]
        self.r_axis = residual_flexibility(model, x_all, x_all)  # (n_pts, n_pts, 5, 5)
        self.r_axis_bending = residual_flexibility(model, x_all, x_all, shear_family=False)
        self.distance = _cyclic_distance(model, x_all, x_all)
        self.same_rail = np.equal.outer(
            np.r_[[r for r, *_ in seats], 0], np.r_[[r for r, *_ in seats], 0]
        )
        self.t_points = [t_foot] * len(seats) + [np.eye(5)]  # seats: foot 6-vector; head: axis
        # pad force components that nothing moves (the half-track's lateral ones) stay zero
        # (diagonal pads): they are left out of the solve
        full_r = self.residual("full")[0]
        assert np.count_nonzero(self.k_p - np.diag(np.diag(self.k_p))) == 0
        assert np.count_nonzero(self.c_p - np.diag(np.diag(self.c_p))) == 0
        self.active = np.any(a != 0.0, axis=1) | np.any(sm != 0.0, axis=1)
        self.active |= np.any(full_r != 0.0, axis=1)

    def residual(
        self, part: str = "full", radius_m: float = math.inf, directions=None, shear_family=True
    ):
        """(R_pp (n_p, n_p), R_ph (n_p, 5), R_hh (5, 5)) of the chosen part of R.

        ``part``: "none", "load" (R_hh), "seats" (each seat's own block), "seats+load"
        (both, no cross terms), "full"; with "full", cross terms between points further apart
        than ``radius_m`` are dropped; ``directions``: the directions whose R is kept (all);
        ``shear_family=False``: without the thickness-shear family's part."""
        n_pts = len(self.seats) + 1
        keep = np.zeros((n_pts, n_pts), dtype=bool)
        own = np.eye(n_pts, dtype=bool)
        if part == "load":
            keep[-1, -1] = True
        elif part == "seats":
            keep = own.copy()
            keep[-1, -1] = False
        elif part == "seats+load":
            keep = own.copy()
        elif part == "full":
            keep = self.same_rail & (self.distance <= radius_m + 1e-9)
        elif part != "none":
            raise ValueError(part)
        keep &= self.same_rail
        r = (self.r_axis if shear_family else self.r_axis_bending) * keep[:, :, None, None]
        if directions is not None:
            comps = [c for d in directions for c in DIRECTION_COMPONENTS[d]]
            mask = np.zeros(5, dtype=bool)
            mask[comps] = True
            r = r * np.outer(mask, mask)
        n_p = 6 * len(self.seats)
        r_pp = np.zeros((n_p, n_p))
        r_ph = np.zeros((n_p, 5))
        t = self.t_points
        for p in range(len(self.seats)):
            for q in range(len(self.seats)):
                if keep[p, q]:
                    r_pp[6 * p : 6 * p + 6, 6 * q : 6 * q + 6] = t[p] @ r[p, q] @ t[q].T
            r_ph[6 * p : 6 * p + 6] = t[p] @ r[p, -1]
        return r_pp, r_ph, r[-1, -1]

    def solve(self, axis_force: np.ndarray, residual, omega_rad_s: float = 0.0) -> np.ndarray:
        """Axis motion (5,) of rail 0 at the head point under the axis force ``axis_force`` (5,)
        there, at circular frequency ``omega_rad_s`` (0: static).

        The modal rows are diagonal: every mode with a nonzero modal dynamic stiffness d_r is
        eliminated (q_r = (A^T g + b)_r / d_r), which leaves the pad forces, the sleepers and
        (statically) the rigid modes: A D^-1 A^T is the retained modes' flexibility."""
        r_pp, r_ph, r_hh = residual
        act = self.active
        r_pp, r_ph = r_pp[np.ix_(act, act)], r_ph[act]
        w = omega_rad_s
        d = self.omega**2 - w**2 + 2j * w * self.xi * self.omega if w else self.omega**2
        elim = d != 0.0
        kept = np.flatnonzero(~elim)
        a_e, a_k = self.a[act][:, elim], self.a[act][:, kept]
        ph_e, ph_k = self.phi_h[elim], self.phi_h[kept]
        b = self.phi_h @ axis_force
        inv_d = 1.0 / d[elim]
        n_k, n_s, n_p = kept.size, self.k_s.shape[0], int(act.sum())
        z_seat = np.diag(self.k_p) + 1j * w * np.diag(self.c_p) if w else np.diag(self.k_p)
        z = np.tile(z_seat, len(self.seats))[act][:, None]  # diagonal, as a column
        dtype = complex if w else float
        m = np.zeros((n_k + n_s + n_p,) * 2, dtype=dtype)
        rhs = np.zeros(n_k + n_s + n_p, dtype=dtype)
        ik, i_s, i_p = slice(0, n_k), slice(n_k, n_k + n_s), slice(n_k + n_s, None)
        # kept (zero-stiffness) modes: -A_k^T g = b_k
        m[ik, i_p] = -a_k.T
        rhs[ik] = b[kept]
        m[i_s, i_s] = self.k_s - w**2 * np.eye(n_s) + 1j * w * self.c_s if w else self.k_s
        sm = self.sm[act]
        m[i_s, i_p] = sm.T
        flex = (a_e * inv_d) @ a_e.T  # the retained modes' flexibility at the seats
        m[i_p, ik] = z * a_k
        m[i_p, i_s] = -z * sm
        m[i_p, i_p] = np.eye(n_p) + z * (flex + r_pp)
        rhs[i_p] = -z[:, 0] * ((a_e * inv_d) @ b[elim] + r_ph @ axis_force)
        x = np.linalg.solve(m, rhs)
        q_k, g = x[ik], x[i_p]
        q_e = inv_d * (a_e.T @ g + b[elim])
        return ph_e.T @ q_e + ph_k.T @ q_k + r_ph.T @ g + r_hh @ axis_force

    def frequency_response(
        self, axis_force, residual, omegas_rad_s, equivalent_pad: bool = False
    ) -> np.ndarray:
        """``solve`` at every circular frequency of ``omegas_rad_s`` (all > 0: every mode is
        eliminated), in batches: (n_f, 5) complex axis motion.

        ``equivalent_pad``: the pads in series with R_pp replaced by their first order in
        omega, K_eff + i omega C_eff with K_eff = K_p (I + R K_p)^-1 and
        C_eff = (I + K_p R)^-1 C_p (I + R K_p)^-1: no internal state (what a kernel would
        step instead of the pad force's fast relaxation)."""
        r_pp, r_ph, r_hh = residual
        act = self.active
        r_pp, r_ph = r_pp[np.ix_(act, act)], r_ph[act]
        a, sm = self.a[act], self.sm[act]
        n_s, n_p = self.k_s.shape[0], int(act.sum())
        b = self.phi_h @ axis_force
        k_pad = np.diag(np.tile(np.diag(self.k_p), len(self.seats))[act])
        c_pad = np.diag(np.tile(np.diag(self.c_p), len(self.seats))[act])
        right = np.linalg.inv(np.eye(n_p) + r_pp @ k_pad)
        k_eff = k_pad @ right
        c_eff = np.linalg.inv(np.eye(n_p) + k_pad @ r_pp) @ c_pad @ right
        out = []
        omegas = np.asarray(omegas_rad_s, dtype=float)
        assert np.all(omegas > 0.0)
        for start in range(0, omegas.size, 16):
            w = omegas[start : start + 16, None]
            inv_d = 1.0 / (self.omega**2 - w**2 + 2j * w * self.xi * self.omega)  # (f, n_r)
            z = (
                np.tile(np.diag(self.k_p), len(self.seats))[act]
                + 1j * w * np.tile(np.diag(self.c_p), len(self.seats))[act]
            )[:, :, None]  # (f, n_p, 1)
            m = np.zeros((w.size, n_s + n_p, n_s + n_p), dtype=complex)
            m[:, :n_s, :n_s] = (
                self.k_s - w[:, :, None] ** 2 * np.eye(n_s) + 1j * w[:, :, None] * self.c_s
            )
            m[:, :n_s, n_s:] = sm.T
            flex = (a * inv_d[:, None, :]) @ a.T  # (f, n_p, n_p)
            rhs = np.zeros((w.size, n_s + n_p), dtype=complex)
            load = (a * inv_d[:, None, :]) @ b + r_ph @ axis_force  # (f, n_p)
            if equivalent_pad:
                y = k_eff + 1j * w[:, :, None] * c_eff  # (f, n_p, n_p)
                m[:, n_s:, :n_s] = -y @ sm
                m[:, n_s:, n_s:] = np.eye(n_p) + y @ flex
                rhs[:, n_s:] = -(y @ load[:, :, None])[:, :, 0]
            else:
                m[:, n_s:, :n_s] = -z * sm
                m[:, n_s:, n_s:] = np.eye(n_p) + z * (flex + r_pp)
                rhs[:, n_s:] = -z[:, :, 0] * load
            x = np.linalg.solve(m, rhs[:, :, None])[:, :, 0]
            g = x[:, n_s:]
            q = inv_d * (g @ a + b)
            out.append(q @ self.phi_h + g @ r_ph + r_hh @ axis_force)
        return np.concatenate(out)


# ---------------------------------------------------------------------------------------------
# 1. Static head response against the FE track
# ---------------------------------------------------------------------------------------------
STATIC_BASE = {"preset": "paper", "track": {"bays": 20}, "run": {"gravity_m_per_s2": 0.0}}
POSITIONS = {"over a sleeper": 10.5 * BAY_M, "mid-span": 10.0 * BAY_M}
LOADS = [(w, f) for w in POSITIONS for f in ("lateral", "vertical")]
QUANTITIES = {"lateral": ("lateral_m", "roll_rad"), "vertical": ("vertical_m", "roll_rad")}
CUTOFFS = {"paper's content": None, "3 kHz": 3000.0, "5 kHz": 5000.0, "10 kHz": 10000.0}


def static_case(cutoff_hz):
    case = resolve_case(STATIC_BASE)
    if cutoff_hz is None:  # the paper's 60-bay content on 20 bays (tests/test_standard_preset.py)
        case["rail"].update(modes_vertical=34, modes_lateral=34, modes_torsion=34)
    else:
        case["rail"]["max_frequency_hz"] = cutoff_hz
    return case


def _head_quantities(track: Track, axis_motion: np.ndarray) -> dict:
    motion = track.t_head @ axis_motion
    return {"lateral_m": motion[1], "vertical_m": motion[2], "roll_rad": axis_motion[2]}


def _axis_force(track: Track, force: str) -> np.ndarray:
    row, value = (1, 1.0e4) if force == "lateral" else (2, -1.0e5)
    return track.t_head[row] * value


def static_errors(tracks, fe, **residual_args) -> list:
    """Relative errors (8,) against the FE track of every load and quantity."""
    out = []
    for w, f in LOADS:
        tr = tracks[w]
        res = _head_quantities(tr, tr.solve(_axis_force(tr, f), tr.residual(**residual_args)))
        for q in QUANTITIES[f]:
            out.append(res[q] / fe[(w, f)][q] - 1.0)
    return out


def static_tables() -> None:
    fe_case = static_case(None)
    fe = {(w, f): fe_head_response(fe_case, POSITIONS[w], f) for w, f in LOADS}
    rows = []
    for label, cut in CUTOFFS.items():
        case = static_case(cut)
        tracks = {w: Track(case, x) for w, x in POSITIONS.items()}
        # the mixed system with R = 0 is railcyc's linear track (the tests' modal solution)
        check = modal_head_responses(case, [(POSITIONS[w], f) for w, f in LOADS])
        for (w, f), ref in zip(LOADS, check):
            tr = tracks[w]
            mine = _head_quantities(tr, tr.solve(_axis_force(tr, f), tr.residual("none")))
            for q in QUANTITIES[f]:
                assert abs(mine[q] / ref[q] - 1.0) < 1e-9, (label, w, f, q, mine[q], ref[q])
        rows.append((label, case, tracks))

    n_modes = {label: tracks["mid-span"].n_r for label, _, tracks in rows}
    print("Static head response, relative error against the FE track (20 bays), per column:")
    print("the modes alone and the modes + the whole R.")
    print()
    head = " | ".join(f"{lab} ({n_modes[lab]} modes): modes, + R" for lab in CUTOFFS)
    print(f"| position, force | quantity | FE [mm or mrad] | {head} |")
    print("|---|---|---|" + "---|" * len(CUTOFFS))
    errs = {
        lab: (static_errors(tr, fe, part="none"), static_errors(tr, fe, part="full"))
        for lab, _, tr in rows
    }
    i = 0
    for w, f in LOADS:
        for q in QUANTITIES[f]:
            cells = [
                f"{100 * errs[lab][0][i]:+.2f} %, {100 * errs[lab][1][i]:+.4f} %" for lab in CUTOFFS
            ]
            print(f"| {w}, {f} | {q} | {1e3 * fe[(w, f)][q]:.4f} | " + " | ".join(cells) + " |")
            i += 1
    print(flush=True)
    labels = [f"{w}, {f}, {q}" for w, f in LOADS for q in QUANTITIES[f]]
    FINDINGS["static_modes_alone_pct"] = {
        lab: dict(zip(labels, (100 * e for e in errs[lab][0]))) for lab in CUTOFFS
    }
    FINDINGS["static_modes"] = n_modes

    # which part of R matters: the largest of the 8 errors
    parts = [
        ("none (modes alone)", {"part": "none"}),
        ("the load point's own (R_hh)", {"part": "load"}),
        ("every seat's own", {"part": "seats"}),
        ("every seat's own + the load point's own", {"part": "seats+load"}),
        ("+ cross terms within 0.3 m (load to its nearest seats)", {"radius_m": 0.3}),
        ("+ cross terms within 1 bay", {"radius_m": 0.6}),
        ("+ cross terms within 2 bays", {"radius_m": 1.2}),
        ("+ cross terms within 3 bays", {"radius_m": 1.8}),
        ("+ cross terms within 5 bays", {"radius_m": 3.0}),
        ("whole R", {"part": "full"}),
        ("whole R without the thickness-shear family's part", {"shear_family": False}),
        ("the same within 2 bays", {"shear_family": False, "radius_m": 1.2}),
    ]
    print("Largest of the 8 static errors with a part of R (cross terms: between seats, and")
    print("between the load and the seats, up to that distance):")
    print()
    print("| R kept | " + " | ".join(CUTOFFS) + " |")
    print("|---|" + "---|" * len(CUTOFFS))
    FINDINGS["parts_largest_pct"] = {}
    for name, args in parts:
        args = {"part": "full", **args}
        cells = []
        largest = FINDINGS["parts_largest_pct"][name] = {}
        for label, _, tracks in rows:
            e = static_errors(tracks, fe, **args)
            largest[label] = 100 * e[int(np.argmax(np.abs(e)))]
            cells.append(f"{largest[label]:+.2f} %")
        print(f"| {name} | " + " | ".join(cells) + " |")
    print(flush=True)

    # per direction: the cross terms of one direction cut at a radius, the others whole
    print("Largest static error, paper's content, with one direction's R cross terms kept only")
    print("within a radius (the other directions' R whole; each seat's own block always kept):")
    print()
    radii = (0.3, 0.6, 1.2, 1.8, 3.0, 4.2)
    print("| direction cut | " + " | ".join(f"{r / BAY_M:g} bays" for r in radii) + " |")
    print("|---|" + "---|" * len(radii))
    _, _, tracks = rows[0]
    all_dirs = ("vertical", "lateral", "torsion")
    for d in all_dirs:
        cells = []
        for radius in radii:
            e = _split_errors(tracks, fe, d, radius)
            cells.append(f"{100 * e[int(np.argmax(np.abs(e)))]:+.2f} %")
        print(f"| {d} | " + " | ".join(cells) + " |")
    print(flush=True)


def sixty_bay_table() -> dict:
    """The paper's own 303 modes per rail on its 60 bays: the largest static error with R."""
    case = resolve_case({"preset": "paper", "run": {"gravity_m_per_s2": 0.0}})
    positions = {"over a sleeper": 30.5 * BAY_M, "mid-span": 30.0 * BAY_M}
    fe = {(w, f): fe_head_response(case, positions[w], f) for w, f in LOADS}
    tracks = {w: Track(case, x) for w, x in positions.items()}
    print("The paper's 303 modes per rail on 60 bays, the largest of the 8 static errors:")
    print()
    print("| R kept | largest error |")
    print("|---|---|")
    rows = [("none (modes alone)", {"part": "none"})]
    rows += [(f"cross terms within {r:g} m", {"radius_m": r}) for r in (0.6, 1.2, 1.8)]
    rows += [("whole R", {})]
    largest = {}
    for name, args in rows:
        e = static_errors(tracks, fe, **{"part": "full", **args})
        largest[name] = 100 * e[int(np.argmax(np.abs(e)))]
        print(f"| {name} | {largest[name]:+.3f} % |")
    print(flush=True)
    return largest


def _split_errors(tracks, fe, direction, radius) -> list:
    """Errors with R = the other directions whole + ``direction`` within ``radius``."""
    others = [d for d in ("vertical", "lateral", "torsion") if d != direction]
    out = []
    for w, f in LOADS:
        tr = tracks[w]
        full = tr.residual("full", directions=others)
        cut = tr.residual("full", radius_m=radius, directions=[direction])
        res = tuple(a + b for a, b in zip(full, cut))
        motion = _head_quantities(tr, tr.solve(_axis_force(tr, f), res))
        for q in QUANTITIES[f]:
            out.append(motion[q] / fe[(w, f)][q] - 1.0)
    return out


# ---------------------------------------------------------------------------------------------
# 2. Receptance against Heckl
# ---------------------------------------------------------------------------------------------
RECEPTANCE_CUTOFFS = {"paper's 101 modes": None, "3 kHz": 3000.0, "5 kHz": 5000.0}


def receptance_table() -> None:
    heckl = heckl_receptance(F_ALL, [(0.3, 0.3), (0.0, 0.0)])
    heckl = {"over a sleeper": heckl[:, 0], "mid-span": heckl[:, 1]}
    band = F_BAND[(F_BAND >= 50.0) & (F_BAND <= 1600.0)]
    in_band = np.isin(F_ALL, band)
    print("Receptance against Heckl (half-track, 60 bays), in decades of the magnitude ratio:")
    print("median over 50 Hz - 1.6 kHz; worst third-octave band mean (its centre); the")
    print("equivalent pad (no internal state) against + R over the grid: largest (where), median")
    print()
    print(
        "| rail modes | position | median: modes, + R, + R within 2 bays | worst band: modes |"
        " + R | + R within 2 bays | equivalent pad against + R |"
    )
    print("|---|---|---|---|---|---|---|")
    for label, cut in RECEPTANCE_CUTOFFS.items():
        rail = {} if cut is None else {"max_frequency_hz": cut}
        case = resolve_case({"preset": "paper", "track": {"rails": 1}, "rail": rail})
        ref = point_and_transfer_over_and_between_sleepers(case, F_ALL)
        for where, x in (("over a sleeper", ref["x_sleeper_m"]), ("mid-span", ref["x_mid_span_m"])):
            tr = Track(case, x)
            force = tr.t_head[2]  # a unit vertical head force
            key = "over_sleeper" if where == "over a sleeper" else "mid_span"
            h = {"none": ref[key]}
            h["full"] = tr.frequency_response(force, tr.residual("full"), 2.0 * math.pi * F_ALL)
            h["full"] = h["full"] @ tr.t_head[2]
            near = tr.residual("full", radius_m=2 * BAY_M)
            h["near"] = tr.frequency_response(force, near, 2.0 * math.pi * F_ALL) @ tr.t_head[2]
            equivalent = tr.frequency_response(
                force, tr.residual("full"), 2.0 * math.pi * F_ALL, equivalent_pad=True
            )
            deviation = np.abs(np.log10(np.abs(equivalent @ tr.t_head[2] / h["full"])))
            # R = 0 is railcyc's receptance (its cyclic solution), checked at a few frequencies
            few = slice(None, None, 40)
            mine = tr.frequency_response(force, tr.residual("none"), 2.0 * math.pi * F_ALL[few])
            assert np.abs(mine @ tr.t_head[2] - ref[key][few]).max() < 1e-8 * np.abs(ref[key]).max()
            parts = ("none", "full", "near")
            medians, worsts = {}, {}
            for part in parts:
                err = np.abs(np.log10(np.abs(h[part] / heckl[where])))
                medians[part] = float(np.median(err[in_band]))
            cells = [", ".join(f"{medians[part]:.4f}" for part in parts)]
            for part in parts:
                worst, centre = 0.0, 0.0
                for lo, hi in nominal_third_octave_bands():
                    sel = (F_ALL >= lo) & (F_ALL < hi)
                    ratio = np.abs(h[part][sel]).mean() / np.abs(heckl[where][sel]).mean()
                    if abs(math.log10(ratio)) > abs(worst):
                        worst, centre = math.log10(ratio), math.sqrt(lo * hi)
                worsts[part] = worst
                cells.append(f"{worst:+.3f} ({centre:.0f} Hz)")
            i = int(np.argmax(deviation))
            FINDINGS.setdefault("receptance", {}).setdefault(label, {})[where] = {
                "median_decades": medians,
                "worst_band_decades": worsts,
                "equivalent_pad_largest_decades": float(deviation[i]),
            }
            cells.append(f"{deviation[i]:.4f} ({F_ALL[i]:.0f} Hz), {np.median(deviation):.4f}")
            print(f"| {label} ({tr.n_r}) | {where} | " + " | ".join(cells) + " |", flush=True)
    print()


# ---------------------------------------------------------------------------------------------
# 3. The structure of R
# ---------------------------------------------------------------------------------------------
def structure_tables() -> None:
    print("R's cross terms between the seat at 0 and the seat j bays on, over its own (axis")
    print("components: vertical w_z w_z, lateral w_y w_y, torsion psi_x psi_x; 20-bay ring):")
    print()
    js = (1, 2, 3, 5, 10)
    print("| modes | direction | own R | " + " | ".join(f"j = {j}" for j in js) + " |")
    print("|---|---|---|" + "---|" * len(js))
    for label, cut in CUTOFFS.items():
        model = build_model(static_case(cut))
        x = (np.arange(0, 11) + 0.5) * BAY_M
        r = residual_flexibility(model, x[:1], x)[0]  # (11, 5, 5)
        for d, c in (("vertical", 1), ("lateral", 0), ("torsion", 2)):
            own = r[0, c, c]
            unit = "m/N" if c < 2 else "rad/(N m)"
            cells = [f"{r[j, c, c] / own:+.3f}" for j in js]
            print(f"| {label} | {d} | {own:.3g} {unit} | " + " | ".join(cells) + " |")
    print(flush=True)

    # the series stiffnesses and the internal state's rates
    hertz = build_model(resolve_case({"preset": "paper"})).contact
    load = 1.0e5  # the static wheel load (docs/paper-case.md)
    k_hertz = 1.5 * hertz["hertz_constant_n_per_m1_5"] ** (2 / 3) * load ** (1 / 3)
    step = 2.0e-5  # the paper preset's RK4 step
    print("Series stiffnesses and the rates of the internal state (pad Kelvin-Voigt + R):")
    print(f"(pad 3e8 N/m vertical; Hertz tangent stiffness at 100 kN {k_hertz:.3g} N/m; RK4 on a")
    print(f"real rate -lambda needs lambda h < 2.785, h = {step:g} s: lambda < {2.785 / step:.3g}")
    print("1/s)")
    print()
    print(
        "| modes | R_zz at a seat [m/N] | pad + R: R's share (vertical) | Hertz + R: R's share"
        " | rates u_x, u_y, u_z, own seat [1/s] | fastest, every seat coupled [1/s] |"
        " the same without the shear family's part |"
    )
    print("|---|---|---|---|---|---|---|")
    rates = FINDINGS["rates"] = {
        "step_s": step,
        "rk4_bound_1_per_s": 2.785 / step,
        "hertz_stiffness_n_per_m": k_hertz,
        "by_content": {},
    }
    for label, cut in CUTOFFS.items():
        case = static_case(cut)
        tr = Track(case, POSITIONS["mid-span"])
        r_pp, _, r_hh = tr.residual("full")
        r_zz = r_pp[2, 2]
        k_pz = tr.k_p[2, 2]
        head_zz = (tr.t_head @ r_hh @ tr.t_head.T)[2, 2]  # the same as at a seat: R(x, x)
        own = own_seat_rates(tr, r_pp[:6, :6])
        fastest = internal_rates(tr, r_pp)
        bending = internal_rates(tr, tr.residual("full", shear_family=False)[0])
        torsion_own = tr.residual("full", directions=["torsion"])[0][1, 1]
        rates["by_content"][label] = {
            "head_share": float(head_zz / (head_zz + 1 / k_hertz)),
            "own_seat_1_per_s": [float(own[c]) for c in (0, 1, 2)],
            "fastest_1_per_s": fastest,
            "without_shear_family_1_per_s": bending,
            # the lateral foot compliance the torsion's own R gives, over the lateral pad's
            "torsion_foot_over_lateral_pad": float(torsion_own * tr.k_p[1, 1]),
            # omega C_p / K_p of the vertical pad at 1 kHz
            "vertical_pad_loss_1khz": float(2e3 * math.pi * tr.c_p[2, 2] / tr.k_p[2, 2]),
        }
        print(
            f"| {label} | {r_zz:.3g} | {r_zz / (r_zz + 1 / k_pz):.3f} | "
            f"{head_zz / (head_zz + 1 / k_hertz):.3f} | "
            + ", ".join(f"{own[c]:.2g}" for c in (0, 1, 2))
            + f" | {fastest:.3g} | {bending:.3g} |"
        )
    print(flush=True)


def _rates(tr: Track, r_pp: np.ndarray):
    n_p = r_pp.shape[0]
    k = scipy.linalg.block_diag(*[tr.k_p] * (n_p // 6))
    c = scipy.linalg.block_diag(*[tr.c_p] * (n_p // 6))
    lam, vec = scipy.linalg.eig(np.eye(n_p) + k @ r_pp, c @ r_pp)
    finite = np.isfinite(lam) & (np.abs(lam) < 1e14)
    return lam[finite].real, vec[:, finite]


def internal_rates(tr: Track, r_pp: np.ndarray) -> float:
    """The fastest decay rate of the pad forces g with the rail and sleepers held: the pads
    are Kelvin-Voigt, g = -K_p (u - S s) - C_p (u' - S s'), and u = A q + R g, so
    C_p R g' + (I + K_p R) g = (forcing): rates of (I + K_p R) v = lambda C_p R v (the pad's
    undamped components are algebraic: infinite eigenvalues)."""
    lam, _ = _rates(tr, r_pp)
    return float(np.abs(lam).max())


def own_seat_rates(tr: Track, r_own: np.ndarray) -> dict:
    """The rates of one seat's pad with its own R alone, by the pad force component that
    dominates each eigenvector (0 u_x, 1 u_y, 2 u_z)."""
    lam, vec = _rates(tr, r_own)
    return {int(np.argmax(np.abs(v))): abs(rate) for rate, v in zip(lam, vec.T)}


def closed_form_check() -> None:
    """The closed-form ring flexibility against the modal sum of the ring's own modes (both
    Timoshenko families) to a high cut-off: the difference is the tail beyond it."""
    case = static_case(None)
    model = build_model(case)
    x = np.array([0.3, 0.9, 2.1, 6.0])
    g = ring_static_flexibility(
        model.rail, model.length_m, np.subtract.outer(x, x), ("vertical", "lateral", "torsion")
    )
    bending = g - shear_family_flexibility(model.rail, model.length_m, x, x)
    for title, reference, shear in (
        (
            "Closed form against the ring's modal sum (both families), largest entry difference:",
            g,
            True,
        ),
        (
            "The same for the bending modes alone against the closed form minus the shear family:",
            bending,
            False,
        ),
    ):
        print(title)
        for cut in (5.0e4, 2.0e5):
            rail = RailSection(**dict(case["rail"], max_frequency_hz=cut, shear_family=shear))
            basis = rail_modal_basis(rail, model.length_m)
            s = retained_flexibility(basis, x, x)
            rel = np.abs(s - reference).max() / np.abs(reference).max()
            print(
                f"  modes to {cut / 1e3:.0f} kHz ({basis.n_modes}): {rel:.2e} of the largest entry"
            )
    print(flush=True)


# ---------------------------------------------------------------------------------------------
# The page's blocks (a slow source of docs/page_numbers.py)
# ---------------------------------------------------------------------------------------------
#: The blocks of validation.md each function's printed tables fill, in the order printed.
TABLE_BLOCKS = {
    "static_tables": ("static", "parts", "directions"),
    "structure_tables": ("cross_terms", "rates"),
    "receptance_table": ("receptance",),
}


def _tables(text: str) -> list:
    """The markdown tables of a printed text, each as its lines joined."""
    tables, current = [], []
    for line in text.splitlines() + [""]:
        if line.startswith("|"):
            current.append(line)
        elif current:
            tables.append("\n".join(current))
            current = []
    return tables


def measure() -> dict:
    """Every table the page quotes, as the functions above print it, and the 60-bay errors."""
    import contextlib
    import io

    out: dict = {"tables": {}}
    for name, blocks in TABLE_BLOCKS.items():
        printed = io.StringIO()
        with contextlib.redirect_stdout(printed):
            globals()[name]()
        tables = _tables(printed.getvalue())
        assert len(tables) == len(blocks), (name, len(tables))
        out["tables"].update(zip(blocks, tables))
    with contextlib.redirect_stdout(io.StringIO()):
        out["sixty_bay_largest_pct"] = sixty_bay_table()
    out["findings"] = FINDINGS
    return out


def _first_within_bar(largest: dict, label: str):
    """The first of the cross-term rows whose largest static error for ``label`` meets the bar."""
    for name, errors in largest.items():
        if name.startswith("+ cross terms") and abs(errors[label]) <= STATIC_BAR_PCT:
            return name
    return None


#: The page's names of the static table's quantities.
QUANTITY_NAMES = {
    "lateral_m": "lateral displacement",
    "vertical_m": "deflection",
    "roll_rad": "roll",
}


def _prose_blocks(output: dict) -> dict:
    """The findings between the tables, every number from the measured output."""
    f = output["findings"]
    parts = f["parts_largest_pct"]
    labels = list(CUTOFFS)
    paper, rest = labels[0], labels[1:]
    paper_row = _first_within_bar(parts, paper)
    nearest = "+ cross terms within 0.3 m (load to its nearest seats)"
    if all(abs(parts[nearest][lab]) <= STATIC_BAR_PCT for lab in rest):
        rest_text = f"from {rest[0]} on the load's coupling to its nearest seats suffices"
    else:
        rest_text = f"from {rest[0]} on, " + ", ".join(
            f"{lab}: {_first_within_bar(parts, lab)}" for lab in rest
        )
    paper_text = paper_row.removeprefix("+ ") if paper_row else "more than any cut of the table"
    parts_findings = (
        "The load point's own R alone overshoots (the last column of the static table above, "
        "from the free ring's tail, is the same correction), and the seats' own R barely helps: "
        "the truncated modes' compliance at the load is carried by the nearby seats, and what "
        "closes the gap is the cross terms between the load and the seats next to it, then "
        f"between neighbouring seats. With the paper's content the bar ({STATIC_BAR_PCT:g} %) "
        f"needs the {paper_text}; {rest_text}."
    )
    shear = max(abs(v) for v in parts["whole R without the thickness-shear family's part"].values())
    shear_findings = (
        "The thickness-shear family, which no preset's basis holds (`rail.shear_family = "
        "false`), carries a part of R that no cut-off removes (most of the section rotation's "
        f"flexibility under a moment); it moves the static answers by up to {shear:.2f} %. Per "
        "direction, the paper's content, one direction's cross terms cut at a radius and the "
        "others' whole (each seat's own block kept):"
    )
    alone = f["static_modes_alone_pct"][paper]
    worst = max(alone, key=lambda k: abs(alone[k]))
    where, force, quantity = worst.split(", ")
    where = "at mid-span" if where == "mid-span" else where
    rates = f["rates"]
    paper_rates = rates["by_content"][paper]
    torsion_findings = (
        "The torsion's cross terms matter furthest (the per-direction table): the largest error "
        f"of the modes alone is the {QUANTITY_NAMES[quantity]} under the {force} load {where} "
        f"({abs(alone[worst]):.1f} %), and the torsion's own R, at the foot h_foot below the "
        f"axis, is {100 * paper_rates['torsion_foot_over_lateral_pad']:.1f} % of the lateral "
        "pad's compliance there."
    )
    rec = f["receptance"]
    rec_paper = next(iter(rec.values()))
    median = max(v["median_decades"]["full"] for v in rec_paper.values())
    band = max(abs(v["worst_band_decades"]["full"]) for v in rec_paper.values())
    meets = median <= 0.02 and band <= 0.05  # tests/test_receptance.py's bars
    receptance_findings = (
        f"The paper's 101 modes with R {'meet' if meets else 'miss'} both receptance bars: "
        f"within {median:.4f} decades median and {band:.3f} in the worst band (the modes-only "
        "default's are in the receptance table above). The last column is the pads in series "
        "with R replaced by an equivalent pad without an internal state (next list)."
    )
    rates_intro = (
        "What a kernel implementation would live with (the same script; the paper preset's "
        f"step of {sci(rates['step_s'])} s, whose RK4 bound on a real rate is 2.785 / h = "
        f"{sci(rates['rk4_bound_1_per_s'])} 1/s; Hertz tangent stiffness at the 100 kN wheel "
        f"load {sci(rates['hertz_stiffness_n_per_m'])} N/m):"
    )
    bound = rates["rk4_bound_1_per_s"]
    by = rates["by_content"].values()
    every = [
        name
        for c, name in enumerate(("longitudinal", "lateral", "vertical"))
        if all(v["own_seat_1_per_s"][c] > bound for v in by)
    ]
    all_rates = [r for v in by for r in v["own_seat_1_per_s"] + [v["fastest_1_per_s"]]]
    fastest = max(v["fastest_1_per_s"] for v in by)
    pad_item = (
        "- The pads are Kelvin-Voigt; with R in series the pad force g becomes an internal "
        "state per seat component (C_p R g' + (I + K_p R) g = forcing, from u = A q + R g), "
        "whose rates (the table) are faster than RK4 allows at the step of "
        f"{sci(rates['step_s'])} s ({' and '.join(every) or 'none'} at every cut-off: a step "
        f"of {sci(2.785 / fastest, 1)} s would be needed; the pads' undamped rotations are "
        "algebraic). "
        "The state cannot ride on the explicit RK4. With time constants of "
        f"{1e6 / max(all_rates):.1f}-{1e6 / min(all_rates):.0f} us it can be eliminated by an "
        "equivalent pad coupling the seats, K_eff = K_p (I + R K_p)^-1 and "
        "C_eff = (I + K_p R)^-1 C_p (I + R K_p)^-1, the series impedance to first order in "
        "frequency: its error is second order in omega C_p / K_p "
        f"({paper_rates['vertical_pad_loss_1khz']:.1f} for the vertical pad at 1 kHz) weighted "
        "by K_p R, up to "
    )
    eq = max(
        (v["equivalent_pad_largest_decades"], where)
        for content in rec.values()
        for where, v in content.items()
    )
    pad_item += (
        f"{eq[0]:.4f} decades of the receptance ({100 * (10 ** eq[0] - 1):.1f} %, {eq[1]}; the "
        "receptance table's last column). Exact instead: integrate the state implicitly or "
        "exponentially over the step (it is linear with constant coefficients). The "
        "longitudinal rate comes from the shear family's part of R (h_foot^2 R_psi_y psi_y) "
        "and is about the same at every cut-off (within "
        f"{100 * (fastest / min(v['fastest_1_per_s'] for v in by) - 1):.0f} %); without that "
        f"part it would be faster ({sci(paper_rates['without_shear_family_1_per_s'])} 1/s with "
        "the paper's content)."
    )
    contact_item = (
        "- The contact: R at the head takes "
        f"{100 * paper_rates['head_share']:.0f} % of the compliance of Hertz + R in series "
        "with the paper's content (a massless spring in series with Hertz), so the Hertz law "
        "becomes implicit: a scalar equation per wheel per stage, "
        "N = C_H (delta - R_hh N - sum of R_hp g over the seats within 2 bays)^1.5, with the "
        "seats' forces in turn depending on N through R_ph (a small local solve). R_hh is the "
        "same everywhere on the ring and R_hp depends only on the distance to the seat, so one "
        "table R(d) (5 x 5 per distance) serves the moving wheel. The creep forces' directions "
        "would need the same, and the creepages the rate of the residual deformation: not "
        "worked out."
    )
    sixty = output["sixty_bay_largest_pct"]
    two_bays = parts["+ cross terms within 2 bays"][paper]
    rec_near_median = max(v["median_decades"]["near"] for v in rec_paper.values())
    rec_near_band = max(abs(v["worst_band_decades"]["near"]) for v in rec_paper.values())
    one_bay = parts["+ cross terms within 1 bay"][rest[0]]
    summary = (
        "So it buys the static and receptance convergence far more cheaply than modes: with the "
        "paper's 303 modes per rail and R coupled within 2 bays, the static errors are within "
        f"{abs(sixty['cross terms within 1.2 m']):.2f} % on 60 bays and {abs(two_bays):.2f} % "
        f"on 20 (bar {STATIC_BAR_PCT:g} %) and the receptance within {rec_near_median:.4f} "
        f"decades median and {rec_near_band:.3f} per band (bars 0.02 and 0.05). R is "
        "quasi-static, so it stands for the left-out modes' stiffness but not their inertia, "
        "which is right only well below the lowest left-out mode; the receptance checks only "
        "the vertical, and the prototype below checks the impact for the vertical plane only. "
        f"R at {rest[0]} in every direction ({f['static_modes'][rest[0]]} modes per rail on "
        f"the 20 bays) is statically within {abs(one_bay):.2f} % with R coupled within one bay."
    )
    return {
        "parts_findings": parts_findings,
        "shear_findings": shear_findings,
        "torsion_findings": torsion_findings,
        "receptance_findings": receptance_findings,
        "rates_intro": rates_intro,
        "rates_findings": pad_item + "\n" + contact_item,
        "summary": summary,
    }


def render_blocks(output: dict) -> dict:
    """The tables of validation.md, "A residual-flexibility correction instead of modes", the
    sentence on the paper's own ring and the findings between them."""
    e = list(output["sixty_bay_largest_pct"].values())
    sixty = (
        "On the paper's own ring (60 bays, 303 modes per rail) the largest error is "
        f"{e[0]:+.2f} % with the modes alone, {e[1]:+.2f} % with the cross terms within 1 bay, "
        f"{e[2]:+.3f} % within 2, {e[3]:+.3f} % within 3 and {abs(e[4]):.3f} % with the whole R."
    )
    return {**output["tables"], "sixty_bay": sixty, **_prose_blocks(output)}


if __name__ == "__main__" and "--json" in sys.argv:
    script_main(__doc__, measure, render_blocks)
elif __name__ == "__main__":
    t0 = time.perf_counter()
    closed_form_check()
    static_tables()
    sixty_bay_table()
    structure_tables()
    receptance_table()
    print(f"wall {time.perf_counter() - t0:.0f} s")
