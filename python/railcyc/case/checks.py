"""The checks of a resolved case beyond one key's declaration: keys that depend on each other
(the corrugation's wavelengths and grid), keys the chosen model does not use (a warning), and
data no real track has (densities, radii of gyration; a warning above the critical speed).
"""

from __future__ import annotations

import math
import warnings

from ..errors import CaseError, check_finite_number
from .presets import PAPER_PRESET, STANDARD_CHANGES, USED_KEYS
from .schema import check_key, choices

__all__ = [
    "BUILT_IN_PROFILE_NAMES",
    "PROFILE_KEYS",
    "PROFILE_FILE_KEYS",
    "refuse_profile_keys",
    "CORRUGATION_SCHEMES",
    "ImplausibleCaseWarning",
    "NODES_PER_WAVELENGTH",
    "UnusedKeyWarning",
    "check_corrugation_table",
    "check_settlement_table",
    "check_plausible",
    "check_speed_list",
    "track_critical_speed_m_per_s",
]


#: The keys of the wheels' and rails' transverse profiles and their placing: ``railcyc
#: geometry`` and ``railcyc run`` (and sweeps of runs) read them; the other commands refuse
#: them (``refuse_profile_keys``).
PROFILE_KEYS = (
    ("vehicle", "wheel_profile"),
    ("vehicle", "flange_back_distance_m"),
    ("track", "rail_profile"),
    ("track", "rail_inclination"),
    ("track", "gauge_m"),
)
#: Of those, the keys that name a built-in profile or a file.
PROFILE_FILE_KEYS = (("vehicle", "wheel_profile"), ("track", "rail_profile"))
#: The names of the built-in profiles (every other value is a file's path).
BUILT_IN_PROFILE_NAMES = ("S1002", "60E1")


def refuse_profile_keys(case: dict, what: str = "this command") -> None:
    """Refuse a case that sets a transverse-profile key for a command that does not use the
    profiles (docs/wheel-rail-geometry.md, "What is open"): a key silently ignored would give
    results that look as if it did."""
    for table, key in PROFILE_KEYS:
        value = case.get(table, {}).get(key)
        if value is not None:
            raise CaseError(
                f"{table}.{key} = {value!r}: {what} does not use the wheel and rail profiles "
                "yet; only `railcyc run` (and its sweeps) and `railcyc geometry` do: leave the "
                "key out of this case (docs/wheel-rail-geometry.md)"
            )


class UnusedKeyWarning(UserWarning):
    """A key the user gave that the chosen model does not use."""


def _warn_unused(case: dict, user: dict) -> None:
    for table in ("vehicle", "sleeper"):
        used = USED_KEYS[(table, case[table]["model"])]
        for key, value in user.get(table, {}).items():
            # a resolved case.toml holds every key at its preset value: only changes count
            if key not in used and value != PAPER_PRESET[table].get(key):
                warnings.warn(
                    f"{table}.{key} is not used by {table}.model = {case[table]['model']!r}",
                    UnusedKeyWarning,
                    stacklevel=3,
                )
    if case["sleeper"]["model"] == "rigid":
        for key in ("distribution", "zones_m"):
            if user.get("ballast", {}).get(key, "a") != "a":
                warnings.warn(
                    f"ballast.{key} is not used by rigid sleepers (their ballast acts "
                    "at the rail seats)",
                    UnusedKeyWarning,
                    stacklevel=3,
                )
    if case["contact"]["tangential"] == "none":
        for key in ("friction_coefficient", "fastsim_grid", "traction_bound"):
            if (
                user.get("contact", {}).get(key, PAPER_PRESET["contact"][key])
                != PAPER_PRESET["contact"][key]
            ):
                warnings.warn(
                    f"contact.{key} is not used with contact.tangential = 'none'",
                    UnusedKeyWarning,
                    stacklevel=3,
                )
        # (a resolved standard case holds the preset's band: only a change counts)
        band = user.get("contact", {}).get("creep_max_frequency_hz")
        preset_band = STANDARD_CHANGES["contact"]["creep_max_frequency_hz"]
        if band is not None and not (case["preset"] == "standard" and band == preset_band):
            warnings.warn(
                "contact.creep_max_frequency_hz is not used with contact.tangential = 'none'",
                UnusedKeyWarning,
                stacklevel=3,
            )


#: The wear grid must resolve the shortest band's wavelength by this many nodes at least.
NODES_PER_WAVELENGTH = 8
#: ``corrugation.scheme``: the Runge-Kutta schemes of the loop in the passages (their tableaux
#: are ``corrugation.SCHEMES``), as the schema declares them.
CORRUGATION_SCHEMES = choices("corrugation", "scheme")


def check_corrugation_table(c: dict) -> None:
    """The ``[corrugation]`` keys on their own (docs/case-format.md); ``railcyc corrugation``
    checks the rest of the case against them (``corrugation.corrugation_settings``)."""
    for key, value in c.items():
        check_key("corrugation", key, value)  # each key against its declaration
    shortest, longest = c["min_wavelength_m"], c["max_wavelength_m"]
    if longest < shortest:
        raise CaseError(
            f"corrugation.max_wavelength_m = {longest!r}: expected a number >= "
            f"corrugation.min_wavelength_m = {shortest!r}"
        )
    if c["grid_spacing_m"] > shortest / NODES_PER_WAVELENGTH:
        raise CaseError(
            f"corrugation.grid_spacing_m = {c['grid_spacing_m']!r}: expected <= "
            f"corrugation.min_wavelength_m / {NODES_PER_WAVELENGTH} = "
            f"{shortest / NODES_PER_WAVELENGTH:g} m (the grid must resolve the shortest band)"
        )
    check_speed_list("corrugation.speeds_m_per_s", c["speeds_m_per_s"])


def check_settlement_table(c: dict) -> None:
    """The ``[settlement]`` keys on their own (docs/case-format.md); ``railcyc settlement``
    checks the case against them (``settlement.settlement_settings``)."""
    for key, value in c.items():
        if key != "support":  # its entries are checked against the track by the command
            check_key("settlement", key, value)


def check_speed_list(name: str, speeds: list) -> None:
    """Speeds in m/s, each > 0, all different."""
    for i, v in enumerate(speeds):
        check_finite_number(f"{name}[{i}]", v, low=0.0, low_inclusive=False)
    if len(set(speeds)) != len(speeds):
        raise CaseError(f"{name} = {speeds!r}: expected different speeds")


class ImplausibleCaseWarning(UserWarning):
    """A case that runs, but probably not as meant (above the critical speed, for example)."""


def track_critical_speed_m_per_s(case: dict) -> float:
    """The critical speed of the rail as a beam on an elastic foundation,
    ``v_cr = (4 k E I / m^2)^(1/4)`` (Fryba, Vibration of solids and structures under moving
    loads, 1999, ch. 4), with the vertical pad and ballast in series as the foundation ``k``
    (per rail and per metre) and the rail with its share of the sleepers as the mass ``m``:
    the lower of the beam's two classical estimates, so a warning above it is a warning in
    time."""
    track, rail = case["track"], case["rail"]
    bay = track["bay_length_m"]
    if len(case["pad"]["stiffness"]) != 6:
        return math.inf  # not a pad: its own check (6 values) names what is wrong
    k_pad = case["pad"]["stiffness"][2]
    k_ballast = case["ballast"]["vertical_stiffness_n_per_m"] / 2.0  # per rail seat
    mass = rail["mass_per_length_kg_per_m"] + case["sleeper"]["mass_kg"] / 2.0 / bay
    ei = rail["youngs_modulus_pa"] * rail["second_moment_vertical_m4"]
    if min(k_pad, k_ballast, bay, mass, ei) <= 0:
        return math.inf  # not a track: the key's own check names what is wrong
    k = 1.0 / (1.0 / k_pad + 1.0 / k_ballast) / bay
    return (4.0 * k * ei / mass**2) ** 0.25


#: Densities a rail or sleeper material can have (kg/m^3): from timber to steel with margin.
DENSITY_RANGE_KG_PER_M3 = (300.0, 20000.0)
#: Radii of gyration of a rail section that a rail can have (m): UIC60 has 63 mm vertically.
RAIL_RADIUS_OF_GYRATION_RANGE_M = (0.005, 0.5)


def check_plausible(case: dict) -> None:
    """Refuse rail and sleeper data that no real track has (the density implied by mass over
    volume, the rail's radii of gyration), naming the keys; warn above the critical speed."""
    rail = case["rail"]
    low, high = DENSITY_RANGE_KG_PER_M3
    mass, area = rail["mass_per_length_kg_per_m"], rail["area_m2"]
    if mass > 0 and area > 0:
        density = mass / area
        if not low <= density <= high:
            raise CaseError(
                f"rail.area_m2 = {area:g} with rail.mass_per_length_kg_per_m = {mass:g} "
                f"implies a density of {density:.3g} kg/m^3: expected {low:g} to {high:g} "
                "(steel is 7850; is the area in m^2? UIC60 has 76.7e-4 m^2)"
            )
        r_low, r_high = RAIL_RADIUS_OF_GYRATION_RANGE_M
        for key in ("second_moment_vertical_m4", "second_moment_lateral_m4"):
            inertia = rail[key]
            if inertia > 0:
                radius = math.sqrt(inertia / area)
                if not r_low <= radius <= r_high:
                    raise CaseError(
                        f"rail.{key} = {inertia:g} with rail.area_m2 = {area:g} gives a radius "
                        f"of gyration of {radius:.3g} m: expected {r_low:g} to {r_high:g} m "
                        "(UIC60: 0.063 m vertical)"
                    )
    sleeper = case["sleeper"]
    if sleeper["model"] == "flexible":
        volume = sleeper["area_m2"] * sleeper["length_m"]
        if sleeper["mass_kg"] > 0 and volume > 0:
            density = sleeper["mass_kg"] / volume
            if not low <= density <= high:
                raise CaseError(
                    f"sleeper.mass_kg = {sleeper['mass_kg']:g} over sleeper.area_m2 = "
                    f"{sleeper['area_m2']:g} x sleeper.length_m = {sleeper['length_m']:g} "
                    f"implies a density of {density:.3g} kg/m^3: expected {low:g} to {high:g} "
                    "(concrete is about 2500)"
                )
    speed = case["run"]["speed_m_per_s"]
    critical = track_critical_speed_m_per_s(case)
    if speed > critical:
        warnings.warn(
            f"run.speed_m_per_s = {speed:g} is above the track's critical speed, about "
            f"{critical:.0f} m/s (rail on its pads and ballast): the response is not that of a "
            "train on a track, and the wheel may leave the rail",
            ImplausibleCaseWarning,
            stacklevel=3,
        )
