"""The band of the kernel's R table and of its equivalent pads, measured on the static head
response against the FE track: the tables of docs/residual-flexibility.md, "The band" and
"The kernel's form", and the modal contents its status and "What R approximates" name.

    python docs/residual_band.py                                  # the tables, printed
    python docs/page_numbers.py regenerate residual_band          # the page's blocks

The ring, the loads and the solves are those of tests/test_residual_flexibility.py (20 bays,
the paper's modal content, 10 kN lateral and 100 kN vertical at the head over a sleeper and at
mid-span, the two-rail track's static solve with the rail's compliance = the retained modes +
R); the test holds the chosen band and the equivalent pads to 0.1 %, and this script gives the
other rows of the tables.
"""

from __future__ import annotations

import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests"))  # the test's solves, one implementation of each
sys.path.insert(0, str(ROOT / "docs"))  # this script's folder

from page_numbers import sci, script_main  # noqa: E402

import test_residual_flexibility as solves  # noqa: E402
from railcyc.case import resolve_case  # noqa: E402
from railcyc.model import build_model  # noqa: E402
from railcyc.model.residual import (  # noqa: E402
    BAND_BAYS,
    PAD_BAND_BAYS,
    TAPER_BAYS,
    residual_table,
)
from railcyc.studies.references import fe_head_response  # noqa: E402

BAY_M = solves.BAY_M
#: The band + taper of R's table, in bays, of the page's table (the kernel's choice among them).
BANDS = ((0.5, 1.0), (1.0, 0.0), (1.0, 1.0), (1.5, 1.0), (2.0, 0.0), (2.0, 0.5), (2.0, 1.0))
BANDS += ((3.0, 1.0), (4.0, 1.0))
#: The equivalent pads' band, in bays (None: every block).
PAD_BANDS = (None, 1.0, PAD_BAND_BAYS)
#: The static bar of tests/test_standard_preset.py, in % of the FE answer.
STATIC_BAR_PCT = 0.5


def _case() -> dict:
    # the paper's content on a 20-bay ring (its 60-bay cut-offs: 35 modes per direction)
    case = resolve_case(solves.STATIC_CASE)
    case["rail"].update(modes_vertical=34, modes_lateral=34, modes_torsion=34)
    return case


def _largest(errors: dict) -> float:
    """The largest of the eight relative errors, with its sign, in %."""
    return 100.0 * max(errors.values(), key=abs)


def measure() -> dict:
    case = _case()
    model = build_model(case)
    fe = {(w, f): fe_head_response(case, solves.POSITIONS[w], f) for w, f, _ in solves.LOADS}
    whole = solves._Whole(model.rail, model.basis)
    rows = [{"band": "none", "largest_pct": _largest(solves._errors(case, fe, None, None))}]
    for band, taper in BANDS:
        table = solves._Tabled(residual_table(model.rail, model.basis, band * BAY_M, taper * BAY_M))
        errors = solves._errors(case, fe, table.foot_foot, table)
        rows.append({"band": [band, taper], "largest_pct": _largest(errors)})
    rows.append(
        {"band": "whole", "largest_pct": _largest(solves._errors(case, fe, whole.foot_foot, whole))}
    )
    pads = []
    for pad_band in PAD_BANDS:
        errors = {}
        for where, x in solves.POSITIONS.items():
            head = solves.static_vertical_head_with_equivalent_pads(
                case, x, 100.0 if pad_band is None else pad_band * BAY_M
            )
            errors[where] = 100.0 * (head / fe[(where, "vertical")]["vertical_m"] - 1.0)
        pads.append({"pad_band_bays": pad_band, "error_pct": errors})
    standard = resolve_case({})  # the default preset
    paper = build_model(resolve_case({"preset": "paper"})).basis
    return {
        "band_table": rows,
        "equivalent_pads": pads,
        "standard": {
            "cutoffs_hz": [
                standard["rail"][k]
                for k in (
                    "max_frequency_hz",
                    "max_frequency_lateral_hz",
                    "max_frequency_torsion_hz",
                )
            ],
            "modes_per_rail": int(build_model(standard).basis.n_modes),
            "time_step_s": standard["run"]["time_step_s"],
        },
        "paper_highest_hz": {
            d: float(paper.frequency_hz[paper.direction == d].max())
            for d in ("vertical", "lateral", "torsion")
        },
    }


def _hz(f: float) -> str:
    return f"{f / 1000:.3g} kHz" if f >= 1000 else f"{f:.3g} Hz"


def _bays(x: float) -> str:
    return f"{x:g}"


def render_blocks(output: dict) -> dict:
    lines = ["| R kept | largest static error |", "|---|---|"]
    for row in output["band_table"]:
        e = row["largest_pct"]
        if row["band"] == "none":
            lines.append(f"| none (the modes alone) | {e:+.2f} % |")
        elif row["band"] == "whole":
            lines.append(f"| whole R, untabulated | {abs(e) / 100:.0e} (round-off) |")
        else:
            band, taper = row["band"]
            name = f"{_bays(band)} + {_bays(taper)}"
            if (band, taper) == (BAND_BAYS, TAPER_BAYS):
                lines.append(f"| **{name}** (the choice) | **{e:+.3f} %** |")
                continue
            if taper == 0.0 and band == BAND_BAYS:
                name += " (a sharp cut)"
            digits = 2 if abs(e) >= 0.1 else 3
            lines.append(f"| {name} | {e:+.{digits}f} % |")
    pads = ["| equivalent pads kept | over a sleeper | mid-span |", "|---|---|---|"]
    for row in output["equivalent_pads"]:
        band = row["pad_band_bays"]
        if band is None:
            name = "every block"
        elif band == PAD_BAND_BAYS:
            name = f"within {_bays(band)} bays (the choice)"
        else:
            name = f"within {_bays(band)} bay" + ("s" if band != 1.0 else "")
        cells = []
        for e in row["error_pct"].values():
            digits = 4 if abs(e) < 0.05 else 3
            cells.append(f"{e:+.{digits}f} %")
        pads.append(f"| {name} | " + " | ".join(cells) + " |")
    rows = {
        tuple(r["band"]) if isinstance(r["band"], list) else r["band"]: r
        for r in output["band_table"]
    }
    choice = rows[(BAND_BAYS, TAPER_BAYS)]["largest_pct"]
    wider = [
        rows[b]["largest_pct"]
        for b in rows
        if isinstance(b, tuple) and b[0] > BAND_BAYS + TAPER_BAYS - 0.5
    ]
    one = rows[(1.0, 1.0)]["largest_pct"]
    whole = abs(rows["whole"]["largest_pct"])
    findings = (
        "With R whole, the retained modes plus R are the exact static ring, and the track equals "
        f"the FE track to round-off in every direction ({whole / 100:.0e}). The band chosen, R "
        f"whole to {_bays(BAND_BAYS)} bays and tapered to zero at {_bays(BAND_BAYS + TAPER_BAYS)}, "
        f"keeps the worst error at {abs(choice) / STATIC_BAR_PCT:.2f} of the static bar "
        f"({STATIC_BAR_PCT:g} %). Beyond {_bays(BAND_BAYS + TAPER_BAYS)} bays the errors stop "
        f"falling ({', '.join(f'{e:+.3f} %' for e in wider)}): they sit at the floor that R's "
        f"zero mean leaves. One bay is not enough: `1 + 1` is within the bar ({one:+.2f} %), but "
        f"with {'no' if abs(one) > 0.8 * STATIC_BAR_PCT else 'little'} margin. The largest error "
        "is always the roll under the lateral load at mid-span, which torsion carries, and the "
        "torsion's cross terms reach furthest. `tests/test_residual_flexibility.py` checks the "
        "whole R and the chosen band (its bars are stated there); `python docs/residual_band.py` "
        "prints this table, from the same solves."
    )
    s = output["standard"]
    vertical, lateral, torsion = (_hz(f) for f in s["cutoffs_hz"])
    status = (
        "**Status.** railcyc computes R (`railcyc.model.residual`), tests it, and the kernel "
        "takes it with `rail.residual_flexibility = true`. The default `standard` preset is the "
        "paper's track with R and a small modal content: every rail mode below "
        f"{vertical} vertically, {lateral} laterally and {torsion} in torsion "
        f"({s['modes_per_rail']} modes per rail on the 60 bays), at a step of "
        f"{sci(s['time_step_s'], 1)} s. It meets every accuracy bar against independent references "
        '("The accuracy bars"). `preset = "paper"` keeps `false` and stays the paper\'s model, '
        "bit for bit. With `false` every run is bit for bit what it was before R. The "
        "validation of the paper's modes plus R in a prototype is in "
        '[validation.md](validation.md), "A residual-flexibility correction instead of modes".'
    )
    high = {d: _hz(f) for d, f in output["paper_highest_hz"].items()}
    approximates = (
        "R stands in for the left-out modes' stiffness, not for their inertia. That is right "
        "well below the lowest left-out mode, and it becomes wrong as a load's frequency nears "
        "it. The paper's content keeps the vertical bending up to "
        f"{high['vertical']}, the lateral bending up to {high['lateral']} and the torsion up to "
        f"{high['torsion']} (its highest retained modes on 60 bays). validation.md measures what "
        "that costs: the static response and the receptance to 1.6 kHz, and in a vertical "
        "prototype the hanging-sleeper impact. The lateral and torsional parts have not yet "
        "been checked in time."
    )
    return {
        "status": status,
        "approximates": approximates,
        "band": "\n".join(lines),
        "band_findings": findings,
        "equivalent_pads": "\n".join(pads),
    }


if __name__ == "__main__":
    script_main(__doc__, measure, render_blocks)
