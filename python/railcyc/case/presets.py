"""The two presets, ``paper`` and ``standard``, as the schema declares them: the paper value of
every key is its field's default, the standard value (where it differs) its ``standard``.

``standard``, the default: the paper's track with the smallest modal content plus the residual
flexibility R of the truncated modes that meets every accuracy bar (docs/residual-flexibility.md,
"The accuracy bars"): every rail mode below 2.3 kHz vertically (the receptance bar decides it),
700 Hz laterally and 550 Hz in torsion, with R; the creep forces on the modes up to 2.5 kHz
(they act once a case raises the cut-offs: beyond that band the steady creep law does not hold
and its damping would bound the step, docs/model.md section 7); the step those modes allow at
40 m/s, 9e-5 s (0.77 of RK4's bound, which the creep forces' damping of a torsion mode sets),
every step recorded; and the start on the quasi-static trajectory, velocities included, so that
a run does not begin with a start transient (docs/model.md section 9).  A mode count given
without a ``max_frequency_hz`` replaces the cut-offs; a given ``max_frequency_hz`` replaces the
lateral and torsion ones too (``resolve_case``).
"""

from __future__ import annotations

from typing import Any

from .schema import ARRAY_TABLES, TABLES, choices, extra, field_info, keys_of

__all__ = [
    "PAPER_PRESET",
    "STANDARD_CHANGES",
    "OPTIONAL_KEYS",
    "TABLE_ARRAYS",
    "USED_KEYS",
    "PRESETS",
    "DEFAULT_PRESET",
    "HALF_TRACK",
]

PRESETS = ("paper", "standard")
DEFAULT_PRESET = "standard"

#: The reference parameter set of the paper (docs/paper-case.md), ``preset = "paper"``: every
#: key with a paper value.
PAPER_PRESET: dict[str, dict[str, Any]] = {
    table: {
        name: field_info(table, name).get_default(call_default_factory=True)
        for name in keys_of(table)
        if field_info(table, name).get_default(call_default_factory=True) is not None
    }
    for table in TABLES
}

#: Keys the contract allows without a paper value: (table, key) -> what the value may be.
OPTIONAL_KEYS: dict[tuple[str, str], str] = {
    (table, name): extra(table, name).get("note") or extra(table, name).get("unit", "")
    for table in TABLES
    for name in keys_of(table)
    if name not in PAPER_PRESET[table]
}

#: All that ``preset = "standard"`` changes.
STANDARD_CHANGES: dict[str, dict[str, Any]] = {}
for _table, _model in TABLES.items():
    for _name in _model.model_fields:
        if "standard" in extra(_table, _name):
            STANDARD_CHANGES.setdefault(_table, {})[_name] = extra(_table, _name)["standard"]

#: Arrays of tables: (table, subtable) -> the keys each entry may hold.
TABLE_ARRAYS: dict[tuple[str, str], tuple[str, ...]] = {
    where: tuple(model.model_fields) for where, model in ARRAY_TABLES.items()
}


def _used_keys() -> dict[tuple[str, str], set[str]]:
    used = {}
    for table in ("vehicle", "sleeper"):
        models = choices(table, "model")
        for model in models:
            used[(table, model)] = {
                name
                for name in TABLES[table].model_fields
                if model in extra(table, name).get("used_by", models)
            }
    return used


#: Keys each model choice uses; a given key outside the set gets a warning that names it.
USED_KEYS = _used_keys()

#: With rails = 1 the preset's defaults change to these, and nothing else is allowed
#: (docs/case-format.md, "The half-track").
HALF_TRACK = {
    ("vehicle", "model"): ("wheel", ("wheel", "quarter_car", "car", "file")),
    ("sleeper", "model"): ("rigid", ("rigid",)),
    ("contact", "tangential"): ("none", ("none",)),
}
