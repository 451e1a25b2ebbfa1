"""Convergence of the modes-only content the default preset had before the residual flexibility
R (every rail mode below 20 kHz, laterally below 4 kHz, no R, a step of 1.8e-5 s), the tables of
docs/validation.md, "Convergence of the standard preset". Every case here is the standard preset
with that content (``modes_only_standard``) unless it names its own; the standard preset's bars
with R are docs/residual_kernel.py's. A slow source of docs/page_numbers.py:

    python docs/page_numbers.py regenerate standard_convergence   # about 3 min on 2 cores
    python docs/standard_convergence.py [PART ...]   # these parts, their numbers (all: the blocks)

PART is one of ``content cutoff impact static directions lateral creep eigen receptance``:

- content: the modes per rail of that content on the 60 bays, per direction.
- cutoff: the half-track's hanging-sleeper impact against the cut-off frequency.
- impact: hanging-sleeper impact (1 mm gap, 40 m/s; max and min contact force over the static
  load from two bays before the sleeper to three after), half-track on 60 bays and two rails on
  20 bays, the default against twice and four times its harmonics per direction; and the
  paper's 101 modes on the half-track against twice and four times theirs.
- static: static head displacement and roll under a 10 kN lateral and a 100 kN vertical head
  force, over a sleeper and at mid-span, railcyc's assembled linear track against the
  independent finite-element track of tests/test_standard_preset.py, for the paper's 101 modes,
  the default and the paper's modes with a static (residual-flexibility) correction at the load
  point.
- directions: the static table's largest error with fewer modes in one direction.
- lateral: the lateral cut-off: the static errors and the two-rail impact at a 2 mrad angle of
  attack against the lateral modes' cut-off, the other directions at 20 kHz.
- creep: the creep forces on the modes up to 2.5 kHz against every mode, on the two-rail impact.
- eigen: the fastest real eigenvalue of the two-rail track with the creep forces on every mode.
- receptance: the half-track's receptance against Heckl's independent solution.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))  # docs/, this script's folder
from page_numbers import provenance_sentence, script_main  # noqa: E402

from railcyc import case as _case
from railcyc.model import build_model
from railcyc.model.modal import rail_modal_basis
from railcyc.studies import convergence as _convergence
from railcyc.studies.convergence import modal_head_responses, modes_only_standard
from railcyc.studies.references import fe_head_response, section_matrix

BAY_M = 0.6
#: the static table's loads: where along the 20-bay ring, and which head force
WHERE = {"over a sleeper": 10.5 * BAY_M, "mid-span": 10.0 * BAY_M}
LOADS = [(w, f) for w in WHERE for f in ("lateral", "vertical")]
STATIC_BASE = {"track": {"bays": 20}, "run": {"gravity_m_per_s2": 0.0}}
DIRECTIONS = ("vertical", "lateral", "torsion")


def resolve_case(user: dict) -> dict:
    return _case.resolve_case(modes_only_standard(user))


def hanging_sleeper_extremes(user: dict) -> tuple:
    return _convergence.hanging_sleeper_extremes(modes_only_standard(user))


def hanging_sleeper_window(user: dict) -> tuple:
    return _convergence.hanging_sleeper_window(modes_only_standard(user))


def highest_harmonics(user: dict) -> dict:
    return _convergence.highest_harmonics(modes_only_standard(user))


def _quantities(force: str) -> tuple:
    return ("lateral_m", "roll_rad") if force == "lateral" else ("vertical_m", "roll_rad")


def _errors_pct(modal: list, fe: list) -> list:
    """Per load and quantity of the static table, the modal model's error (%) against FE."""
    return [
        {q: 100 * (m[q] / e[q] - 1) for q in _quantities(f)}
        for m, e, (_, f) in zip(modal, fe, LOADS)
    ]


def _fe(case: dict) -> list:
    return [fe_head_response(case, WHERE[w], f) for w, f in LOADS]


def _modal(case: dict) -> list:
    return modal_head_responses(case, [(WHERE[w], f) for w, f in LOADS])


def content() -> dict:
    """The modes per rail of the modes-only content on the 60 bays, per direction; every
    direction to 20 kHz; and the paper's."""

    def counts(user: dict) -> dict:
        basis = build_model(resolve_case(user)).basis
        return {d: int(np.sum(basis.direction == d)) for d in DIRECTIONS}

    now = _case.resolve_case({})  # the standard preset as it is, with R
    basis = build_model(now).basis
    return {
        "default": counts({}),
        "every_direction_20khz": counts({"rail": {"max_frequency_lateral_hz": 20000.0}}),
        "paper": counts({"preset": "paper"}),
        "standard_now": {
            **{d: int(np.sum(basis.direction == d)) for d in DIRECTIONS},
            "cutoffs_hz": {
                "vertical": now["rail"]["max_frequency_hz"],
                "lateral": now["rail"]["max_frequency_lateral_hz"],
                "torsion": now["rail"]["max_frequency_torsion_hz"],
            },
            "residual_flexibility": bool(now["rail"]["residual_flexibility"]),
            "time_step_s": now["run"]["time_step_s"],
        },
        "modes_only_time_step_s": resolve_case({})["run"]["time_step_s"],
    }


CUTOFFS_KHZ = (3, 6, 10, 12, 16, 20, 24, 32)


def cutoff_table() -> dict:
    """The half-track's impact extremes against the cut-off (every mode below it)."""
    rows = [
        hanging_sleeper_extremes(
            {"track": {"rails": 1, "bays": 60}, "rail": {"max_frequency_hz": 1e3 * c}}
        )
        for c in CUTOFFS_KHZ
    ]
    return {
        "cutoff_khz": list(CUTOFFS_KHZ),
        "max": [r[0] for r in rows],
        "min": [r[1] for r in rows],
    }


def impact_table() -> dict:
    """The default against 2x and 4x its harmonics, half-track on 60 bays and two rails on
    20; the paper's modes against 2x and 4x theirs on the half-track."""
    rows = []
    for preset, rails, bays in (("standard", 1, 60), ("standard", 2, 20), ("paper", 1, 60)):
        track = {"preset": preset, "track": {"rails": rails, "bays": bays}}
        n = highest_harmonics(track)
        for factor in (1, 2, 4):
            user = dict(track)
            if factor > 1:
                user["rail"] = {f"modes_{d}": 2 * factor * h for d, h in n.items()}
                if preset == "paper":  # the paper's step is fixed: let more modes shorten it
                    user["run"] = {"time_step_auto": True}
            modes = build_model(resolve_case(user)).basis.n_modes
            mx, mn = hanging_sleeper_extremes(user)
            rows.append(
                {
                    "preset": preset,
                    "rails": rails,
                    "bays": bays,
                    "factor": factor,
                    "harmonics": n,
                    "modes": int(modes),
                    "max": mx,
                    "min": mn,
                }
            )
            print(rows[-1], flush=True)
    return {"rows": rows}


def direction_table() -> dict:
    """The static table's largest error with fewer harmonics in one direction (the others at
    20 kHz, the lateral modes too): which direction's modes the bar needs."""
    fe = _fe(resolve_case(STATIC_BASE))
    n = highest_harmonics({**STATIC_BASE, "rail": {"max_frequency_lateral_hz": 20000.0}})
    trims = ((1, 1, 1), (1, 0.5, 1), (1, 0.25, 1), (0.5, 1, 1), (1, 1, 0.8))
    rows = []
    for fv, fl, ft in trims:
        h = {"vertical": int(fv * n["vertical"]), "lateral": int(fl * n["lateral"])}
        h["torsion"] = int(ft * n["torsion"])
        rail = {f"modes_{d}": 2 * k for d, k in h.items()}
        case = resolve_case({**STATIC_BASE, "rail": rail})
        basis = build_model(case).basis
        top = {d: float(basis.frequency_hz[basis.direction == d].max()) for d in DIRECTIONS}
        errors = _errors_pct(_modal(case), fe)
        worst = max((v for e in errors for v in e.values()), key=abs)
        rows.append({"harmonics": h, "highest_hz": top, "worst_pct": worst})
    return {"harmonics_20khz": n, "rows": rows}


def _worst_static_errors(cases: dict) -> dict:
    """For each named case (20 bays, gravity off): the largest relative error (%) of the static
    table's quantities against the FE track, and that of the head's lateral displacement."""
    fe = _fe(next(iter(cases.values())))
    out = {}
    for name, case in cases.items():
        errors = _errors_pct(_modal(case), fe)
        lateral = [e["lateral_m"] for e in errors if "lateral_m" in e]
        out[name] = (max((v for e in errors for v in e.values()), key=abs), max(lateral, key=abs))
    return out


LATERAL_CUTOFFS_HZ = (20000.0, 8000.0, 5000.0, 4000.0, 3000.0, 2000.0)


def lateral_table() -> dict:
    """The lateral cut-off (vertical and torsion at 20 kHz): the static errors, and the two-rail
    hanging-sleeper impact at a 2 mrad angle of attack (a lateral creep force of a fifth of the
    load), and straight."""
    cases = {
        c: resolve_case({**STATIC_BASE, "rail": {"max_frequency_lateral_hz": c}})
        for c in LATERAL_CUTOFFS_HZ
    }
    static = _worst_static_errors(cases)
    rows = []
    for c in LATERAL_CUTOFFS_HZ:
        rail = {"max_frequency_lateral_hz": c}
        basis = build_model(resolve_case({"rail": rail})).basis
        two = {"track": {"rails": 2, "bays": 20}, "rail": rail}
        yawed, _ = hanging_sleeper_window({**two, "vehicle": {"yaw_angle_rad": 2e-3}})
        straight = hanging_sleeper_extremes(two)
        worst, lateral = static[c]
        rows.append(
            {
                "cutoff_hz": c,
                "lateral_modes": int(np.sum(basis.direction == "lateral")),
                "worst_pct": worst,
                "lateral_pct": lateral,
                "yawed_normal": list(yawed["normal_force_n"]),
                "yawed_lateral": list(yawed["lateral_force_n"]),
                "straight_normal": list(straight),
            }
        )
        print(rows[-1], flush=True)
    return {"rows": rows}


def creep_band_table() -> dict:
    """The creep forces on the modes up to 2.5 kHz (the default) against every mode: the
    two-rail impact of ``impact_table``, straight and at a 2 mrad angle of attack."""
    rows = []
    for yaw in (0.0, 2e-3):
        for band in (None, 1.0e6):  # 1 MHz: above every mode
            user = {"track": {"rails": 2, "bays": 20}, "vehicle": {"yaw_angle_rad": yaw}}
            if band is not None:
                user["contact"] = {"creep_max_frequency_hz": band}
            extremes, step = hanging_sleeper_window(user)
            rows.append(
                {
                    "yaw_rad": yaw,
                    "every_mode": band is not None,
                    "time_step_s": step,
                    "normal": list(extremes["normal_force_n"]),
                    "lateral": list(extremes["lateral_force_n"]),
                }
            )
            print(rows[-1], flush=True)
    return {"rows": rows}


def creep_eigenvector() -> dict:
    """The fastest real eigenvalue of the two-rail track (20 bays) linearised at its static start,
    with the creep forces on every mode (with the default's lateral modes, and with every
    lateral mode below 20 kHz) and on the modes up to 2.5 kHz, and the share of its
    eigenvector's rail velocities in the span of the head's tangential shapes at the contact."""
    import scipy.sparse.linalg as sla

    from railcyc.run.simulate import Simulation

    cases = {
        "every_mode": {"contact": {"creep_max_frequency_hz": 1.0e6}},
        "every_mode_lateral_20khz": {
            "contact": {"creep_max_frequency_hz": 1.0e6},
            "rail": {"max_frequency_lateral_hz": 20000.0},
        },
        "default": {},
    }
    out = {}
    for name, extra in cases.items():
        user = {"track": {"rails": 2, "bays": 20}, **extra}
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
        real = [i for i in range(values.size) if abs(values[i].imag) < 0.1 * abs(values[i].real)]
        if not real:
            top = values[np.argmax(np.abs(values))]
            out[name] = {"real": False, "largest_abs": float(abs(top))}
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
        out[name] = {"real": True, "lambda_per_s": float(values[i].real), "share": min(share)}
        print(name, out[name], flush=True)
    return out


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


def static_table() -> dict:
    paper = resolve_case({"preset": "paper", **STATIC_BASE})
    paper["rail"].update(modes_vertical=34, modes_lateral=34, modes_torsion=34)
    standard = resolve_case(STATIC_BASE)
    fe = _fe(standard)
    modal_paper = _modal(paper)
    # the paper's modes plus the static correction at the load point
    corrected = []
    for (w, f), m in zip(LOADS, modal_paper):
        head, roll, omega = residual_head_flexibility(paper, WHERE[w], f, 200000.0)
        value = 1.0e4 if f == "lateral" else -1.0e5
        m = dict(m)
        disp = "lateral_m" if f == "lateral" else "vertical_m"
        m[disp] += np.sum(head * head / omega**2) * value
        m["roll_rad"] += np.sum(roll * head / omega**2) * value
        corrected.append(m)
    return {
        "fe": [{q: e[q] for q in _quantities(f)} for e, (_, f) in zip(fe, LOADS)],
        "errors_pct": {
            "paper": _errors_pct(modal_paper, fe),
            "default": _errors_pct(_modal(standard), fe),
            "paper_load_point_r": _errors_pct(corrected, fe),
        },
    }


#: the nominal centres of the one-third-octave bands of the receptance table (Hz)
NOMINAL_CENTRES_HZ = (
    50,
    63,
    80,
    100,
    125,
    160,
    200,
    250,
    315,
    400,
    500,
    630,
    800,
    1000,
    1250,
    1600,
)


def receptance_table() -> dict:
    """The half-track's point receptance over a sleeper and at mid-span against Heckl's
    independent solution, with the modes-only content and with the paper's 101 modes: the
    median over 50 Hz - 1.6 kHz and the worst one-third-octave band's mean, in decades of the
    magnitude ratio (tests/test_receptance.py's measures)."""
    from railcyc.studies.receptance import point_and_transfer_over_and_between_sleepers
    from railcyc.studies.references import (
        ALL_HZ,
        BAND_HZ,
        half_track_case,
        heckl_receptance,
        nominal_third_octave_bands,
    )

    h = heckl_receptance(ALL_HZ, [(0.3, 0.3), (0.0, 0.0)])
    heckl = {"over_sleeper": h[:, 0], "mid_span": h[:, 1]}
    median_hz = BAND_HZ[(BAND_HZ >= 50.0) & (BAND_HZ <= 1600.0)]
    at = np.isin(ALL_HZ, median_hz)
    out = {}
    for name, case in (
        ("default", resolve_case({"track": {"rails": 1}})),
        ("paper", half_track_case()),
    ):
        modal = point_and_transfer_over_and_between_sleepers(case, ALL_HZ)
        assert np.allclose(modal["frequency_hz"], ALL_HZ)
        out[name] = {"modes": int(modal["n_rail_modes"])}
        for key in heckl:
            error = np.abs(np.log10(np.abs(modal[key] / heckl[key])))
            bands = []
            for lo, hi in nominal_third_octave_bands():
                sel = (ALL_HZ >= lo) & (ALL_HZ < hi)
                ratio = np.abs(modal[key][sel]).mean() / np.abs(heckl[key][sel]).mean()
                centre = min(NOMINAL_CENTRES_HZ, key=lambda c: abs(np.log(c / np.sqrt(lo * hi))))
                bands.append((abs(float(np.log10(ratio))), centre))
            worst, centre = max(bands)
            out[name][key] = {
                "median": float(np.median(error[at])),
                "worst_band": worst,
                "worst_band_hz": centre,
            }
    return out


PARTS = {
    "content": content,
    "cutoff": cutoff_table,
    "static": static_table,
    "directions": direction_table,
    "lateral": lateral_table,
    "impact": impact_table,
    "creep": creep_band_table,
    "eigen": creep_eigenvector,
    "receptance": receptance_table,
}


def measure(parts=None) -> dict:
    out = {}
    for name in parts or PARTS:
        out[name] = PARTS[name]()
        print(f"{name}: done", file=sys.stderr, flush=True)
    return out


def _pct(x: float, digits: int = 2) -> str:
    return f"{x:+.{digits}f} %"


def _sci(x: float, digits: int = 2) -> str:
    """``x`` to ``digits`` significant digits; below 1e-3 or from 1e4 on with an exponent, written
    as 5.05e5 or 8e-6."""
    if x == 0 or 1e-3 <= abs(x) < 1e4:
        return f"{x:.{digits}g}"
    mantissa, exponent = f"{x:.{digits - 1}e}".split("e")
    if "." in mantissa:
        mantissa = mantissa.rstrip("0").rstrip(".")
    return f"{mantissa}e{int(exponent)}"


def _khz(hz: float) -> str:
    return f"{hz / 1e3:.1f} kHz"


def render_blocks(output: dict) -> dict:
    """The blocks of docs/validation.md, "Convergence of the standard preset"."""
    blocks = {}
    c = output["content"]
    total = {
        k: sum(c[k][d] for d in DIRECTIONS) for k in ("default", "every_direction_20khz", "paper")
    }
    d = c["default"]
    now = c["standard_now"]
    cut = now["cutoffs_hz"]

    def hz(f: float) -> str:
        return f"{f / 1e3:g} kHz" if f >= 1000 else f"{f:g} Hz"

    blocks["preset"] = (
        "The `standard` preset, the default (an empty case, and `railcyc run --out DIR` without "
        "a case), is now the paper's track with a small modal content plus the residual "
        "flexibility R of the modes it leaves out: every rail mode below "
        f"{hz(cut['vertical'])} vertically, {hz(cut['lateral'])} laterally and "
        f"{hz(cut['torsion'])} in torsion ({sum(now[d] for d in DIRECTIONS)} modes per rail on "
        f"the 60 bays), {'with' if now['residual_flexibility'] else 'without'} R, at a step of "
        f"{_sci(now['time_step_s'])} s. Its accuracy bars, against every mode below 40 kHz and "
        "against four times its modes plus R (stored references), are in "
        '[residual-flexibility.md](residual-flexibility.md), "The accuracy bars", and '
        "`tests/test_standard_bars.py` holds them. What follows is the convergence of the modes "
        "alone, the content the preset had before R, and the reason it was replaced: it is "
        f"converged, but at {total['default'] / total['paper']:.0f} times the paper's modes and "
        f"a step of {_sci(c['modes_only_time_step_s'])} s. In the rest of this section, and in "
        '"A residual-flexibility correction instead of modes" below, "the default" and '
        '"standard" mean that modes-only content.'
    )
    blocks["content"] = (
        f"On the 60 bays that content is {d['vertical']} vertical, {d['lateral']} lateral and "
        f"{d['torsion']} torsional modes per rail ({total['default']}, against the paper's "
        f"{total['paper']}; every direction to 20 kHz would be {total['every_direction_20khz']})."
    )

    cut = output["cutoff"]
    blocks["cutoff"] = "\n".join(
        [
            "| cut-off [kHz] | " + " | ".join(f"{k:g}" for k in cut["cutoff_khz"]) + " |",
            "|---|" + "---|" * len(cut["cutoff_khz"]),
            "| max / static | " + " | ".join(f"{v:.4f}" for v in cut["max"]) + " |",
            "| min / static | " + " | ".join(f"{v:.4f}" for v in cut["min"]) + " |",
        ]
    )

    rows = output["impact"]["rows"]
    table = ["| track | modes per rail | max / static | min / static |", "|---|---|---|---|"]
    moved, base = {}, {}
    for r in rows:
        key = (r["preset"], r["rails"], r["bays"])
        if r["factor"] == 1:
            base[key] = r
        b = base[key]
        moved.setdefault(key, []).append(
            (100 * abs(r["max"] - b["max"]), 100 * abs(r["min"] - b["min"]))
        )
        if r["preset"] != "standard":
            continue
        label = "default" if r["factor"] == 1 else f"{r['factor']}x harmonics"
        rails = "1 rail" if r["rails"] == 1 else f"{r['rails']} rails"
        table.append(
            f"| {rails}, {r['bays']} bays, {label} | {r['modes']} | {r['max']:.5f} | "
            f"{r['min']:.5f} |"
        )
    blocks["impact"] = "\n".join(table)
    half, two = ("standard", 1, 60), ("standard", 2, 20)
    paper = [r for r in rows if r["preset"] == "paper"]
    lateral_4x = 4 * base[two]["harmonics"]["lateral"]
    below = output["directions"]["harmonics_20khz"]["lateral"]
    blocks["impact_findings"] = (
        "Against twice and four times the modes the extremes change by at most "
        f"{max(max(m) for m in moved[half]):.2f} % (half-track) and "
        f"{max(max(m) for m in moved[two]):.2f} % (two rails) of the static load (bar: 0.3 %); "
        f"four times the default's lateral harmonics ({lateral_4x} on 20 bays) are about those "
        f"below 20 kHz ({below}). The two-rail runs keep the default's creep band (the creep "
        "forces on the modes up to 2.5 kHz) as the modes grow. The paper's "
        f"{paper[0]['modes']} modes move the half-track's minimum by "
        f"{100 * abs(paper[1]['min'] - paper[0]['min']):.2f} % at twice and "
        f"{100 * abs(paper[2]['min'] - paper[0]['min']):.2f} % at four times the modes."
    )

    s = output["static"]
    names = {
        "paper": "paper's content (35 modes)",
        "default": "standard (default)",
        "paper_load_point_r": "paper + residual flexibility at the load",
    }
    table = [
        "| position, force | quantity | FE [mm or mrad] | " + " | ".join(names.values()) + " |",
        "|---|---|---|" + "---|" * len(names),
    ]
    for i, (w, f) in enumerate(LOADS):
        for q in _quantities(f):
            cells = [_pct(s["errors_pct"][n][i][q]) for n in names]
            table.append(
                f"| {w}, {f} | {q} | {1e3 * s['fe'][i][q]:.4f} | " + " | ".join(cells) + " |"
            )
    blocks["static"] = "\n".join(table)
    worst = max(
        (
            (abs(v), w, q)
            for (w, _), e in zip(LOADS, s["errors_pct"]["default"])
            for q, v in e.items()
        ),
    )
    what = {"roll_rad": "roll", "lateral_m": "lateral displacement", "vertical_m": "deflection"}
    blocks["static_findings"] = (
        f"The default is within {worst[0]:.2f} % everywhere (bar: 0.5 %); the {what[worst[2]]} "
        f"{'at mid-span' if worst[1] == 'mid-span' else 'over a sleeper'} converges slowest."
    )

    dirs = output["directions"]
    n = dirs["harmonics_20khz"]
    table = ["| harmonics (vertical, lateral, torsion) | largest static error |", "|---|---|"]
    for k, r in enumerate(dirs["rows"]):
        h = r["harmonics"]
        if k == 0:
            note = "every direction to 20 kHz"
        else:
            d = next(d for d in DIRECTIONS if h[d] != n[d])
            note = f"{d} to {_khz(r['highest_hz'][d])}"
        table.append(
            f"| {h['vertical']}, {h['lateral']}, {h['torsion']} ({note}) | {_pct(r['worst_pct'])} |"
        )
    blocks["directions"] = (
        f"On 20 bays the harmonics below 20 kHz are {n['vertical']} vertical, {n['lateral']} "
        f"lateral and {n['torsion']} torsional (`python docs/standard_convergence.py "
        "directions` prints the numbers):\n\n" + "\n".join(table)
    )

    lat = output["lateral"]["rows"]
    table = [
        "| lateral cut-off [kHz] | lateral modes per rail (60 bays) | largest static error "
        "| largest error of the lateral displacement | 2 mrad: max / static | min / static "
        "| lateral force / static: max, min |",
        "|---|---|---|---|---|---|---|",
    ]
    for r in lat:
        (mx, mn), (lmx, lmn) = r["yawed_normal"], r["yawed_lateral"]
        table.append(
            f"| {r['cutoff_hz'] / 1e3:g} | {r['lateral_modes']} | {_pct(r['worst_pct'])} "
            f"| {_pct(r['lateral_pct'])} | {mx:.5f} | {mn:.5f} | {lmx:.4f}, {lmn:.4f} |"
        )
    blocks["lateral"] = "\n".join(table)
    top = lat[0]
    straight = max(
        abs(a - b)
        for r in lat
        if r["cutoff_hz"] >= 3000.0
        for a, b in zip(r["straight_normal"], top["straight_normal"])
    )
    yawed_above_3 = max(
        abs(a - b)
        for r in lat
        if r["cutoff_hz"] >= 3000.0
        for a, b in zip(
            r["yawed_normal"] + r["yawed_lateral"], top["yawed_normal"] + top["yawed_lateral"]
        )
    )
    at4 = next(r for r in lat if r["cutoff_hz"] == 4000.0)
    at2 = next(r for r in lat if r["cutoff_hz"] == 2000.0)
    every = c["every_direction_20khz"]
    blocks["lateral_findings"] = (
        "Running straight, the lateral modes move the impact's extremes by at most "
        f"{_sci(straight)} of the load down to 3 kHz. The head's lateral displacement is what "
        "the lateral modes carry: its error grows from "
        f"{_pct(top['lateral_pct'])} to {_pct(at4['lateral_pct'])} at 4 kHz and is "
        f"{_pct(at2['lateral_pct'])} at 2 kHz (bar: 0.5 %), while the largest error at 4 kHz "
        f"and above, {_pct(at4['worst_pct'])} at 4 kHz, is the torsional modes' roll. Down to "
        f"3 kHz the 2 mrad impact's forces move by at most {_sci(yawed_above_3)} of the load. "
        f"The default takes 4 kHz and keeps {at4['lateral_modes']} instead of "
        f"{top['lateral_modes']} lateral modes per rail: {total['default']} instead of "
        f"{sum(every.values())}, and the cost per step falls with them (docs/performance.md)."
    )

    creep = output["creep"]["rows"]
    table = [
        "| angle of attack | creep forces on | step [s] | max / static | min / static "
        "| lateral force / static: max, min |",
        "|---|---|---|---|---|---|",
    ]
    for r in creep:
        label = "every mode" if r["every_mode"] else "modes up to 2.5 kHz (default)"
        (mx, mn), (lmx, lmn) = r["normal"], r["lateral"]
        table.append(
            f"| {1e3 * r['yaw_rad']:g} mrad | {label} | {_sci(r['time_step_s'])} | {mx:.5f} | "
            f"{mn:.5f} | {lmx:.4f}, {lmn:.4f} |"
        )
    blocks["creep"] = "\n".join(table)
    pairs = [(creep[i], creep[i + 1]) for i in range(0, len(creep), 2)]
    normal = max(abs(a - b) for p, q in pairs for a, b in zip(p["normal"], q["normal"]))
    lateral = max(abs(a - b) for p, q in pairs for a, b in zip(p["lateral"], q["lateral"]))
    ratios = [p["time_step_s"] / q["time_step_s"] for p, q in pairs]
    blocks["creep_findings"] = (
        f"The normal force's extremes move by at most {_sci(normal)} of the static load, "
        f"{normal / 3e-3:.2f} of the convergence bar (0.3 %), and the lateral creep force's by "
        f"{100 * lateral:.1f} % of the load; the step grows {min(ratios):.1f} to "
        f"{max(ratios):.1f} times."
    )

    e = output["eigen"]
    every, wide, default = e["every_mode"], e["every_mode_lateral_20khz"], e["default"]
    if every["real"] and wide["real"]:
        eigen = (
            "With the creep forces on every mode, the fastest eigenvalue of the two-rail track "
            "linearised at its start (20 bays, on the quasi-static trajectory, where the "
            "creepages of a straight run are zero and the creep law at its steepest) is "
            f"real, {_sci(every['lambda_per_s'], 3)} 1/s ({_sci(wide['lambda_per_s'], 3)} with the "
            "lateral modes to 20 kHz too; the head's mobility sums over the modes below the "
            "cut-offs, whatever the ring's length, as their number grows with the ring and their "
            "shapes' squares fall), and its eigenvector's rail velocities lie to "
            f"{every['share']:.4f} in the span of the head's tangential shapes (`u_x`, `u_y`, "
            "`theta_z`) at the contact: the creep damper on the head's tangential velocity, "
            "docs/model.md section 7. It bounds RK4 at "
            f"{_sci(2.785 / abs(every['lambda_per_s']))} s (2.785 over the rate)."
        )
    else:
        eigen = (
            "With the creep forces on every mode, the fastest eigenvalue of the two-rail track "
            "linearised at its start (20 bays) is not real: the creep damper does not set the "
            "step here."
        )
    if default["real"]:
        eigen += (
            " With the creep forces on the modes up to 2.5 kHz (the default) the fastest real "
            f"eigenvalue is {_sci(default['lambda_per_s'], 3)} 1/s."
        )
    else:
        eigen += (
            " With the creep forces on the modes up to 2.5 kHz (the default) no fast real "
            f"eigenvalue is left; the largest, {_sci(default['largest_abs'], 3)} 1/s in magnitude, "
            "are the 20 kHz rail modes', and the step is theirs."
        )
    blocks["eigen"] = eigen

    rec = output["receptance"]

    def band(r: dict) -> str:
        hz = r["worst_band_hz"]
        return f"{r['worst_band']:#.2g} ({f'{hz / 1e3:g} kHz' if hz >= 1000 else f'{hz} Hz'} band)"

    table = [
        f"| | median, default | worst third-octave band mean, default | the same, paper's "
        f"{rec['paper']['modes']} modes |",
        "|---|---|---|---|",
    ]
    for key, label in (("over_sleeper", "over a sleeper"), ("mid_span", "mid-span")):
        d, p = rec["default"][key], rec["paper"][key]
        table.append(
            f"| {label} | {d['median']:#.2g} | {band(d)} | median {p['median']:#.2g}, worst band "
            f"{band(p)} |"
        )
    blocks["receptance"] = "\n".join(table)

    blocks["provenance"] = provenance_sentence(output, "standard_convergence")
    return blocks


if __name__ == "__main__" and "--json" in sys.argv:
    script_main(__doc__, measure, render_blocks)
elif __name__ == "__main__":
    unknown = set(sys.argv[1:]) - set(PARTS)
    if unknown:
        raise SystemExit(f"unknown part {sorted(unknown)}: expected some of {', '.join(PARTS)}")
    parts = sys.argv[1:] or list(PARTS)
    output = measure(parts)
    if set(parts) == set(PARTS):
        for name, text in render_blocks(output).items():
            print(f"--- {name}\n{text}\n")
    else:  # the blocks need every part: the numbers of these
        print(json.dumps(output, indent=1))
