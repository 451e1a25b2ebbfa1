"""The reference values of docs/classical-checks.md, each from its closed form and the `paper`
preset's track: the Winkler bed of the reference track and its beam's deflection and critical
speed, the pinned-pinned frequency, the free-free beam's roots and RK4's stability bounds; and
what railcyc gives for items 1-3, measured by the functions of tests/test_classical.py (the
summary table of docs/validation.md), so the page quotes what the tests see.

    python docs/classical_values.py    # about 15 s
"""

from __future__ import annotations

import math
import sys
from pathlib import Path

from scipy.optimize import brentq


def _rk4_bound(on_imaginary_axis: bool) -> float:
    """The step h lambda where |R(z)| = 1 for RK4's R(z) = 1 + z + z^2/2 + z^3/6 + z^4/24, on the
    imaginary axis (z = i h omega) or the negative real axis (z = -h lambda)."""

    def gain(x: float) -> float:
        z = 1j * x if on_imaginary_axis else -x
        return abs(1 + z + z**2 / 2 + z**3 / 6 + z**4 / 24) - 1.0

    return float(brentq(gain, 2.0, 3.0))


#: Bays [m] of the static check and the rail modes on each (0.15 m bays: 600 modes make the
#: modal truncation negligible against the discreteness).
STATIC_BAYS = ((0.6, 300), (0.3, 300), (0.15, 600))
MOVING_LOAD_FRACTIONS = (0.2, 0.3)


def railcyc_results() -> dict:
    """Items 1-3 as railcyc computes them, by the tests' own set-ups."""
    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
    from test_classical import (
        PINNED_PINNED_WAVELENGTH_M,
        deflection_per_100kn,
        moving_load_deflection,
        pinned_pinned_peaks,
        winkler_w0,
    )

    w0 = winkler_w0(1e5)
    static = [
        {
            "bay_m": bay,
            "modes": modes,
            "mid_bay_over_w0": -deflection_per_100kn(bay, 0.0, modes) / w0,
            "over_sleeper_over_w0": -deflection_per_100kn(bay, bay / 2.0, modes) / w0,
        }
        for bay, modes in STATIC_BAYS
    ]
    moving = []
    for fraction in MOVING_LOAD_FRACTIONS:
        mean, spread = moving_load_deflection(fraction)
        moving.append(
            {
                "speed_fraction": fraction,
                "closed_form": 1.0 / math.sqrt(1.0 - fraction**2),
                "railcyc": mean,
                "peak_to_peak_over_static": spread,
            }
        )
    peaks = pinned_pinned_peaks()
    return {
        "static": static,
        "moving_load": moving,
        "pinned_pinned_wavelength_m": PINNED_PINNED_WAVELENGTH_M,
        "pinned_pinned_peak_to_peak_n": [[v, f] for v, f in peaks.items()],
    }


def measure() -> dict:
    from railcyc.case import resolve_case
    from railcyc.model.modal import pinned_pinned_hz
    from railcyc.model.rail import rail_section_from_case

    case = resolve_case({"preset": "paper"})
    rail = rail_section_from_case(case)
    bay = case["track"]["bay_length_m"]
    pad = case["pad"]["stiffness"][2]
    # the ballast of one sleeper carries two rail seats
    ballast = case["ballast"]["vertical_stiffness_n_per_m"] / 2.0
    per_seat = 1.0 / (1.0 / pad + 1.0 / ballast)
    k = per_seat / bay
    ei = rail.youngs_modulus_pa * rail.second_moment_vertical_m4
    m = rail.mass_per_length_kg_per_m
    beta = (k / (4.0 * ei)) ** 0.25
    # free-free beam: cos(x) cosh(x) = 1, the first three non-zero roots
    roots = [
        float(brentq(lambda x: math.cos(x) * math.cosh(x) - 1.0, a, a + 3.0))
        for a in (4.0, 7.0, 10.5)
    ]
    return {
        "bending_stiffness_n_m2": ei,
        "mass_per_length_kg_per_m": m,
        "pad_n_per_m": pad,
        "ballast_per_seat_n_per_m": ballast,
        "support_per_seat_n_per_m": per_seat,
        "bay_m": bay,
        "foundation_n_per_m2": k,
        "w0_at_100kn_m": 1e5 * beta / (2.0 * k),
        "critical_speed_m_per_s": (4.0 * k * ei / m**2) ** 0.25,
        "pinned_pinned_hz": pinned_pinned_hz(rail, bay),
        "free_free_roots": roots,
        "rk4_oscillation_bound": _rk4_bound(True),
        "rk4_decay_bound": _rk4_bound(False),
        "rk4_oscillation_closed_form": 2.0 * math.sqrt(2.0),
        "railcyc": railcyc_results(),
    }


def render_blocks(output: dict) -> dict:
    o = output
    track = (
        "The reference track below is the `paper` preset ([paper-case.md](paper-case.md)): UIC60 "
        f"rail (`E I = {o['bending_stiffness_n_m2'] / 1e6:.2f} MN m^2`, "
        f"`m = {o['mass_per_length_kg_per_m']:.1f} kg/m`), pads of {o['pad_n_per_m'] / 1e6:.0f} "
        f"MN/m on ballast of {o['ballast_per_seat_n_per_m'] / 1e6:.0f} MN/m per rail seat, "
        f"{o['bay_m']:g} m bays."
    )
    rows = [
        "| item | the reference track's value |",
        "|---|---|",
        f"| 1 | pad and ballast in series, {o['support_per_seat_n_per_m'] / 1e6:.1f} MN/m per "
        f"seat, over {o['bay_m']:g} m: `k = {o['foundation_n_per_m2'] / 1e6:.1f} MN/m^2`; "
        f"`w0 = {o['w0_at_100kn_m'] * 1e3:.3f} mm` at 100 kN |",
        f"| 2 | `v_cr = {o['critical_speed_m_per_s']:.0f} m/s` |",
        f"| 3 | `f_pp = {o['pinned_pinned_hz']:.1f} Hz` on {o['bay_m']:g} m bays |",
        "| 4 | `beta_n L = " + ", ".join(f"{r:.4f}" for r in o["free_free_roots"]) + ", ...` |",
        f"| 6 | `h omega < 2 sqrt(2) = {o['rk4_oscillation_bound']:.3f}`, "
        f"`h lambda < {o['rk4_decay_bound']:.3f}` |",
    ]
    return {"track": track, "values": "\n".join(rows), "summary": render_summary(o)}


#: Items 4-7: what their tests check, measured in the tests themselves (pointers, no numbers).
OTHER_ITEMS = (
    "| 4. free-free beam, rigid body on springs | sleeper FE against the roots beta_n L of "
    "[classical-checks.md](classical-checks.md) item 4 (slender; the tolerance and its reason in "
    "`tests/test_sleeper.py`), bounce sqrt(K/M) |",
    "| 5. Hertz, FASTSIM | [contact.md](contact.md) check values to the digits given; linear "
    "theory at small creepage, mu N at large creepage, odd in each creepage, first-order "
    "convergence in the grid (the tolerances and observed orders in the unit tests of "
    "`rust/src/contact/fastsim.rs`) |",
    "| 6. RK4 | 16-fold error drop per halved step; stable just below the bounds of "
    "[classical-checks.md](classical-checks.md) item 6 and unstable just above them; the energy "
    "of an undamped modal system kept (the unit tests of `rust/src/integrate/rk4.rs`) |",
    "| 7. receptance | [receptance.md](receptance.md) |",
)


def render_summary(o: dict) -> str:
    """docs/validation.md's table of the classical checks: the closed forms and railcyc's values."""
    r = o["railcyc"]
    s = {row["bay_m"]: row for row in r["static"]}
    coarse = s[0.6]
    fine = s[0.15]
    mid = (
        f"{coarse['mid_bay_over_w0']:.3f} w0 (0.6 m bays), {s[0.3]['mid_bay_over_w0']:.4f} "
        f"(0.3 m), {fine['mid_bay_over_w0']:.6f} (0.15 m, {fine['modes']} modes)"
    )
    static = (
        f"| 1. static infinite beam on a Winkler bed: w0 = F beta / 2k = "
        f"{o['w0_at_100kn_m'] * 1e3:.3f} mm at 100 kN for the reference support "
        f"({o['foundation_n_per_m2'] / 1e6:.1f} MN/m^2) | Euler-Bernoulli rail on discrete "
        f"supports with the stiffness per length held: mid-bay {mid}; over a sleeper "
        f"{coarse['over_sleeper_over_w0']:.3f} w0 at 0.6 m |"
    )
    moving = r["moving_load"]
    fractions = " and ".join(f"{m['speed_fraction']:g}" for m in moving)
    closed = ", ".join(f"{m['closed_form']:.3f}" for m in moving)
    got = ", ".join(f"{m['railcyc']:.3f}" for m in moving)
    moving_row = (
        f"| 2. moving constant load, v_cr = (4 k EI / m^2)^(1/4) = "
        f"{o['critical_speed_m_per_s']:.0f} m/s | deflection under the load over its static "
        f"value at {fractions} v_cr: {got} against 1/sqrt(1 - (v/v_cr)^2) = {closed} (massless "
        "foundation, no foundation damping; the test's bar is 1 %) |"
    )
    peaks = r["pinned_pinned_peak_to_peak_n"]
    top = max(peaks, key=lambda p: p[1])[0]
    pp = (
        "| 3. pinned-pinned corrugation | at a fixed "
        f"{r['pinned_pinned_wavelength_m'] * 1e3:.1f} mm wavelength "
        f"the peak-to-peak contact force is largest at {top:g} m/s: "
        + " / ".join(f"{v:g}" for v, _ in peaks)
        + " m/s give "
        + " / ".join(f"{f / 1e3:.1f}" for _, f in peaks)
        + " kN (half-track, 20 bays) |"
    )
    return "\n".join(["| check | result |", "|---|---|", static, moving_row, pp, *OTHER_ITEMS])


if __name__ == "__main__":
    from page_numbers import script_main  # docs/, this script's folder

    script_main(__doc__, measure, render_blocks)
