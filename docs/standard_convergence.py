"""Convergence of the modes-only content the default preset had before the residual flexibility
R (every rail mode below 20 kHz, laterally below 4 kHz, no R, a step of 1.8e-5 s), the tables of
docs/validation.md, "Convergence of the standard preset". Every case here is the standard preset
with that content (``modes_only_standard``) unless it names its own; the standard preset's bars
with R are docs/residual_kernel.py's.

    python docs/standard_convergence.py            # about 15 minutes on 2 cores
    python docs/standard_convergence.py creep      # table 1's two-rail rows and table 3 (10 min)
    python docs/standard_convergence.py directions # table 2's errors with fewer modes per direction
    python docs/standard_convergence.py lateral    # the lateral cut-off's table
    python docs/standard_convergence.py static     # the static table

0. The half-track's hanging-sleeper impact against the cut-off frequency.
1. Hanging-sleeper impact (1 mm gap, 40 m/s; max and min contact force over the static load
   from two bays before the sleeper to three after), half-track on 60 bays and two rails on 20
   bays, the default against twice and four times its harmonics per direction.
2. Static head displacement and roll under a 10 kN lateral and a 100 kN vertical head force,
   over a sleeper and at mid-span, railcyc's assembled linear track against the independent
   finite-element track of tests/test_standard_preset.py, for the paper's 101 modes, the default
   and the paper's modes with a static (residual-flexibility) correction at the load point.
3. The lateral cut-off: the static errors and the two-rail impact at a 2 mrad angle of attack
   against the lateral modes' cut-off, the other directions at 20 kHz.
"""

from __future__ import annotations

import sys
import time

import numpy as np

from railcyc import case as _case
from railcyc.model import build_model
from railcyc.model.modal import rail_modal_basis
from railcyc.studies import convergence as _convergence
from railcyc.studies.convergence import modal_head_responses, modes_only_standard
from railcyc.studies.references import fe_head_response, section_matrix

BAY_M = 0.6


def resolve_case(user: dict) -> dict:
    return _case.resolve_case(modes_only_standard(user))


def hanging_sleeper_extremes(user: dict) -> tuple:
    return _convergence.hanging_sleeper_extremes(modes_only_standard(user))


def hanging_sleeper_window(user: dict) -> tuple:
    return _convergence.hanging_sleeper_window(modes_only_standard(user))


def highest_harmonics(user: dict) -> dict:
    return _convergence.highest_harmonics(modes_only_standard(user))


def impact_table(tracks=((1, 60), (2, 20))) -> None:
    print("| track | modes per rail | max / static | min / static | wall s (busy machine) |")
    print("|---|---|---|---|---|")
    for rails, bays in tracks:
        track = {"track": {"rails": rails, "bays": bays}}
        n = highest_harmonics(track)
        for factor in (1, 2, 4):
            user = dict(track)
            if factor > 1:
                user["rail"] = {f"modes_{d}": 2 * factor * h for d, h in n.items()}
            modes = build_model(resolve_case(user)).basis.n_modes
            t0 = time.perf_counter()
            mx, mn = hanging_sleeper_extremes(user)
            label = "default" if factor == 1 else f"{factor}x harmonics"
            print(
                f"| {rails} rail(s), {bays} bays, {label} | {modes} | {mx:.5f} | {mn:.5f} | "
                f"{time.perf_counter() - t0:.0f} |",
                flush=True,
            )


def direction_table() -> None:
    """The static table's largest error with fewer harmonics in one direction (the others at
    20 kHz, the lateral modes too): which direction's modes the bar needs."""
    base = {"track": {"bays": 20}, "run": {"gravity_m_per_s2": 0.0}}
    where = {"over a sleeper": 10.5 * BAY_M, "mid-span": 10.0 * BAY_M}
    loads = [(w, f) for w in where for f in ("lateral", "vertical")]
    fe = [fe_head_response(resolve_case(base), where[w], f) for w, f in loads]
    n = highest_harmonics({**base, "rail": {"max_frequency_lateral_hz": 20000.0}})
    print("| harmonics (vertical, lateral, torsion) | largest static error |")
    print("|---|---|")
    trims = ((1, 1, 1), (1, 0.5, 1), (1, 0.25, 1), (0.5, 1, 1), (1, 1, 0.8))
    for fv, fl, ft in trims:
        h = {"vertical": int(fv * n["vertical"]), "lateral": int(fl * n["lateral"])}
        h["torsion"] = int(ft * n["torsion"])
        case = resolve_case({**base, "rail": {f"modes_{d}": 2 * k for d, k in h.items()}})
        modal = modal_head_responses(case, [(where[w], f) for w, f in loads])
        worst = max(
            (
                100 * (m[q] / e[q] - 1)
                for m, e, (_, f) in zip(modal, fe, loads)
                for q in (
                    ("lateral_m", "roll_rad") if f == "lateral" else ("vertical_m", "roll_rad")
                )
            ),
            key=abs,
        )
        print(f"| {h['vertical']}, {h['lateral']}, {h['torsion']} | {worst:+.2f} % |", flush=True)


def _worst_static_errors(cases: dict) -> dict:
    """For each named case (20 bays, gravity off): the largest relative error (%) of the static
    table's quantities against the FE track, and that of the head's lateral displacement."""
    where = {"over a sleeper": 10.5 * BAY_M, "mid-span": 10.0 * BAY_M}
    loads = [(w, f) for w in where for f in ("lateral", "vertical")]
    fe = [fe_head_response(next(iter(cases.values())), where[w], f) for w, f in loads]
    out = {}
    for name, case in cases.items():
        modal = modal_head_responses(case, [(where[w], f) for w, f in loads])
        errors = {
            (w, f, q): 100 * (m[q] / e[q] - 1)
            for m, e, (w, f) in zip(modal, fe, loads)
            for q in (("lateral_m", "roll_rad") if f == "lateral" else ("vertical_m", "roll_rad"))
        }
        lateral = [v for (_, _, q), v in errors.items() if q == "lateral_m"]
        out[name] = (max(errors.values(), key=abs), max(lateral, key=abs))
    return out


def lateral_table() -> None:
    """The lateral cut-off (vertical and torsion at 20 kHz): the static errors, and the two-rail
    hanging-sleeper impact at a 2 mrad angle of attack (a lateral creep force of a fifth of the
    load; straight, the lateral modes leave the impact unchanged to 1e-5)."""
    cutoffs = (20000.0, 8000.0, 5000.0, 4000.0, 3000.0, 2000.0)
    base = {"track": {"bays": 20}, "run": {"gravity_m_per_s2": 0.0}}
    cases = {c: resolve_case({**base, "rail": {"max_frequency_lateral_hz": c}}) for c in cutoffs}
    static = _worst_static_errors(cases)
    print(
        "| lateral cut-off [kHz] | lateral modes per rail (60 bays) | largest static error "
        "| largest error of the lateral displacement | 2 mrad: max / static | min / static "
        "| lateral force / static: max, min |"
    )
    print("|---|---|---|---|---|---|---|")
    for c in cutoffs:
        rail = {"max_frequency_lateral_hz": c}
        basis = build_model(resolve_case({"rail": rail})).basis
        user = {"track": {"rails": 2, "bays": 20}, "vehicle": {"yaw_angle_rad": 2e-3}, "rail": rail}
        extremes, _ = hanging_sleeper_window(user)
        (mx, mn), (lmx, lmn) = extremes["normal_force_n"], extremes["lateral_force_n"]
        worst, lateral = static[c]
        print(
            f"| {c / 1e3:g} | {int(np.sum(basis.direction == 'lateral'))} | {worst:+.2f} % "
            f"| {lateral:+.2f} % | {mx:.5f} | {mn:.5f} | {lmx:.4f}, {lmn:.4f} |",
            flush=True,
        )


def creep_band_table() -> None:
    """The creep forces on the modes up to 2.5 kHz (the default) against every mode: the
    two-rail impact of ``impact_table``, straight and at a 2 mrad angle of attack."""
    print(
        "| angle of attack | creep forces on | step [s] | max / static | min / static "
        "| lateral force / static: max, min | wall s (busy machine) |"
    )
    print("|---|---|---|---|---|---|---|")
    for yaw in (0.0, 2e-3):
        for band in (None, 1.0e6):  # 1 MHz: above every mode
            user = {"track": {"rails": 2, "bays": 20}, "vehicle": {"yaw_angle_rad": yaw}}
            if band is not None:
                user["contact"] = {"creep_max_frequency_hz": band}
            t0 = time.perf_counter()
            extremes, step = hanging_sleeper_window(user)
            (mx, mn), (lmx, lmn) = extremes["normal_force_n"], extremes["lateral_force_n"]
            label = "modes up to 2.5 kHz (default)" if band is None else "every mode"
            print(
                f"| {1e3 * yaw:g} mrad | {label} | {step:.2g} | {mx:.5f} | {mn:.5f} | "
                f"{lmx:.4f}, {lmn:.4f} | {time.perf_counter() - t0:.0f} |",
                flush=True,
            )


def creep_eigenvector() -> None:
    """The fastest real eigenvalue of the two-rail track (20 bays) linearised at its static start,
    with the creep forces on every mode and on the modes up to 2.5 kHz, and the share of its
    eigenvector's rail velocities in the span of the head's tangential shapes at the contact."""
    import scipy.sparse.linalg as sla

    from railcyc.run.simulate import Simulation

    for band in (1.0e6, None):
        user = {"track": {"rails": 2, "bays": 20}}
        if band is not None:
            user["contact"] = {"creep_max_frequency_hz": band}
        sim = Simulation(resolve_case(user), check_stability=False)
        core, model = sim.core, sim.model
        y = core.state.copy()
        n, f0 = y.size, core.rhs(0.0, y)
        scale = 1e-7 * (1.0 + np.abs(y).max())

        def matvec(v, y=y, f0=f0, scale=scale, core=core):
            eps = scale / np.linalg.norm(v)
            return (core.rhs(0.0, y + eps * v) - f0) / eps

        op = sla.LinearOperator((n, n), matvec=matvec, dtype=float)
        values, vectors = sla.eigs(op, k=6, which="LM", tol=1e-6, maxiter=20 * n)
        label = "every mode" if band else "modes up to 2.5 kHz"
        real = [i for i in range(values.size) if abs(values[i].imag) < 0.1 * abs(values[i].real)]
        if not real:
            top = values[np.argmax(np.abs(values))]
            print(f"{label}: no fast real eigenvalue; the largest is {top:.4g} (a rail mode)")
            continue
        i = max(real, key=lambda i: abs(values[i]))
        v, n_m = np.real(vectors[:, i]), model.n_rail_modes
        phi, _ = model.basis.shapes([float(model.case["run"]["start_position_m"])])
        rows = (section_matrix(model.rail.head_above_axis_m) @ phi[0].T)[[0, 1, 5]].T
        basis, _ = np.linalg.qr(rows)  # the head's u_x, u_y, theta_z at the contact
        share = [
            np.linalg.norm(basis.T @ v[n // 2 + r * n_m : n // 2 + (r + 1) * n_m])
            / np.linalg.norm(v[n // 2 + r * n_m : n // 2 + (r + 1) * n_m])
            for r in range(model.rails)
        ]
        print(f"{label}: lambda = {values[i].real:.4g} 1/s, tangential share {min(share):.4f}")


def cutoff_table() -> None:
    """The half-track's impact extremes against the cut-off (every mode below it)."""
    cutoffs = (3000.0, 6000.0, 10000.0, 12000.0, 16000.0, 20000.0, 24000.0, 32000.0)
    print("| cut-off [kHz] | " + " | ".join(f"{c / 1e3:g}" for c in cutoffs) + " |")
    print("|---|" + "---|" * len(cutoffs))
    rows = [
        hanging_sleeper_extremes(
            {"track": {"rails": 1, "bays": 60}, "rail": {"max_frequency_hz": c}}
        )
        for c in cutoffs
    ]
    print("| max / static | " + " | ".join(f"{r[0]:.4f}" for r in rows) + " |")
    print("| min / static | " + " | ".join(f"{r[1]:.4f}" for r in rows) + " |", flush=True)


def residual_head_flexibility(case: dict, x_m: float, force: str, up_to_hz: float) -> float:
    """The static compliance of the rail modes the case leaves out, at the head point at x along
    the force: sum over the modes of a ring basis up to ``up_to_hz`` that the case does not keep
    of (T_head Phi)^2 / omega^2 (the free ring's tail; the supports barely change modes that
    high).  The head displacement along the force per newton; the roll follows with phi_x."""
    model = build_model(case)
    kept = {(d, int(n)) for d, n in zip(model.basis.direction, model.basis.harmonic)}
    rail = dict(case["rail"], max_frequency_hz=up_to_hz)
    from railcyc.model.rail import RailSection

    big = rail_modal_basis(RailSection(**rail), model.length_m, ("vertical", "lateral", "torsion"))
    drop = np.array([(d, int(n)) not in kept for d, n in zip(big.direction, big.harmonic)])
    phi, _ = big.shapes([x_m])
    row = 1 if force == "lateral" else 2
    head = (section_matrix(model.rail.head_above_axis_m) @ phi[0].T)[row]  # (n_modes,)
    w = big.omega_rad_s
    sel = drop & (w > 0)
    return head[sel], phi[0][sel, 2], w[sel]


def static_table() -> None:
    base = {"track": {"bays": 20}, "run": {"gravity_m_per_s2": 0.0}}
    where = {"over a sleeper": 10.5 * BAY_M, "mid-span": 10.0 * BAY_M}
    loads = [(w, f) for w in where for f in ("lateral", "vertical")]
    paper = resolve_case({"preset": "paper", **base})
    paper["rail"].update(modes_vertical=34, modes_lateral=34, modes_torsion=34)
    standard = resolve_case(base)
    cases = {"paper's content (35 modes)": paper, "standard (default)": standard}
    results = {
        name: modal_head_responses(c, [(where[w], f) for w, f in loads])
        for name, c in cases.items()
    }
    fe = [fe_head_response(standard, where[w], f) for w, f in loads]
    # the paper's modes plus the static correction at the load point
    corrected = []
    for (w, f), m in zip(loads, results["paper's content (35 modes)"]):
        head, roll, omega = residual_head_flexibility(paper, where[w], f, 200000.0)
        value = 1.0e4 if f == "lateral" else -1.0e5
        m = dict(m)
        disp = "lateral_m" if f == "lateral" else "vertical_m"
        m[disp] += np.sum(head * head / omega**2) * value
        m["roll_rad"] += np.sum(roll * head / omega**2) * value
        corrected.append(m)
    results["paper + residual flexibility at the load"] = corrected
    print("| position, force | quantity | FE [mm or mrad] | " + " | ".join(results) + " |")
    print("|---|---|---|" + "---|" * len(results))
    for i, (w, f) in enumerate(loads):
        for q in ("lateral_m", "roll_rad") if f == "lateral" else ("vertical_m", "roll_rad"):
            cells = [f"{100 * (results[name][i][q] / fe[i][q] - 1):+.2f} %" for name in results]
            print(f"| {w}, {f} | {q} | {1e3 * fe[i][q]:.4f} | " + " | ".join(cells) + " |")


if __name__ == "__main__":
    if sys.argv[1:] == ["directions"]:
        direction_table()
        raise SystemExit
    if sys.argv[1:] == ["lateral"]:
        lateral_table()
        raise SystemExit
    if sys.argv[1:] == ["static"]:
        static_table()
        raise SystemExit
    if sys.argv[1:] == ["creep"]:  # the two-rail rows of table 1, and table 3
        impact_table(tracks=((2, 20),))
        print()
        creep_band_table()
        print()
        creep_eigenvector()
        raise SystemExit
    cutoff_table()
    print()
    static_table()
    print()
    direction_table()
    print()
    lateral_table()
    print()
    impact_table()
    print()
    creep_band_table()
    print()
    creep_eigenvector()
