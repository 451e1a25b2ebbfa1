"""Wheel defects: a rounded flat and out-of-roundness harmonics."""

from __future__ import annotations

import math
import warnings

import numpy as np

from ...case.schema import ENTRY_KINDS
from ...errors import CaseError, check_count, check_finite_number
from .profile import (
    FLAT_SAMPLES,
    MAX_WHEEL_DEVIATION,
    ExcitationWarning,
    _fast_even,
    _fit_whole_waves,
    _get,
    _Part,
    _phase,
    _sine_part,
)

_WHEEL_KEYS = {
    "flat": ("length_m", "depth_m", "position_m"),
    "harmonic": ("order", "wavelength_m", "amplitude_m", "phase_rad"),
    "file": ("path",),
}


WHEEL_DEFAULTS = {
    "kind": ENTRY_KINDS[("excitation", "wheel")][1],
    "length_m": 0.05,
    "depth_m": 0.0,
    "phase_rad": 0.0,
}


def _wheel_flat(name: str, entry: dict, radius: float) -> _Part:
    circumference = 2.0 * math.pi * radius
    length = check_finite_number(
        f"{name}.length_m",
        _get(entry, "length_m", WHEEL_DEFAULTS),
        low=0.0,
        high=circumference,
        low_inclusive=False,
        high_inclusive=False,
    )
    depth = check_finite_number(
        f"{name}.depth_m",
        _get(entry, "depth_m", WHEEL_DEFAULTS),
        low=0.0,
        high=MAX_WHEEL_DEVIATION * radius,
    )
    centre = entry.get("position_m")
    centre = (
        math.pi * radius if centre is None else check_finite_number(f"{name}.position_m", centre)
    )
    notes = []
    concave_depth = length**2 / (2.0 * math.pi**2 * radius)
    if depth > concave_depth:
        note = (
            f"{name}: the rounded flat ({length:g} m long, {depth:g} m deep) is concave at "
            f"its centre (deeper than l^2 / (2 pi^2 R) = {concave_depth:.3g} m): a straight "
            f"rail would bridge it, but the point contact follows the radius deviation"
        )
        warnings.warn(note, ExcitationWarning, stacklevel=3)
        notes.append(note)

    def make(n):
        s = np.arange(n) * (circumference / n)
        offset = np.mod(s - centre + 0.5 * circumference, circumference) - 0.5 * circumference
        inside = np.abs(offset) < 0.5 * length
        return np.where(inside, -0.5 * depth * (1.0 + np.cos(2.0 * np.pi * offset / length)), 0.0)

    return _Part(
        need=_fast_even(FLAT_SAMPLES * circumference / length),
        make=make,
        notes=notes,
        shortest_m=length,
    )


def _wheel_harmonic(name: str, entry: dict, radius: float) -> _Part:
    circumference = 2.0 * math.pi * radius
    has_order, has_wavelength = "order" in entry, "wavelength_m" in entry
    if has_order == has_wavelength:
        raise CaseError(
            f"{name}: kind 'harmonic' takes either order (lobes per revolution) or "
            f"wavelength_m, {'not both' if has_order else 'and neither was given'}"
        )
    if "amplitude_m" not in entry:
        raise CaseError(f"{name}.amplitude_m is missing: kind 'harmonic' needs an amplitude")
    amplitude = check_finite_number(
        f"{name}.amplitude_m", entry["amplitude_m"], low=0.0, high=MAX_WHEEL_DEVIATION * radius
    )
    phase = _phase(name, entry, WHEEL_DEFAULTS)
    notes = []
    if has_order:
        order = check_count(f"{name}.order", entry["order"], low=1)
    else:
        wavelength = check_finite_number(
            f"{name}.wavelength_m", entry["wavelength_m"], low=0.0, low_inclusive=False
        )
        order, _, notes = _fit_whole_waves(
            name, wavelength, circumference, "wheel circumference", None
        )
    # A cos(q s / R + phase) = A sin(2 pi q s / (2 pi R) + phase + pi/2)
    part = _sine_part(order, amplitude, phase + 0.5 * math.pi, circumference)
    part.notes = notes
    return part
