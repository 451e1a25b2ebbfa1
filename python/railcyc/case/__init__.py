"""Case files: the TOML contract of docs/case-format.md, loaded, checked against a preset
(``standard``, the default, or ``paper``) and resolved into a plain nested dict of values.

Every key of the contract is declared once, in the typed tables of ``case.schema`` (type,
unit, paper and standard values, range, meaning, which models use it); ``case.presets`` reads
the presets off them and ``case.checks`` holds the checks between keys.  Loading rejects
unknown keys, wrong types and values out of range with a message that names the key, the value
and what is allowed, before any work is done.
"""

from __future__ import annotations

import copy
import sys
from pathlib import Path
from typing import Any, Callable, Union

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib

from pydantic import ValidationError

from ..errors import CaseError, check_entry_kind
from .checks import (
    BUILT_IN_PROFILE_NAMES,
    CORRUGATION_SCHEMES,
    NODES_PER_WAVELENGTH,
    PROFILE_FILE_KEYS,
    PROFILE_KEYS,
    ImplausibleCaseWarning,
    UnusedKeyWarning,
    _warn_unused,
    check_corrugation_table,
    check_plausible,
    check_settlement_table,
    check_speed_list,
    refuse_profile_keys,
    track_critical_speed_m_per_s,
)
from .presets import (
    DEFAULT_PRESET,
    HALF_TRACK,
    OPTIONAL_KEYS,
    PAPER_PRESET,
    PRESETS,
    STANDARD_CHANGES,
    TABLE_ARRAYS,
    USED_KEYS,
)
from .schema import (
    ARRAY_TABLES,
    ENTRY_KINDS,
    SCHEMA_FILE,
    TABLES,
    array_tables_markdown,
    check_key,
    json_schema,
    json_schema_text,
    key_tables_markdown,
)

__all__ = [
    "PAPER_PRESET",
    "STANDARD_CHANGES",
    "OPTIONAL_KEYS",
    "TABLE_ARRAYS",
    "USED_KEYS",
    "PRESETS",
    "DEFAULT_PRESET",
    "HALF_TRACK",
    "CORRUGATION_SCHEMES",
    "NODES_PER_WAVELENGTH",
    "load_case",
    "resolve_case",
    "check_key",
    "check_corrugation_table",
    "check_settlement_table",
    "check_speed_list",
    "check_plausible",
    "refuse_profile_keys",
    "PROFILE_KEYS",
    "track_critical_speed_m_per_s",
    "json_schema",
    "json_schema_text",
    "SCHEMA_FILE",
    "key_tables_markdown",
    "array_tables_markdown",
    "ImplausibleCaseWarning",
    "UnusedKeyWarning",
]

#: The rail's frequency cut-offs: every direction's, and each direction's own.
_CUTOFF_KEYS = (
    "max_frequency_hz",
    "max_frequency_vertical_hz",
    "max_frequency_lateral_hz",
    "max_frequency_torsion_hz",
)


def _unknown_key_message(table: str) -> Callable[[str], str]:
    def message(key: str) -> str:
        allowed = sorted(
            set(TABLES[table].model_fields if table in TABLES else ())
            | {k for t, k in TABLE_ARRAYS if t == table}
        )
        return f"unknown key {table}.{key}: [{table}] takes {', '.join(allowed)}"

    return message


def _validate(model, name: str, values: dict, unknown: Callable[[str], str]) -> None:
    """Validate ``values`` with the table's model; its first error becomes a CaseError with the
    schema's message for that key (``check_key``)."""
    try:
        model.model_validate(values)
    except ValidationError as e:
        error = e.errors()[0]
        key = error["loc"][0]
        if error["type"] == "extra_forbidden":
            raise CaseError(unknown(str(key))) from None
        if name in TABLES:
            check_key(name, str(key), values[key])  # raises with the declaration's words
        raise CaseError(f"{name}.{key} = {values[key]!r}: {error['msg']}") from None


def resolve_case(user: dict) -> dict:
    """Merge a parsed case over its preset and check it against the schema: an unknown table
    or key, a wrong type, a non-finite number or a value out of its declared range raises
    CaseError naming the key, the value and what is allowed.  Returns a plain nested dict."""
    if not isinstance(user, dict):
        raise CaseError(f"case = {user!r}: expected a table of tables")
    preset = user.get("preset", DEFAULT_PRESET)
    if preset not in PRESETS:
        raise CaseError(f"preset = {preset!r}: expected one of {', '.join(map(repr, PRESETS))}")
    case = copy.deepcopy(PAPER_PRESET)
    case["preset"] = preset
    if preset == "standard":
        given = user.get("rail", {}) if isinstance(user.get("rail"), dict) else {}
        counts = {"modes_vertical", "modes_lateral", "modes_torsion"} & set(given)
        for table, values in STANDARD_CHANGES.items():
            for key, value in values.items():
                if key in _CUTOFF_KEYS and key not in given:
                    if counts and "max_frequency_hz" not in given:
                        continue  # the user's mode counts replace the preset's cut-offs
                    if key != "max_frequency_hz" and "max_frequency_hz" in given:
                        continue  # the user's cut-off replaces the preset's in every direction
                case[table][key] = value
    case["ballast"]["gap"] = []
    case["settlement"]["support"] = []
    case["excitation"] = {"rail": [], "wheel": []}
    tables = set(PAPER_PRESET) | {"excitation"}
    for table, content in user.items():
        if table == "preset":
            continue
        if table not in tables:
            what = f"table [{table}]" if isinstance(content, dict) else f"key {table}"
            raise CaseError(
                f"unknown {what} at the top of the case: expected one of "
                f"{', '.join(sorted(tables | {'preset'}))}{_home_hint(table)}"
            )
        if not isinstance(content, dict):
            raise CaseError(f"{table} = {content!r}: expected a table [{table}]")
        arrays = {k: v for k, v in content.items() if (table, k) in TABLE_ARRAYS}
        keys = {k: v for k, v in content.items() if k not in arrays}
        if table in TABLES:
            _validate(TABLES[table], table, keys, _unknown_key_message(table))
        elif keys:  # [excitation] holds arrays of tables only
            raise CaseError(_unknown_key_message(table)(next(iter(keys))))
        case[table].update(keys)
        for key, value in arrays.items():
            case[table][key] = _entries(
                f"{table}.{key}", value, ARRAY_TABLES[(table, key)], ENTRY_KINDS.get((table, key))
            )
    if "time_step_s" in user.get("run", {}) and "time_step_auto" not in user.get("run", {}):
        case["run"]["time_step_auto"] = False  # a step the user chose is kept, or refused
    check_corrugation_table(case["corrugation"])
    check_settlement_table(case["settlement"])
    if case["track"]["rails"] == 1:
        _half_track_defaults(case, user)
    _warn_unused(case, user)
    return case


def _home_hint(name: str) -> str:
    """For a top-level entry that is a key of a table (``speed_m_per_s = 40`` above every
    table): where it belongs."""
    homes = sorted(
        {t for t, keys in PAPER_PRESET.items() if isinstance(keys, dict) and name in keys}
        | {t for t, k in (*OPTIONAL_KEYS, *TABLE_ARRAYS) if k == name}
    )
    if not homes:
        return ""
    where = " or ".join(f"[{t}]" for t in homes)
    return f"; {name} is a key of {where}: write it on a line below [{homes[0]}]"


def _half_track_defaults(case: dict, user: dict) -> None:
    for (table, key), (default, allowed) in HALF_TRACK.items():
        given = user.get(table, {}).get(key)
        if given is None:
            case[table][key] = default
        elif given not in allowed:
            raise CaseError(
                f"{table}.{key} = {given!r} is not available with track.rails = 1 "
                f"(the vertical half-track): expected "
                f"{' or '.join(map(repr, allowed))}"
            )


def load_case(path: Union[str, Path, None] = None) -> dict:
    """Read and resolve a case file; ``None`` gives the default (``standard``) preset."""
    if path is None:
        return resolve_case({})
    path = Path(path)
    try:
        text = path.read_text()
    except OSError as e:
        raise CaseError(f"case file {str(path)!r} cannot be read: {e.strerror}") from None
    try:
        user = tomllib.loads(text)
    except tomllib.TOMLDecodeError as e:
        raise CaseError(f"case file {str(path)!r} is not valid TOML: {e}") from None
    case = resolve_case(user)
    # profile files are named relative to the case file; keep them findable from anywhere
    # (the resolved case.toml of a run is written elsewhere)
    vehicle_path = case["vehicle"].get("path")
    if isinstance(vehicle_path, str) and not Path(vehicle_path).is_absolute():
        case["vehicle"]["path"] = str((path.parent / vehicle_path).resolve())
    for table, key in PROFILE_FILE_KEYS:
        if key in case[table]:
            case[table][key] = _profile_paths(case[table][key], path.parent)
    for kind in ("rail", "wheel"):
        for entry in case["excitation"][kind]:
            if isinstance(entry.get("path"), str) and not Path(entry["path"]).is_absolute():
                entry["path"] = str((path.parent / entry["path"]).resolve())
    return case


def _profile_paths(value: Any, folder: Path) -> Any:
    """A transverse profile key's file names made absolute (built-in names stay)."""
    if isinstance(value, list):
        return [_profile_paths(v, folder) for v in value]
    if not isinstance(value, str) or value in BUILT_IN_PROFILE_NAMES:
        return value
    return value if Path(value).is_absolute() else str((folder / value).resolve())


def _entries(name: str, value: Any, model, kinds=None) -> list[dict]:
    """The entries of the array of tables ``name``, each checked against ``model``, and with
    ``kinds`` (the kinds allowed, and the default kind or None) its ``kind`` too."""
    if not isinstance(value, list) or not all(isinstance(v, dict) for v in value):
        raise CaseError(f"{name} = {value!r}: expected an array of tables [[{name}]]")
    keys = tuple(model.model_fields)
    for i, entry in enumerate(value):

        def unknown(key: str, i: int = i) -> str:
            return f"unknown key {name}[{i}].{key}: [[{name}]] takes {', '.join(keys)}"

        _validate(model, f"{name}[{i}]", entry, unknown)
        if kinds is not None:
            check_entry_kind(f"{name}[{i}]", entry, *kinds)
    return [dict(v) for v in value]
