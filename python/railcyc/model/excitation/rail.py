"""Rail roughness: a harmonic (the paper's corrugation) and a random profile at the EN ISO
3095:2013 limit, with the one-third-octave bands both use."""

from __future__ import annotations

import math
from typing import Optional

import numpy as np

from ...errors import CaseError, check_count, check_finite_number
from .profile import (
    SAMPLES_PER_WAVELENGTH,
    Component,
    _fast_even,
    _fit_whole_waves,
    _get,
    _Part,
    _phase,
    _sine_part,
)

#: EN ISO 3095:2013 rail-roughness limit (docs/roughness.md): (nominal one-third-octave band
#: centre wavelength in m, level in dB re 1 µm), longest band first.
ISO3095_LIMIT: tuple[tuple[float, float], ...] = tuple(
    (mm * 1e-3, level)
    for mm, level in (
        (2000, 17.1),
        (1600, 17.1),
        (1250, 17.1),
        (1000, 17.1),
        (800, 17.1),
        (630, 17.1),
        (500, 17.1),
        (400, 17.1),
        (315, 15.0),
        (250, 13.0),
        (200, 11.0),
        (160, 9.0),
        (125, 7.0),
        (100, 4.9),
        (80, 2.9),
        (63, 0.9),
        (50, -1.1),
        (40, -3.2),
        (31.5, -5.0),
        (25, -5.6),
        (20, -6.2),
        (16, -6.8),
        (12.5, -7.4),
        (10, -8.0),
        (8, -8.6),
        (6.3, -9.2),
        (5, -9.8),
        (4, -10.4),
        (3.15, -11.0),
        (2.5, -11.6),
        (2, -12.2),
        (1.6, -12.8),
        (1.25, -13.4),
        (1, -14.0),
        (0.8, -14.0),
    )
)


# Exact band centres of the base-10 series (IEC 61260-1, ISO 266) whose rounded values the table
# names: 10^(k/10) mm for k = 33 (1995 mm, "2000") down to -1 (0.794 mm, "0.8").  The band edges
# 10^(+-1/20) lambda_c (factor 1.1220, vs 2^(1/6) = 1.1225 of the base-2 series) make adjacent
# bands meet exactly, so every ring harmonic belongs to one band at most.
BAND_CENTRES_M = tuple(10.0 ** ((33 - i) / 10.0) * 1e-3 for i in range(len(ISO3095_LIMIT)))


_BAND_HALF_WIDTH = 10.0 ** (1.0 / 20.0)


_RAIL_KEYS = {
    "harmonic": ("wavelength_m", "amplitude_m", "phase_rad"),
    "iso3095": ("seed", "min_wavelength_m", "max_wavelength_m", "components_per_band"),
    "file": ("path",),
}


#: Defaults of the keys that have one (docs/case-format.md lists them).
#: No kind: an entry must give its own (``railcyc.case.schema.ENTRY_KINDS``).
RAIL_DEFAULTS = {
    "wavelength_m": 0.0374,
    "amplitude_m": 1.66e-6,
    "phase_rad": 0.0,
    "seed": 0,
}


def iso3095_level_db(wavelength_m: float) -> float:
    """The ISO 3095:2013 limit level (dB re 1 µm) of the one-third-octave band holding a
    wavelength; a sine of that level has the amplitude ``sqrt(2) 10^(level / 20)`` um."""
    wavelength = check_finite_number("wavelength_m", wavelength_m, low=0.0, low_inclusive=False)
    for centre, (_, level) in zip(BAND_CENTRES_M, ISO3095_LIMIT):
        if centre / _BAND_HALF_WIDTH < wavelength <= centre * _BAND_HALF_WIDTH:
            return level
    raise CaseError(
        f"wavelength_m = {wavelength!r}: expected a wavelength in the ISO 3095 "
        f"table, {ISO3095_LIMIT[-1][0] * 1e3:g} ... {ISO3095_LIMIT[0][0] * 1e3:g} mm"
    )


def third_octave_levels(samples_m, length_m: float) -> tuple[np.ndarray, np.ndarray]:
    """One-third-octave band levels of a periodic profile, in dB re 1 µm.

    The power (mean square) of every DFT harmonic ``m`` (wavenumber ``2 pi m / L``) of the
    samples is summed over the bands of ``ISO3095_LIMIT`` (edges ``10^(+-1/20)`` about the exact
    centres; the mean is left out).  On the ring the harmonics are exact, so there is no leakage.

    Parameters
    ----------
    samples_m : (n,) array
        ``r(i L / n)``, m.
    length_m : float
        The period ``L``, m.

    Returns
    -------
    wavelengths_m : (35,) array
        The nominal band centres of ``ISO3095_LIMIT``, longest first.
    levels_db : (35,) array
        ``10 log10(sum of power / (1 um)^2)``; ``-inf`` for a band without power, NaN for a band
        that holds no ring harmonic or is not fully resolved by the samples (above Nyquist).
    """
    samples = np.asarray(samples_m, dtype=float)
    if samples.ndim != 1 or samples.size == 0 or not np.all(np.isfinite(samples)):
        raise CaseError("samples_m: expected a non-empty 1-D array of finite numbers")
    length = check_finite_number("length_m", length_m, low=0.0, low_inclusive=False)
    n = samples.size
    spectrum = np.fft.rfft(samples) / n
    power = 2.0 * np.abs(spectrum) ** 2  # mean square of harmonic m: amplitude^2 / 2
    power[0] = 0.0
    if n % 2 == 0:
        power[-1] /= 2.0  # the Nyquist harmonic has no conjugate partner
    cumulative = np.concatenate(([0.0], np.cumsum(power)))
    highest = n // 2
    levels = np.full(len(ISO3095_LIMIT), np.nan)
    for b, centre in enumerate(BAND_CENTRES_M):
        first, last = band_harmonics(length, centre)
        if first > last or last > highest:
            continue
        band_power = cumulative[last + 1] - cumulative[first]
        with np.errstate(divide="ignore"):
            levels[b] = 10.0 * np.log10(band_power / 1e-12)
    return np.array([w for w, _ in ISO3095_LIMIT]), levels


def _rail_harmonic(name: str, entry: dict, length: float, speed: Optional[float]) -> _Part:
    wavelength = check_finite_number(
        f"{name}.wavelength_m",
        _get(entry, "wavelength_m", RAIL_DEFAULTS),
        low=0.0,
        low_inclusive=False,
    )
    amplitude = check_finite_number(
        f"{name}.amplitude_m", _get(entry, "amplitude_m", RAIL_DEFAULTS), low=0.0
    )
    phase = _phase(name, entry, RAIL_DEFAULTS)
    count, _, notes = _fit_whole_waves(name, wavelength, length, "ring", speed)
    part = _sine_part(count, amplitude, phase, length)
    part.notes = notes
    return part


def band_harmonics(length: float, centre: float) -> tuple[int, int]:
    """Ring harmonics m with wavenumber 2 pi m / L in [k_c / g, k_c g), g = 10^(1/20): the
    ring length (m) and a one-third-octave band's centre wavelength (m) give its first and last
    harmonic."""
    low = length / (centre * _BAND_HALF_WIDTH)
    high = length * _BAND_HALF_WIDTH / centre
    return math.ceil(low), math.ceil(high) - 1


def _rail_iso3095(name: str, entry: dict, length: float) -> _Part:
    seed = check_count(f"{name}.seed", _get(entry, "seed", RAIL_DEFAULTS), low=0)
    shortest = entry.get("min_wavelength_m")
    longest = entry.get("max_wavelength_m")
    if shortest is not None:
        shortest = check_finite_number(
            f"{name}.min_wavelength_m", shortest, low=0.0, low_inclusive=False
        )
    if longest is not None:
        longest = check_finite_number(
            f"{name}.max_wavelength_m", longest, low=0.0, low_inclusive=False
        )
        if shortest is not None and longest < shortest:
            raise CaseError(
                f"{name}.max_wavelength_m = {longest!r}: expected a number >= "
                f"{name}.min_wavelength_m = {shortest!r}"
            )
    per_band = entry.get("components_per_band")
    if per_band is not None:
        per_band = check_count(f"{name}.components_per_band", per_band, low=1)

    tolerance = 1e-9
    bands, left_out = [], []
    for b, ((nominal, level), centre) in enumerate(zip(ISO3095_LIMIT, BAND_CENTRES_M)):
        if shortest is not None and nominal < shortest * (1 - tolerance):
            continue
        if longest is not None and nominal > longest * (1 + tolerance):
            continue
        first, last = band_harmonics(length, centre)
        if nominal > length or first > last:
            left_out.append(nominal)
            continue
        bands.append((b, level, first, last))
    notes = []
    if left_out:
        notes.append(
            f"{name}: ISO 3095 bands {_mm_list(left_out)} do not fit the {length:g} m "
            f"ring (wavelength > L or no ring harmonic in the band) and are left out"
        )
    if not bands:
        raise CaseError(
            f"{name}: no ISO 3095 band between min_wavelength_m and "
            f"max_wavelength_m fits the {length:g} m ring: widen the range or use a "
            f"longer ring"
        )

    harmonics, amplitudes, phases = [], [], []
    for b, level, first, last in bands:
        available = last - first + 1
        count = available if per_band is None else min(per_band, available)
        # evenly over the band, both edges included; distinct because the step is >= 1
        chosen = (
            np.round(np.linspace(first, last, count)).astype(np.int64)
            if count > 1
            else np.array([(first + last) // 2])
        )
        # one generator per (seed, band): limiting the bands does not change the others
        band_phases = np.random.default_rng([seed, b]).uniform(0.0, 2.0 * np.pi, count)
        band_rms = 10.0 ** (level / 20.0) * 1e-6
        harmonics.append(chosen)
        amplitudes.append(np.full(count, band_rms * math.sqrt(2.0 / count)))
        phases.append(band_phases)
    harmonic = np.concatenate(harmonics)
    amplitude = np.concatenate(amplitudes)
    phase = np.concatenate(phases)
    components = [
        Component(length / m, a, p)
        for m, a, p in zip(harmonic.tolist(), amplitude.tolist(), phase.tolist())
    ]
    top = int(harmonic.max())

    def make(n):
        # A sin(theta + phi) = (2/n) Re(X e^{i theta}) with X = -i (n/2) A e^{i phi} (irfft)
        spectrum = np.zeros(n // 2 + 1, dtype=complex)
        spectrum[harmonic] = -0.5j * n * amplitude * np.exp(1j * phase)
        return np.fft.irfft(spectrum, n)

    return _Part(
        need=_fast_even(SAMPLES_PER_WAVELENGTH * top),
        make=make,
        components=components,
        notes=notes,
        max_harmonic=top,
        shortest_m=length / top,
    )


def _mm_list(wavelengths_m) -> str:
    return ", ".join(f"{w * 1e3:g}" for w in wavelengths_m) + " mm"
