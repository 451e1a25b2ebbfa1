"""Frequency-domain receptance of the track of a case, from the same modal model the kernel steps.

With the vehicle absent, ``V = 0`` and every ballast support in contact, the track is linear and
its equations (docs/model.md sections 2-5 and 8) read, in the mass-normalised modal coordinates of
the rails and the sleepers,

    M q'' + C q' + K q = b F(t),      M = I,

with ``K`` and ``C`` assembled exactly as the kernel's right-hand side builds its forces:

* rails: ``diag(omega_r^2)`` and ``diag(2 xi_r omega_r)`` per rail;
* railpads: the 6x6 ``K_p``, ``C_p`` between the rail-foot point ``T(-h_foot) Phi(x_seat)`` and
  the sleeper's seat shape, at every seat ``x_seat = (j + 1/2) L_b + offset``;
* sleepers: ``diag(omega^2)`` and their modal damping matrix, plus every ground support as a
  linear spring-damper (gaps ignored: all in contact).

A vertical unit force at the top of the rail head at ``x_exc`` is ``b = T(h_head)^T e_z`` at the
rail axis, i.e. ``Phi_z(x_exc)`` on the modes of the loaded rail.  For each frequency
``(K - omega^2 M + i omega C) q = b`` is solved and the vertical rail-head displacement at the
response points is the receptance ``H = u_z / F`` (m/N, time dependence ``exp(i omega t)``: a
static compliance is real and positive, a lightly damped resonance has phase ``-pi/2``).

The system is solved either as assembled (``method="direct"``) or, by default, split exactly by
the ring's bay-to-bay symmetry into one small block per Bloch index (``"cyclic"``, see
``_cyclic_receptance``); the two agree to round-off and the second is 30-50 times faster.

The half-track (``track.rails = 1``) is the symmetric half of the track under a symmetric load;
with two rails the force acts on one rail (``rail``) and the response is read on that rail.

Entry points: ``track_receptance`` (one load, any response points), ``receptance_matrix`` (many
loads and responses), ``point_and_transfer_over_and_between_sleepers`` (the usual curves) and
``write_receptance`` (CSV + PNG, for the ``railcyc receptance`` command).  docs/receptance.md
compares the result with Heckl's Green's-function method.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Optional, Sequence, Union

import numpy as np
import threadpoolctl

from .. import _core
from ..errors import CaseError, check_choice, check_count, check_finite_number
from ..model.assembly import seat_layout
from ..model.modal import ModalBasis, pinned_pinned_hz
from ..model.residual import head_coupling, wrap_distance
from ..run.output import make_output_folder

__all__ = [
    "track_model",
    "assemble_linear_track",
    "track_receptance",
    "receptance_matrix",
    "point_and_transfer_over_and_between_sleepers",
    "receptance_peaks",
    "write_receptance",
    "DEFAULT_FREQUENCIES_HZ",
]

#: The default frequency grid of ``write_receptance``: 800 points, log-spaced, 10 Hz to 3 kHz
#: (0.7 % steps: the pinned-pinned peak's half-power width is about 2 %).
DEFAULT_FREQUENCIES_HZ = np.geomspace(10.0, 3000.0, 800)

#: Curves of ``point_and_transfer_over_and_between_sleepers``: (key, CSV/legend label).
CURVES = (
    ("over_sleeper", "point, over a sleeper"),
    ("mid_span", "point, mid-span"),
    ("transfer_one_bay", "transfer, over a sleeper to the next sleeper"),
    ("transfer_one_bay_mid_span", "transfer, mid-span to the next mid-span"),
)


def _section_matrix(z: float) -> np.ndarray:
    """T(z) of docs/model.md section 3 (6 x 5), from the kernel: motion of the section point at
    height z per axis component ``(w_y, w_z, psi_x, psi_y, psi_z)``."""
    return _core.section_matrix(float(z))


def track_model(case):
    """The track of a resolved case as ``model.build_model`` builds it (the vehicle and the
    contact are built too but a receptance does not use them).  A built model is accepted as
    it is.  Ballast gaps are left out: every support is in contact."""
    from ..model.assembly import Model, build_model

    if isinstance(case, Model):
        model = case
    elif isinstance(case, dict):
        model = build_model(case)
    else:
        raise CaseError(f"case = {case!r}: expected a resolved case (dict) or a Model")
    return model


def assemble_linear_track(case) -> dict:
    """Modal stiffness and damping matrices of the linear track of a case (no vehicle).

    Returns a dict: ``stiffness``, ``damping`` (n, n) real arrays over the coordinates in the
    kernel's order (rail 0 modes, rail 1 modes, then each sleeper's coordinates), ``n_rail_modes``
    (per rail), ``rails``, ``model``.  The mass matrix is the identity.

    With ``rail.residual_flexibility`` the pads are the kernel's equivalent pads (the pads in
    series with R, coupling seats up to two bays apart), and ``residual`` holds what the head
    force adds (``_residual_terms``); without it ``residual`` is None.
    """
    model = track_model(case)
    basis = model.basis
    n_r = basis.n_modes
    rails = model.rails
    n_sub = [s.n_q for s in model.sleepers]
    n = rails * n_r + sum(n_sub)
    k = np.zeros((n, n))
    c = np.zeros((n, n))
    omega = basis.omega_rad_s
    for r in range(rails):
        idx = np.arange(r * n_r, (r + 1) * n_r)
        k[idx, idx] = omega**2
        c[idx, idx] = 2.0 * basis.damping_ratio * omega
    t_foot = _section_matrix(-model.rail.foot_below_axis_m)
    kp, cp = np.asarray(model.pad_stiffness), np.asarray(model.pad_damping)
    bay = model.case["track"]["bay_length_m"]
    offset = rails * n_r
    # every seat in the kernel's global order: (position, rail, coordinates, relative motion)
    seats = []
    for j, s in enumerate(model.sleepers):
        sub = np.arange(offset, offset + s.n_q)
        k[np.ix_(sub, sub)] += s.linear_stiffness_matrix()
        c[np.ix_(sub, sub)] += s.linear_damping_matrix()
        x_seats = (j + 0.5) * bay + np.asarray(s.seat_offset_x_m)
        phi, _ = basis.shapes(x_seats)  # (n_seats, n_r, 5)
        for seat in range(s.n_seats):
            rail = int(s.seat_rail[seat])
            if rail >= rails:
                raise CaseError(
                    f"sleeper {j} seat {seat} is on rail {rail}, but the track has {rails} rail(s)"
                )
            a_rail = t_foot @ phi[seat].T  # (6, n_r): foot motion per mode
            b = np.hstack([a_rail, -np.asarray(s.seat_shapes[seat])])  # relative motion
            seats.append((float(x_seats[seat]), rail, np.r_[rail * n_r : (rail + 1) * n_r, sub], b))
        offset += s.n_q
    residual = None
    if model.residual is None:
        for _, _, idx, b in seats:
            k[np.ix_(idx, idx)] += b.T @ kp @ b
            c[np.ix_(idx, idx)] += b.T @ cp @ b
    else:
        residual = _residual_terms(model, seats, n, k, c)
    return {
        "stiffness": k,
        "damping": c,
        "n_rail_modes": n_r,
        "rails": rails,
        "model": model,
        "residual": residual,
    }


def _residual_terms(model, seats: list, n: int, k: np.ndarray, c: np.ndarray) -> dict:
    """Adds the kernel's equivalent pads to ``k`` and ``c`` (in place) and returns what a head
    force adds with R, as the kernel's right-hand side has it (docs/residual-flexibility.md):

    an upward unit force at the head at ``x_f`` moves the foot of seat k by ``r_k(x_f)``, so
    the pads' forces are ``F = (K_eff + i w C_eff) B x + K_eff r f``, with ``B x`` the seats'
    relative foot motions; the head at ``x`` moves by its modes, by ``-r(x)^T F`` and by
    ``R_hh(x - x_f) f``.  Returns ``seat_motion`` B (6 n_seats, n), the equivalent pads
    ``pad_stiffness`` and ``pad_damping`` (6 n_seats, 6 n_seats), ``seat_x_m`` and
    ``seat_rail``."""
    n_seats = len(seats)
    b_all = np.zeros((6 * n_seats, n))
    for m, (_, _, idx, b) in enumerate(seats):
        b_all[6 * m : 6 * m + 6, idx] = b
    pads = _dense_residual_pads(model)
    k += b_all.T @ pads["pad_stiffness"] @ b_all
    c += b_all.T @ pads["pad_damping"] @ b_all
    return {"seat_motion": b_all, **pads}


def _foot_per_head(model, residual: dict, x_m: np.ndarray, rail: int) -> np.ndarray:
    """(6 n_seats, n_x): r(x), the seats' foot motion per unit upward head force at each
    ``x_m`` on ``rail`` (zero at the seats of the other rail and beyond R's band)."""
    d = wrap_distance(residual["seat_x_m"][:, None] - x_m[None, :], model.length_m)
    foot, _ = head_coupling(model.residual, d.ravel())
    foot = foot.reshape(d.shape + (6,))
    foot[residual["seat_rail"] != rail] = 0.0
    return np.ascontiguousarray(foot.transpose(0, 2, 1).reshape(-1, x_m.size))


def _residual_head_terms(model, residual: dict, x_exc, x_resp, rail: int) -> tuple:
    """R's head terms of both methods: ``r(x)`` at the excitations and the responses
    (``_foot_per_head``, (6 n_seats, n)) and the head's motion that bypasses the coordinates,
    ``R_hh(x_resp - x_exc) - r_exc^T K_eff r_resp`` (n_exc, n_resp)."""
    r_exc = _foot_per_head(model, residual, x_exc, rail)
    r_resp = _foot_per_head(model, residual, x_resp, rail)
    d = wrap_distance(x_resp[:, None] - x_exc[None, :], model.length_m)
    _, head = head_coupling(model.residual, d.ravel())
    direct = head.reshape(d.shape).T - r_exc.T @ residual["pad_stiffness"] @ r_resp
    return r_exc, r_resp, direct


def _complex_cyclic_coordinates(basis: ModalBasis):
    """The rail modes as travelling-wave coordinates, or None when the basis is not made of
    cyclic sine/cosine pairs.

    A cosine mode ``Phi_c = C cos kx + S sin kx`` and its sine partner ``Phi_s = -S cos kx +
    C sin kx`` (same harmonic, frequency and damping; docs/model.md section 2) span
    ``psi_+- = (Phi_c +- i Phi_s) / sqrt(2) = V_+- exp(+-i k x)``, ``V_+- = (C -+ i S) /
    sqrt(2)``: a unitary change of coordinates that keeps the modal stiffness and damping
    diagonal.  Returns (V (n_r, 5) complex, signed harmonic (n_r,), omega (n_r,), xi (n_r,)).
    """
    n_r = basis.n_modes
    used = np.zeros(n_r, dtype=bool)
    v, harmonic, omega, xi = [], [], [], []
    scale = max(float(np.abs(basis.cos_coef).max()), float(np.abs(basis.sin_coef).max()), 1e-300)
    for r in range(n_r):
        if used[r]:
            continue
        used[r] = True
        n = int(basis.harmonic[r])
        if n == 0:
            if np.any(basis.sin_coef[r] != 0.0):
                return None
            v.append(basis.cos_coef[r] + 0j)
            harmonic.append(0)
            omega.append(basis.omega_rad_s[r])
            xi.append(basis.damping_ratio[r])
            continue
        partners = [
            j
            for j in range(r + 1, n_r)
            if not used[j]
            and basis.harmonic[j] == n
            and basis.direction[j] == basis.direction[r]
            and basis.family[j] == basis.family[r]
            and basis.kind[j] != basis.kind[r]
        ]
        if not partners or {basis.kind[r], basis.kind[partners[0]]} != {"sin", "cos"}:
            return None
        j = partners[0]
        used[j] = True
        c, s = (r, j) if basis.kind[r] == "cos" else (j, r)
        cc, sc = basis.cos_coef[c], basis.sin_coef[c]
        if (
            not np.allclose(basis.cos_coef[s], -sc, rtol=0.0, atol=1e-12 * scale)
            or not np.allclose(basis.sin_coef[s], cc, rtol=0.0, atol=1e-12 * scale)
            or basis.omega_rad_s[c] != basis.omega_rad_s[s]
            or basis.damping_ratio[c] != basis.damping_ratio[s]
        ):
            return None
        for sign in (1, -1):
            v.append((cc - sign * 1j * sc) / math.sqrt(2.0))
            harmonic.append(sign * n)
            omega.append(basis.omega_rad_s[c])
            xi.append(basis.damping_ratio[c])
    return np.array(v), np.array(harmonic), np.array(omega), np.array(xi)


def _identical_sleepers(model) -> bool:
    first = model.sleepers[0]
    k0, c0 = first.linear_stiffness_matrix(), first.linear_damping_matrix()
    for s in model.sleepers[1:]:
        if s is first:
            continue
        if not (
            np.array_equal(s.seat_offset_x_m, first.seat_offset_x_m)
            and np.array_equal(s.seat_rail, first.seat_rail)
            and np.array_equal(s.seat_shapes, first.seat_shapes)
            and np.array_equal(s.linear_stiffness_matrix(), k0)
            and np.array_equal(s.linear_damping_matrix(), c0)
        ):
            return False
    return True


def _cyclic_receptance(model, freq, x_exc, x_resp, rail):
    """Receptances (n_f, n_exc, n_resp) by the ring's translation symmetry, or None.

    Every bay of the ring is the same (identical sleepers at ``(j + 1/2) L_b``), so in
    travelling-wave rail coordinates and the discrete Fourier transform of the sleeper
    coordinates over the sleepers (both unitary) the track's equations split exactly into one
    small block per Bloch index mu = 0 .. N_b - 1: the rail waves of harmonic ``n = mu (mod
    N_b)`` and the sleeper wave ``mu``.  A pad at sleeper j couples wave n and sleeper wave mu
    with the phase ``exp(2 pi i (n - mu) j / N_b)``, whose sum over j is ``N_b delta``, hence
    the ``sqrt(N_b)`` below.  The same equations as ``assemble_linear_track``, solved in blocks
    of a few to a few tens of coordinates instead of one matrix of hundreds.
    """
    coords = _complex_cyclic_coordinates(model.basis)
    if coords is None or not _identical_sleepers(model):
        return None
    v, harmonic, omega, xi = coords
    n_b = model.case["track"]["bays"]
    bay = float(model.case["track"]["bay_length_m"])
    length = model.length_m
    sleeper = model.sleepers[0]
    rails, n_q = model.rails, sleeper.n_q
    mu = np.mod(harmonic, n_b)
    # slot of every (rail, wave) in its block
    counts = np.bincount(mu, minlength=n_b)
    n_rail_slots = int(counts.max())
    slot = np.zeros(harmonic.size, dtype=int)
    seen = np.zeros(n_b, dtype=int)
    for m, b in enumerate(mu):
        slot[m], seen[b] = seen[b], seen[b] + 1
    nb = rails * n_rail_slots + n_q
    k = np.zeros((n_b, nb, nb), dtype=complex)
    c = np.zeros((n_b, nb, nb), dtype=complex)
    mass = np.zeros((n_b, nb))
    for r in range(rails):
        cols = r * n_rail_slots + slot
        k[mu, cols, cols] = omega**2
        c[mu, cols, cols] = 2.0 * xi * omega
        mass[mu, cols] = 1.0
    # unused slots: a unit spring on a massless coordinate, decoupled from everything
    pad_slot = mass[:, : rails * n_rail_slots] == 0.0
    blocks, slots = np.nonzero(pad_slot)
    k[blocks, slots, slots] = 1.0
    sub = slice(rails * n_rail_slots, nb)
    k[:, sub, sub] += sleeper.linear_stiffness_matrix()
    c[:, sub, sub] += sleeper.linear_damping_matrix()
    mass[:, sub] = 1.0
    t_foot = _section_matrix(-model.rail.foot_below_axis_m)
    wavenumber = 2.0 * math.pi * harmonic / length
    n_s = sleeper.n_seats
    # b[mu, s]: seat s's relative foot motion per block coordinate, the seat motions of the
    # ring being (1/sqrt(N_b)) sum_mu exp(2 pi i mu j / N_b) b[mu, s] z_mu at sleeper j
    b = np.zeros((n_b, n_s, 6, nb), dtype=complex)
    for seat in range(n_s):
        r = int(sleeper.seat_rail[seat])
        if r >= rails:
            raise CaseError(
                f"sleeper seat {seat} is on rail {r}, but the track has {rails} rail(s)"
            )
        x0 = 0.5 * bay + float(sleeper.seat_offset_x_m[seat])
        foot = math.sqrt(n_b) * (v @ t_foot.T) * np.exp(1j * wavenumber * x0)[:, None]  # (m, 6)
        b[mu, seat, :, r * n_rail_slots + slot] = foot
        b[:, seat, :, sub] = -np.asarray(sleeper.seat_shapes[seat])
    bh = np.conj(np.swapaxes(b, 2, 3))  # (n_b, n_s, nb, 6)
    if model.residual is None:
        # each seat's own pad
        kp, cp = np.asarray(model.pad_stiffness), np.asarray(model.pad_damping)
        for seat in range(n_s):
            bs, bhs = np.ascontiguousarray(b[:, seat]), np.ascontiguousarray(bh[:, seat])
            k += bhs @ kp @ bs
            c += bhs @ cp @ bs
    else:
        kp, cp = _bloch_pads(model, n_b, n_s)  # (n_b, n_s, n_s, 6, 6) each
        k += np.einsum("bsna,bstac,btcm->bnm", bh, kp, b)
        c += np.einsum("bsna,bstac,btcm->bnm", bh, cp, b)
    t_head = _section_matrix(model.rail.head_above_axis_m)[2]
    head = v @ t_head  # (m,)
    forces = np.zeros((n_b, nb, x_exc.size), dtype=complex)
    forces[mu, rail * n_rail_slots + slot] = np.conj(
        head[:, None] * np.exp(1j * np.outer(wavenumber, x_exc))
    )
    rows = np.zeros((n_b, x_resp.size, nb), dtype=complex)
    rows[mu, :, rail * n_rail_slots + slot] = head[:, None] * np.exp(
        1j * np.outer(wavenumber, x_resp)
    )
    rows_c = direct = None
    if model.residual is not None:
        # R's part of the head force, as assemble_linear_track's: the pads' force K_eff r(x)
        # on the coordinates, and -r^T (K_eff + i w C_eff) B and R_hh on the head's motion,
        # the seat vectors taken to Bloch components by the same unitary transform
        residual = _dense_residual_pads(model)
        r_exc, r_resp, direct = _residual_head_terms(model, residual, x_exc, x_resp, rail)
        k_eff, c_eff = residual["pad_stiffness"], residual["pad_damping"]
        bloch = _seat_bloch(k_eff @ r_exc, n_b, n_s)  # (n_b, n_s, 6, n_exc)
        forces -= np.einsum("bsna,bsae->bne", bh, bloch)
        # the Bloch components of K_eff r and C_eff r at the responses: (n_b, n_s, 6, n_resp)
        g_k, g_c = (_seat_bloch(pads @ r_resp, n_b, n_s) for pads in (k_eff, c_eff))
        rows = rows - np.einsum("bsar,bsam->brm", np.conj(g_k), b)
        rows_c = -np.einsum("bsar,bsam->brm", np.conj(g_c), b)
    out = np.empty((freq.size, x_exc.size, x_resp.size), dtype=complex)
    batch = max(1, int(4.0e6 // (n_b * nb * nb)))
    for start in range(0, freq.size, batch):
        w = 2.0 * math.pi * freq[start : start + batch]
        a = (
            k[None]
            - (w**2)[:, None, None, None] * (mass[:, :, None] * np.eye(nb))[None]
            + 1j * w[:, None, None, None] * c[None]
        )
        z = np.linalg.solve(a, np.broadcast_to(forces, (w.size,) + forces.shape))
        out[start : start + batch] = np.einsum("brk,fbke->fer", rows, z)
        if rows_c is not None:
            out[start : start + batch] += (
                1j * w[:, None, None] * np.einsum("brk,fbke->fer", rows_c, z)
            )
            out[start : start + batch] += direct[None]
    return out


def _dense_residual_pads(model) -> dict:
    """The equivalent pads of ``model.residual`` as dense (6 n_seats)^2 matrices, with the
    seats' positions and rails (global seat order), as ``_residual_terms`` gives them."""
    spec = model.residual
    seat_x, seat_rail = seat_layout(model.case, model.sleepers)
    n = 6 * seat_x.size
    k_eff, c_eff = np.zeros((n, n)), np.zeros((n, n))
    for (row, col), kb, cb in zip(spec["pad_pairs"], spec["pad_stiffness"], spec["pad_damping"]):
        k_eff[6 * row : 6 * row + 6, 6 * col : 6 * col + 6] = kb
        c_eff[6 * row : 6 * row + 6, 6 * col : 6 * col + 6] = cb
    return {
        "pad_stiffness": k_eff,
        "pad_damping": c_eff,
        "seat_x_m": seat_x,
        "seat_rail": seat_rail,
    }


def _seat_bloch(values: np.ndarray, n_b: int, n_s: int) -> np.ndarray:
    """(n_b, n_s, 6, ...) Bloch components of a vector over the seats (6 n_seats, ...), the
    seats sleeper by sleeper: (1/sqrt(N_b)) sum_j exp(-2 pi i mu j / N_b) v[j, s]."""
    v = values.reshape((n_b, n_s, 6) + values.shape[1:])
    return np.fft.fft(v, axis=0, norm="ortho")


def _bloch_pads(model, n_b: int, n_s: int) -> tuple[np.ndarray, np.ndarray]:
    """The equivalent pads of ``model.residual`` per Bloch index, (n_b, n_s, n_s, 6, 6)
    stiffness and damping. They couple the seats of sleepers up to two bays apart and depend
    only on the sleepers' distance on a ring of identical sleepers, so that ``sum_D kappa(D)
    exp(-2 pi i mu D / N_b)`` (D the row's sleeper less the column's) is their block for Bloch
    index mu (averaged over the rows, which are the same)."""
    spec = model.residual
    pairs = np.asarray(spec["pad_pairs"])
    rows_j, rows_s = np.divmod(pairs[:, 0], n_s)
    cols_j, cols_s = np.divmod(pairs[:, 1], n_s)
    phase = np.exp(-2j * math.pi * np.outer(np.arange(n_b), rows_j - cols_j) / n_b)  # (n_b, p)
    out = []
    for blocks in (spec["pad_stiffness"], spec["pad_damping"]):
        per = np.zeros((n_b, n_s, n_s, 6, 6), dtype=complex)
        for p in range(pairs.shape[0]):
            per[:, rows_s[p], cols_s[p]] += phase[:, p, None, None] * blocks[p] / n_b
        out.append(per)
    return out[0], out[1]


def _head_rows(model, x_m, rail: int, n: int) -> np.ndarray:
    """(n_x, n): vertical rail-head displacement at ``x_m`` per unit coordinate."""
    n_r = model.basis.n_modes
    phi, _ = model.basis.shapes(x_m)  # (n_x, n_r, 5)
    t_head = _section_matrix(model.rail.head_above_axis_m)
    rows = np.zeros((phi.shape[0], n))
    rows[:, rail * n_r : (rail + 1) * n_r] = np.einsum("k,xrk->xr", t_head[2], phi)
    return rows


def _frequencies(frequencies_hz) -> np.ndarray:
    freq = np.atleast_1d(np.asarray(frequencies_hz, dtype=float))
    if freq.ndim != 1 or freq.size == 0:
        raise CaseError(f"frequencies_hz: expected a non-empty list of numbers, got {freq.shape}")
    for f in freq:
        check_finite_number("frequencies_hz (an entry)", float(f), low=0.0, low_inclusive=False)
    return freq


def _positions(name: str, values) -> np.ndarray:
    x = np.zeros(0) if values is None else np.atleast_1d(np.asarray(values, dtype=float))
    if x.ndim != 1:
        raise CaseError(f"{name}: expected a list of positions (m), got shape {x.shape}")
    for v in x:
        check_finite_number(f"{name} (an entry)", float(v))
    return x


def receptance_matrix(
    case, frequencies_hz, excitation_x_m, response_x_m, rail: int = 0, method: str = "auto"
) -> np.ndarray:
    """Complex vertical receptances (n_f, n_exc, n_resp) in m/N: rail-head displacement at each
    ``response_x_m`` under a unit vertical rail-head force at each ``excitation_x_m``, both on
    rail ``rail``.

    ``method``: ``"direct"`` solves the assembled system (``assemble_linear_track``) at each
    frequency; ``"cyclic"`` uses the ring's bay-to-bay symmetry to solve the same equations in
    one small block per Bloch index (identical sleepers needed); ``"auto"`` (default) takes
    ``"cyclic"`` when it applies, else ``"direct"``.  The two agree to round-off.
    """
    model = track_model(case)
    method = check_choice("method", method, ("auto", "direct", "cyclic"))
    rail = check_count("rail", rail, low=0, high=model.rails - 1)
    freq = _frequencies(frequencies_hz)
    x_exc = _positions("excitation_x_m", excitation_x_m)
    x_resp = _positions("response_x_m", response_x_m)
    if x_exc.size == 0:
        raise CaseError("excitation_x_m: expected at least one position")
    if method != "direct":
        out = _cyclic_receptance(model, freq, x_exc, x_resp, rail)
        if out is not None:
            return out
        if method == "cyclic":
            raise CaseError(
                "method = 'cyclic' needs identical sleepers and a basis of cyclic "
                "sine/cosine mode pairs; use 'direct'"
            )
    system = assemble_linear_track(model)
    k, c = system["stiffness"], system["damping"]
    n = k.shape[0]
    forces = _head_rows(system["model"], x_exc, rail, n).T  # (n, n_exc): T(h_head)^T e_z
    rows = _head_rows(system["model"], x_resp, rail, n)  # (n_resp, n)
    residual = system["residual"]
    rows_k = rows_c = direct = None
    if residual is not None:
        # R's part of the head force: through the equivalent pads onto the coordinates, and
        # directly onto the head's motion (_residual_terms)
        r_exc, r_resp, direct = _residual_head_terms(model, residual, x_exc, x_resp, rail)
        b_all, k_eff, c_eff = (
            residual[key] for key in ("seat_motion", "pad_stiffness", "pad_damping")
        )
        forces = forces - b_all.T @ (k_eff @ r_exc)
        # -r^T K_eff B and -r^T C_eff B: the head's motion per coordinate and per its rate
        rows_k = rows - r_resp.T @ k_eff @ b_all
        rows_c = -(r_resp.T @ c_eff @ b_all)
    out = np.empty((freq.size, x_exc.size, x_resp.size), dtype=complex)
    # Frequencies in batches: about 32 MB of dynamic-stiffness matrices at a time.
    batch = max(1, int(2.0e6 // (n * n)))
    eye = np.eye(n)
    # one BLAS thread: the batched solves of matrices of a few hundred gain nothing from more,
    # and on a loaded machine their threads' waiting made them 3 to 13 times slower (measured)
    with threadpoolctl.threadpool_limits(limits=1, user_api="blas"):
        for start in range(0, freq.size, batch):
            w = 2.0 * math.pi * freq[start : start + batch]
            a = k[None] - (w**2)[:, None, None] * eye[None] + 1j * w[:, None, None] * c[None]
            q = np.linalg.solve(a, np.broadcast_to(forces, (w.size,) + forces.shape))
            out[start : start + batch] = _head_motion(residual, rows, rows_k, rows_c, direct, w, q)
    return out


def _head_motion(residual, rows, rows_k, rows_c, direct, w, q):
    """(n_f, n_exc, n_resp) head motion from the coordinates ``q`` (n_f, n, n_exc)."""
    if residual is None:
        return np.einsum("rn,fne->fer", rows, q)
    return (
        np.einsum("rn,fne->fer", rows_k, q)
        + 1j * w[:, None, None] * np.einsum("rn,fne->fer", rows_c, q)
        + direct[None]
    )


def track_receptance(
    case,
    frequencies_hz,
    excitation_x_m: float,
    response_x_m: Optional[Sequence[float]] = None,
    rail: int = 0,
    method: str = "auto",
) -> dict:
    """Vertical point and transfer receptance of the track of a case (vehicle absent, linear).

    Parameters
    ----------
    case : a resolved case (dict, ``case.resolve_case``/``load_case``) or a built ``Model``.
    frequencies_hz : frequencies (Hz, > 0).
    excitation_x_m : position of the unit vertical force on the rail head (m, wrapped onto the
        ring; sleeper ``j`` sits at ``(j + 1/2) L_b``).
    response_x_m : optional list of positions for transfer receptances.
    rail : the loaded (and read) rail, 0 or 1 (0 on the half-track).
    method : ``"auto"``, ``"direct"`` or ``"cyclic"`` (see ``receptance_matrix``).

    Returns
    -------
    dict with
        ``frequency_hz`` (n_f,), ``excitation_x_m``, ``response_x_m`` (n_resp,), ``rail``;
        ``point_receptance_m_per_n`` (n_f,) complex, ``point_magnitude_m_per_n``,
        ``point_phase_rad``;
        ``transfer_receptance_m_per_n`` (n_f, n_resp) complex (n_resp may be 0),
        ``transfer_magnitude_m_per_n``, ``transfer_phase_rad``;
        ``rails``, ``n_rail_modes`` (per rail), ``max_rail_mode_hz``, ``ring_length_m``,
        ``bay_length_m``, ``pinned_pinned_hz`` (free-rail value, docs/model.md section 2).
    """
    model = track_model(case)
    x_exc = check_finite_number("excitation_x_m", excitation_x_m)
    x_resp = _positions("response_x_m", response_x_m)
    h = receptance_matrix(model, frequencies_hz, [x_exc], np.r_[x_exc, x_resp], rail, method)[:, 0]
    point, transfer = h[:, 0], h[:, 1:]
    return {
        "frequency_hz": _frequencies(frequencies_hz),
        "excitation_x_m": float(x_exc),
        "response_x_m": x_resp,
        "rail": int(rail),
        "point_receptance_m_per_n": point,
        "point_magnitude_m_per_n": np.abs(point),
        "point_phase_rad": np.angle(point),
        "transfer_receptance_m_per_n": transfer,
        "transfer_magnitude_m_per_n": np.abs(transfer),
        "transfer_phase_rad": np.angle(transfer),
        **_basis_info(model),
    }


def _basis_info(model) -> dict:
    track = model.case["track"]
    return {
        "rails": model.rails,
        "n_rail_modes": model.basis.n_modes,
        "max_rail_mode_hz": float(model.basis.frequency_hz.max()),
        "ring_length_m": model.length_m,
        "bay_length_m": float(track["bay_length_m"]),
        "pinned_pinned_hz": pinned_pinned_hz(model.rail, track["bay_length_m"]),
    }


def point_and_transfer_over_and_between_sleepers(case, frequencies_hz, rail: int = 0) -> dict:
    """The usual track receptances at the middle of the ring (rail ``rail``).

    Returns a dict with ``frequency_hz`` and complex receptances (m/N) ``over_sleeper`` (point,
    over sleeper ``j = bays // 2``), ``mid_span`` (point, half a bay further on),
    ``transfer_one_bay`` (force over sleeper j, response over sleeper j + 1) and
    ``transfer_one_bay_mid_span`` (mid-span to the next mid-span); the positions used
    (``x_sleeper_m``, ``x_mid_span_m``), and ``pinned_pinned_hz``, ``n_rail_modes``,
    ``max_rail_mode_hz``, ``rails``, ``bay_length_m``.
    """
    model = track_model(case)
    track = model.case["track"]
    bay = float(track["bay_length_m"])
    j = track["bays"] // 2
    sleeper = model.sleepers[j]
    seats = np.flatnonzero(np.asarray(sleeper.seat_rail) == rail)
    x_s = (j + 0.5) * bay + (float(sleeper.seat_offset_x_m[seats[0]]) if seats.size else 0.0)
    x_m = x_s + 0.5 * bay
    h = receptance_matrix(
        model, frequencies_hz, [x_s, x_m], [x_s, x_s + bay, x_m, x_m + bay], rail=rail
    )
    return {
        "frequency_hz": _frequencies(frequencies_hz),
        "over_sleeper": h[:, 0, 0],
        "mid_span": h[:, 1, 2],
        "transfer_one_bay": h[:, 0, 1],
        "transfer_one_bay_mid_span": h[:, 1, 3],
        "x_sleeper_m": x_s,
        "x_mid_span_m": x_m,
        "rail": int(rail),
        **_basis_info(model),
    }


def receptance_peaks(
    frequency_hz, receptance, minima: bool = False, prominence_decades: float = 0.02
) -> np.ndarray:
    """Frequencies (Hz) of the local maxima (``minima``: minima) of ``|receptance|``.

    Each extremum is refined by a parabola through the three samples around it in
    (log f, log |H|); ``prominence_decades`` (in log10 |H|) drops ripples.
    """
    from scipy.signal import find_peaks

    f = np.asarray(frequency_hz, dtype=float)
    y = np.log10(np.abs(np.asarray(receptance)))
    sign = -1.0 if minima else 1.0
    idx, _ = find_peaks(sign * y, prominence=prominence_decades)
    out = []
    lf = np.log(f)
    for i in idx:
        x0, x1, x2 = lf[i - 1 : i + 2]
        y0, y1, y2 = y[i - 1 : i + 2]
        # vertex of the parabola through three points (non-uniform spacing allowed)
        den = (x0 - x1) * (x0 - x2) * (x1 - x2)
        a = (x2 * (y1 - y0) + x1 * (y0 - y2) + x0 * (y2 - y1)) / den
        b = (x2**2 * (y0 - y1) + x1**2 * (y2 - y0) + x0**2 * (y1 - y2)) / den
        out.append(math.exp(-b / (2 * a)) if a != 0 else f[i])
    return np.asarray(out)


def write_receptance(
    case, out_dir: Union[str, Path], frequencies_hz: Optional[Sequence[float]] = None
) -> dict:
    """Write ``receptance.csv`` and ``receptance.png`` of a case's track into ``out_dir``.

    The curves are those of ``point_and_transfer_over_and_between_sleepers`` (rail 0).  The CSV
    has a header row and one row per frequency: ``frequency_hz`` then, for each curve,
    ``<curve>_magnitude_m_per_n`` and ``<curve>_phase_deg``.  The PNG shows the magnitudes
    log-log with the (free-rail) pinned-pinned frequency marked and the band above the highest
    retained rail mode shaded (no modal content there).

    Returns ``{"csv": Path, "png": Path, "peaks_hz": {curve: [Hz, ...]},
    "dips_hz": {curve: [...]}, "pinned_pinned_hz": float}``.
    """
    freq = DEFAULT_FREQUENCIES_HZ if frequencies_hz is None else frequencies_hz
    curves = point_and_transfer_over_and_between_sleepers(case, freq)
    out = Path(out_dir)
    make_output_folder(out)
    f = curves["frequency_hz"]
    columns, header = [f], ["frequency_hz"]
    for key, _ in CURVES:
        h = curves[key]
        columns += [np.abs(h), np.degrees(np.angle(h))]
        header += [f"{key}_magnitude_m_per_n", f"{key}_phase_deg"]
    csv_path = out / "receptance.csv"
    np.savetxt(
        csv_path,
        np.column_stack(columns),
        delimiter=",",
        header=",".join(header),
        comments="",
        fmt="%.9g",
    )

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, (ax, axp) = plt.subplots(
        2, 1, figsize=(8, 7), sharex=True, gridspec_kw={"height_ratios": [3, 1.3]}
    )
    styles = ("-", "-", "--", ":")
    for (key, label), style in zip(CURVES, styles):
        ax.loglog(f, np.abs(curves[key]), style, label=label)
        axp.semilogx(f, np.degrees(np.angle(curves[key])), style)
    pp = curves["pinned_pinned_hz"]
    top = curves["max_rail_mode_hz"]
    for a in (ax, axp):
        a.axvline(pp, color="0.5", lw=0.8, ls="-.")
        if f[-1] > top:
            a.axvspan(top, f[-1], color="0.92", zorder=0)
        a.grid(True, which="both", alpha=0.3)
    ax.text(
        pp,
        ax.get_ylim()[1],
        f" pinned-pinned {pp:.0f} Hz",
        va="top",
        ha="left",
        fontsize=8,
        color="0.3",
    )
    ax.set_ylabel("|receptance| [m/N]")
    axp.set_ylabel("phase [deg]")
    axp.set_xlabel("frequency [Hz]")
    axp.set_yticks([-180, -90, 0, 90, 180])
    ax.set_title(
        f"track receptance, {'half-track' if curves['rails'] == 1 else 'two rails'}"
        f", {curves['n_rail_modes']} rail modes (to {top:.0f} Hz"
        f"{'; grey: above them' if f[-1] > top else ''})",
        fontsize=10,
    )
    # beside the axes, so that the legend covers no curve
    ax.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.01, 1.0), frameon=False)
    fig.tight_layout()
    png_path = out / "receptance.png"
    fig.savefig(png_path, dpi=120, bbox_inches="tight")
    plt.close(fig)
    return {
        "csv": csv_path,
        "png": png_path,
        "peaks_hz": {key: receptance_peaks(f, curves[key]).tolist() for key, _ in CURVES[:2]},
        "dips_hz": {
            key: receptance_peaks(f, curves[key], minima=True).tolist() for key, _ in CURVES[:2]
        },
        "pinned_pinned_hz": pp,
    }
