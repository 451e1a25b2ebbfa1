"""The profile tables the kernel takes, and what every kind of entry shares: the sample
counts, the checks of an entry's keys, the fitting of a wavelength to its period, and the sum
of the entries on one grid."""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass, field
from typing import Callable, NamedTuple, Optional

import numpy as np

from ...errors import CaseError, check_entry_kind, check_finite_number

#: Samples on the shortest wavelength present: linear interpolation error <= 0.86 % of amplitude.
SAMPLES_PER_WAVELENGTH = 24


#: Samples over a flat's length: interpolation error <= 6e-5 of its depth.
FLAT_SAMPLES = 200


#: Table samples per shortest interval of a non-uniform file.
FILE_OVERSAMPLING = 16


#: Largest table (2**22 float64 = 32 MB); above it the resolution is capped, with a warning.
MAX_SAMPLES = 2**22


#: Largest wheel-radius deviation, as a fraction of the radius.
MAX_WHEEL_DEVIATION = 0.01


#: Keys that choose the rail (``rail = 0 | 1 | "both"``) or the wheel (``wheel = index |
#: "all"``) an entry acts on.
_SELECTORS = {"rail", "wheel"}


class ExcitationWarning(UserWarning):
    """Something about an excitation entry the user should know (unused key, capped table...)."""


class ProfileFitWarning(ExcitationWarning):
    """A wavelength was moved so that a whole number of them fits the ring or the wheel."""


class Component(NamedTuple):
    """One sine component ``amplitude_m * sin(2 pi u / wavelength_m + phase_rad)``.

    ``u`` is the position on the ring (rail) or the rolled distance (wheel); ``wavelength_m`` is
    always a whole fraction of the period.
    """

    wavelength_m: float
    amplitude_m: float
    phase_rad: float


@dataclass(frozen=True, eq=False)
class _PeriodicProfile:
    samples_m: np.ndarray
    period_m: float
    components: list = field(default_factory=list)
    notes: list = field(default_factory=list)

    @property
    def spacing_m(self) -> float:
        """Distance between samples, m."""
        return self.period_m / len(self.samples_m)

    def at(self, u_m) -> np.ndarray:
        """The profile at ``u_m`` (any shape, m), interpolated linearly as the kernel does."""
        u = np.asarray(u_m, dtype=float)
        n = len(self.samples_m)
        if n == 1:
            return np.full(u.shape, self.samples_m[0])
        pos = np.mod(u, self.period_m) / self.period_m * n
        i = np.minimum(np.floor(pos).astype(np.int64), n - 1)
        frac = pos - i
        return self.samples_m[i] * (1.0 - frac) + self.samples_m[(i + 1) % n] * frac


@dataclass(frozen=True, eq=False)
class RailProfile(_PeriodicProfile):
    """Rail irregularity on the ring, positive up.

    Attributes
    ----------
    samples_m : (n,) array
        ``r_rail(i period_m / n)``, m.
    period_m : float
        The ring length ``L``, m.
    components : list of Component
        The sine components of the harmonic and iso3095 entries (files have none).
    notes : list of str
        One per wavelength moved to fit the ring, per file gap or step, per group of ISO bands
        left out, per capped table.
    """


@dataclass(frozen=True, eq=False)
class WheelProfile(_PeriodicProfile):
    """Deviation of the wheel radius over the rolled distance, negative at a flat.

    Attributes
    ----------
    samples_m : (n,) array
        ``r_wheel(i period_m / n)``, m.
    period_m : float
        The circumference ``2 pi R``, m.
    components : list of Component
        The harmonic entries in the sine form of ``Component`` (``A cos(q s / R + phase)`` is
        stored with ``wavelength_m = 2 pi R / q`` and ``phase_rad = phase + pi / 2``).
    notes : list of str
        As for ``RailProfile``.
    """


@dataclass
class _Part:
    """One entry, validated: the samples it needs and how to make them on n samples."""

    need: int
    make: Callable[[int], np.ndarray]
    components: list = field(default_factory=list)
    notes: list = field(default_factory=list)
    max_harmonic: int = 0  # highest ring harmonic it holds exactly (must stay below Nyquist)
    grid_count: int = 0  # a uniform file's own count: the table keeps its points at multiples
    shortest_m: float = math.inf  # its shortest wavelength or flat length, for the cap message


def _entry_list(table: str, entries) -> list:
    if entries is None:
        return []
    if isinstance(entries, dict) or not isinstance(entries, (list, tuple)):
        raise CaseError(f"{table} = {entries!r}: expected an array of tables [[{table}]]")
    for i, entry in enumerate(entries):
        if not isinstance(entry, dict):
            raise CaseError(f"{table}[{i}] = {entry!r}: expected a table")
    return list(entries)


def _kind(name: str, entry: dict, keys_by_kind: dict, default: Optional[str]) -> str:
    """The entry's kind (``default`` where it gives none; None: it must give one), and a
    warning for each key its kind does not read."""
    kind = check_entry_kind(name, entry, tuple(keys_by_kind), default)
    # "rail" / "wheel" choose where the entry acts (profiles_for_vehicle), whatever the kind
    known = {k for keys in keys_by_kind.values() for k in keys} | {"kind"} | _SELECTORS
    for key in entry:
        if key not in known:
            raise CaseError(
                f"unknown key {name}.{key}: [[{name.split('[')[0]}]] takes "
                f"{', '.join(sorted(known))}"
            )
        if key not in ("kind", *_SELECTORS) and key not in keys_by_kind[kind]:
            warnings.warn(
                f"{name}.{key} is not used by kind {kind!r} and is ignored",
                ExcitationWarning,
                stacklevel=3,
            )
    return kind


def _get(entry: dict, key: str, defaults: dict):
    return entry.get(key, defaults.get(key))


def _fast_even(count: float) -> int:
    """The smallest even 5-smooth integer >= count (fast FFT sizes, even so that a point half a
    period from the origin is a sample)."""
    # points 1e-38 m apart ask for an absurd table: past the cap the combined table is capped
    # anyway (with a note), so the count need not be exact there
    from scipy import fft as sp_fft  # here: 0.05 s of imports a smooth track need not pay

    half = max(1, math.ceil(min(count, 4.0 * MAX_SAMPLES) / 2.0 - 1e-9))
    return 2 * sp_fft.next_fast_len(half)


def _percent(ratio: float) -> str:
    p = 100.0 * ratio
    return f"{p:+.2f} %" if abs(p) >= 0.01 else f"{p:+.1e} %"


def _fit_whole_waves(
    name: str, wavelength: float, period: float, where: str, speed: Optional[float]
):
    """``lambda -> P / round(P / lambda)``, at least one wave; a warning and a note if it moved."""
    count = max(1, round(period / wavelength))
    fitted = period / count
    if abs(fitted - wavelength) <= 1e-9 * wavelength:
        return count, fitted, []
    waves = "whole wavelength" if count == 1 else "whole wavelengths"
    note = (
        f"{name}: wavelength {wavelength:.6g} m -> {fitted:.6g} m "
        f"({_percent(fitted / wavelength - 1.0)}) to fit {count} {waves} on the "
        f"{period:.6g} m {where}"
    )
    if speed:
        note += (
            f"; at {speed:g} m/s it passes at {speed / fitted:.1f} Hz instead of "
            f"{speed / wavelength:.1f} Hz"
        )
    warnings.warn(note, ProfileFitWarning, stacklevel=4)
    return count, fitted, [note]


def _phase(name: str, entry: dict, defaults: dict) -> float:
    return check_finite_number(f"{name}.phase_rad", _get(entry, "phase_rad", defaults))


def _sine_part(count: int, amplitude: float, phase: float, period: float) -> _Part:
    """``A sin(2 pi count u / P + phase)``, exact at the samples."""

    def make(n):
        return amplitude * np.sin(2.0 * np.pi * count * np.arange(n) / n + phase)

    return _Part(
        need=_fast_even(SAMPLES_PER_WAVELENGTH * count),
        make=make,
        components=[Component(period / count, amplitude, phase)],
        max_harmonic=count,
        shortest_m=period / count,
    )


def _combine(parts: list, table: str, period: float) -> tuple[np.ndarray, list, list]:
    components = [c for p in parts for c in p.components]
    notes = [note for p in parts for note in p.notes]
    if not parts:
        return np.zeros(1), components, notes
    n = max(p.need for p in parts)
    multiple = 1
    for p in parts:
        if p.grid_count:
            multiple = math.lcm(multiple, p.grid_count)
    if multiple > 1 and multiple * math.ceil(n / multiple) <= MAX_SAMPLES:
        n = multiple * math.ceil(n / multiple)  # uniform files keep their points on the grid
    if n > MAX_SAMPLES:
        n = MAX_SAMPLES
        for p in parts:
            if 2 * p.max_harmonic >= n:
                raise CaseError(
                    f"{table}: a wavelength of {p.shortest_m:.3g} m needs more than "
                    f"the {MAX_SAMPLES} samples railcyc allows on one period: use a "
                    f"longer shortest wavelength (min_wavelength_m for iso3095)"
                )
        shortest = min(p.shortest_m for p in parts)
        per_wave = n * shortest / period
        error = (2.0 * math.pi / per_wave) ** 2 / 8.0
        note = (
            f"{table}: the profile table is capped at {MAX_SAMPLES} samples; the shortest "
            f"wavelength or flat ({shortest:.3g} m) gets {per_wave:.3g} samples, so the "
            f"linear interpolation may be off by up to {error:.1%} of its amplitude"
        )
        warnings.warn(note, ExcitationWarning, stacklevel=3)
        notes.append(note)
    samples = np.zeros(n)
    for p in parts:
        samples += p.make(n)
    if not np.any(samples):
        samples = np.zeros(1)
    return samples, components, notes
