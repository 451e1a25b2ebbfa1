"""The profiles of a case: one rail profile per rail and one wheel profile per wheel."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Callable, Optional, Sequence, Union

import numpy as np

from ...case.schema import ENTRY_KINDS
from ...errors import CaseError, check_count, check_finite_number
from .files import _file_part
from .profile import (
    MAX_WHEEL_DEVIATION,
    RailProfile,
    WheelProfile,
    _combine,
    _entry_list,
    _kind,
)
from .rail import _RAIL_KEYS, _rail_harmonic, _rail_iso3095
from .wheel import _WHEEL_KEYS, _wheel_flat, _wheel_harmonic


def rail_profile(
    entries: Optional[Sequence[dict]],
    length_m: float,
    *,
    speed_m_per_s: Optional[float] = None,
    base_dir: Union[str, Path, None] = None,
) -> RailProfile:
    """The rail irregularity of ``[[excitation.rail]]`` entries on a ring of ``length_m``.

    Parameters
    ----------
    entries : list of dict
        The ``excitation.rail`` entries of a resolved case; they add up.  ``None`` or ``[]``
        gives the zero profile.
    length_m : float
        Ring length ``L`` (the period), m.
    speed_m_per_s : float, optional
        When given (and not 0), the notes on moved wavelengths also say the passing frequency.
    base_dir : path, optional
        Folder that a relative file ``path`` resolves against (the case file's folder).
    """
    length = check_finite_number("length_m", length_m, low=0.0, low_inclusive=False)
    speed = None
    if speed_m_per_s is not None:
        speed = abs(check_finite_number("speed_m_per_s", speed_m_per_s))
    parts = []
    for i, entry in enumerate(_entry_list("excitation.rail", entries)):
        name = f"excitation.rail[{i}]"
        kind = _kind(name, entry, _RAIL_KEYS, ENTRY_KINDS[("excitation", "rail")][1])
        if kind == "harmonic":
            parts.append(_rail_harmonic(name, entry, length, speed))
        elif kind == "iso3095":
            parts.append(_rail_iso3095(name, entry, length))
        else:
            parts.append(_file_part(name, entry, length, base_dir, ("x_m", "z_m"), "ring", None))
    samples, components, notes = _combine(parts, "excitation.rail", length)
    return RailProfile(samples_m=samples, period_m=length, components=components, notes=notes)


def wheel_profile(
    entries: Optional[Sequence[dict]],
    wheel_radius_m: float,
    *,
    base_dir: Union[str, Path, None] = None,
) -> WheelProfile:
    """The wheel irregularity of ``[[excitation.wheel]]`` entries on a wheel of this radius.

    Parameters
    ----------
    entries : list of dict
        The ``excitation.wheel`` entries of a resolved case; they add up.
    wheel_radius_m : float
        Rolling radius ``R``, m; the period is ``2 pi R``.
    base_dir : path, optional
        Folder that a relative file ``path`` resolves against.
    """
    radius = check_finite_number("wheel_radius_m", wheel_radius_m, low=0.0, low_inclusive=False)
    circumference = 2.0 * math.pi * radius
    parts = []
    for i, entry in enumerate(_entry_list("excitation.wheel", entries)):
        name = f"excitation.wheel[{i}]"
        kind = _kind(name, entry, _WHEEL_KEYS, ENTRY_KINDS[("excitation", "wheel")][1])
        if kind == "flat":
            parts.append(_wheel_flat(name, entry, radius))
        elif kind == "harmonic":
            parts.append(_wheel_harmonic(name, entry, radius))
        else:
            parts.append(
                _file_part(
                    name,
                    entry,
                    circumference,
                    base_dir,
                    ("s_m", "r_m"),
                    "wheel circumference",
                    MAX_WHEEL_DEVIATION * radius,
                )
            )
    samples, components, notes = _combine(parts, "excitation.wheel", circumference)
    return WheelProfile(
        samples_m=samples, period_m=circumference, components=components, notes=notes
    )


def profiles_from_case(
    case: dict, base_dir: Union[str, Path, None] = None
) -> tuple[RailProfile, WheelProfile]:
    """Rail and wheel profiles of a resolved case (``railcyc.case.resolve_case``).

    The ring length is ``track.bays * track.bay_length_m``, the wheel radius
    ``vehicle.wheel_radius_m``; ``base_dir`` is the case file's folder.
    """
    excitation = case.get("excitation", {})
    track = case["track"]
    length = check_count("track.bays", track["bays"], low=1) * check_finite_number(
        "track.bay_length_m", track["bay_length_m"], low=0.0, low_inclusive=False
    )
    rail = rail_profile(
        excitation.get("rail", []),
        length,
        speed_m_per_s=case["run"]["speed_m_per_s"],
        base_dir=base_dir,
    )
    wheel = wheel_profile(
        excitation.get("wheel", []), case["vehicle"]["wheel_radius_m"], base_dir=base_dir
    )
    return rail, wheel


def _targets(name: str, entry: dict, key: str, everything: str, count: int) -> range:
    """The indices an entry's ``rail`` or ``wheel`` key names (all of them by default)."""
    value = entry.get(key, everything)
    if value == everything:
        return range(count)
    if isinstance(value, bool) or not isinstance(value, int) or not 0 <= value < count:
        raise CaseError(
            f"{name}.{key} = {value!r}: expected {everything!r} or an index 0 ... {count - 1}"
        )
    return range(value, value + 1)


def profiles_for_vehicle(
    case: dict,
    wheel_radius_m: Union[Sequence[float], np.ndarray],
    base_dir: Union[str, Path, None] = None,
) -> tuple[list, list]:
    """One rail profile per rail and one wheel profile per wheel of a resolved case.

    An entry of ``[[excitation.rail]]`` acts on ``rail = 0 | 1 | "both"`` (default ``"both"``),
    one of ``[[excitation.wheel]]`` on ``wheel = index | "all"`` (default ``"all"``); each wheel
    profile has the period of its own wheel's circumference ``2 pi R_w``.
    """
    excitation = case.get("excitation", {})
    track = case["track"]
    rails = track["rails"]
    length = check_count("track.bays", track["bays"], low=1) * check_finite_number(
        "track.bay_length_m", track["bay_length_m"], low=0.0, low_inclusive=False
    )
    rail_entries = _entry_list("excitation.rail", excitation.get("rail", []))
    wheel_entries = _entry_list("excitation.wheel", excitation.get("wheel", []))
    per_rail: list[list[dict]] = [[] for _ in range(rails)]
    for i, entry in enumerate(rail_entries):
        for r in _targets(f"excitation.rail[{i}]", entry, "rail", "both", rails):
            per_rail[r].append(entry)
    n_wheels = len(wheel_radius_m)
    per_wheel: list[list[dict]] = [[] for _ in range(n_wheels)]
    for i, entry in enumerate(wheel_entries):
        for w in _targets(f"excitation.wheel[{i}]", entry, "wheel", "all", n_wheels):
            per_wheel[w].append(entry)
    speed = case["run"]["speed_m_per_s"]
    rail = _shared(
        per_rail,
        lambda entries: rail_profile(entries, length, speed_m_per_s=speed, base_dir=base_dir),
    )
    wheel = _shared(
        [(entries, float(radius)) for entries, radius in zip(per_wheel, wheel_radius_m)],
        lambda group: wheel_profile(group[0], group[1], base_dir=base_dir),
    )
    return rail, wheel


def _shared(groups: list, make: Callable) -> list:
    """make(entries) for each group, built once for groups that hold the same entries."""
    built: list = []
    out: list = []
    for entries in groups:
        for other, profile in built:
            if other == entries:
                out.append(profile)
                break
        else:
            profile = make(entries)
            built.append((entries, profile))
            out.append(profile)
    return out
