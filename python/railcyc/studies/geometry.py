"""``railcyc geometry``: the contact geometry of the case's wheelsets on its rails, tabulated
over the lateral displacement, with the equivalent conicity and the flange-contact onset
(docs/wheel-rail-geometry.md)."""

from __future__ import annotations

import csv
import json
from pathlib import Path

import numpy as np

from ..errors import RunIOError
from ..model.contact_geometry import (
    JUMP_RESOLUTION_M,
    case_wheelsets,
    contact_table,
    equivalent_conicity,
    flange_contact_onset_m,
)
from ..run.lock import RunFolderLock
from ..run.output import make_output_folder

__all__ = ["case_wheelsets", "write_geometry", "CONICITY_AMPLITUDES_M"]

#: The amplitudes of EN 15302's equivalent conicity that the summary reports.
CONICITY_AMPLITUDES_M = (0.001, 0.002, 0.003, 0.004, 0.005, 0.006)


def _summary(table: dict) -> dict:
    y = table["lateral_displacement_m"]
    moved = np.maximum(
        np.abs(np.diff(table["wheel_contact_m_left"])),
        np.abs(np.diff(table["wheel_contact_m_right"])),
    )
    # a jump: a contact point that moves over 1 mm on its wheel within two bisection widths
    close = np.nonzero((np.diff(y) <= 2 * JUMP_RESOLUTION_M) & (moved > 1e-3))[0]
    return {
        "equivalent_conicity": {
            f"{a * 1e3:g}_mm": equivalent_conicity(table, a)
            for a in CONICITY_AMPLITUDES_M
            if a <= min(-y[0], y[-1]) + 1e-12
        },
        "flange_contact_onset_m": flange_contact_onset_m(table),
        "contact_jumps_at_m": [float(0.5 * (y[i] + y[i + 1])) for i in close],
        "rows": int(y.size),
    }


def write_geometry(
    case: dict,
    out,
    lateral_range_m: float = 0.010,
    step_m: float = 5.0e-5,
    plot: bool = True,
) -> dict:
    """Tabulate every wheelset of ``case`` into ``out``: ``contact_geometry_K.csv`` and
    ``.npz``, ``summary.json`` and (``plot``) the figures; returns the summary."""
    wheelsets = case_wheelsets(case)  # every input checked before the folder is touched
    folder = Path(out)
    tables: list = []
    shapes: list = []
    summary: dict = {"wheelsets": []}
    with RunFolderLock(folder):
        make_output_folder(folder)
        for k, wheelset in enumerate(wheelsets):
            table = contact_table(wheelset, lateral_range_m, step_m)
            tables.append(table)
            shapes.append(
                {
                    "wheel": (wheelset.wheel_left.s_m, wheelset.wheel_left.z_m),
                    "rail": (wheelset.rail_left.s_m, wheelset.rail_left.z_m),
                }
            )
            names = list(table)
            try:
                np.savez(folder / f"contact_geometry_{k}.npz", **table)
                with open(folder / f"contact_geometry_{k}.csv", "w", newline="") as f:
                    writer = csv.writer(f)
                    writer.writerow(names)
                    for row in zip(*(table[n] for n in names)):
                        writer.writerow([f"{v:.12g}" for v in row])
            except OSError as e:
                raise RunIOError.from_os_error(f"cannot write the tables in {folder}", e) from None
            summary["wheelsets"].append({"wheelset": k, **_summary(table)})
        figures: list = []
        if plot:
            from ..plot import plot_contact_geometry

            figures = [str(p) for p in plot_contact_geometry(folder, tables, shapes)]
        summary["figures"] = figures
        try:
            (folder / "summary.json").write_text(json.dumps(summary, indent=1) + "\n")
        except OSError as e:
            raise RunIOError.from_os_error(f"cannot write {folder / 'summary.json'}", e) from None
    return summary
