"""The measured values of docs/corrugation.md, "Checks": what the corrugation tests check,
measured by the tests' own functions (tests/test_corrugation.py, test_corrugation_passages.py,
test_corrugation_linear.py), so the page quotes what the tests see.

    python docs/corrugation_checks.py    # about a minute
"""

from __future__ import annotations

import sys
import tempfile
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))

#: The steady cases: partial slip (traction creepage 0.002) and full slip (0.05).
CREEPAGES = (2e-3, 5e-2)


def measure() -> dict:
    import test_corrugation
    import test_corrugation_linear as linear
    import test_corrugation_passages as passages

    steady = {f"{c:g}": test_corrugation.steady_wear_measures(c) for c in CREEPAGES}
    order = {s: passages.observed_order(s, n) for s, n in passages.ORDER_STEPS.items()}
    with tempfile.TemporaryDirectory() as tmp:
        loop = passages.loop_growth(Path(tmp))
    small = linear.small_amplitude_measures()
    # the head at its real height: the creepage its longitudinal motion adds, which the linear
    # model leaves out, changes the loop's growth at the pinned-pinned wavelength
    q_real_head, _, _ = linear.time_domain(head_above_axis_m=0.091)
    q_check, _, _ = linear.time_domain()
    return {
        "steady": steady,
        "order": order,
        "order_steps": dict(passages.ORDER_STEPS),
        "loop_db_per_1e6": loop,
        "small_amplitude": small,
        "real_head_over_check_head": float(q_real_head.real[0] / q_check.real[0]),
    }


def _pct(x: float, digits: int = 2) -> str:
    return f"{100 * x:+.{digits}f} %"


def render_blocks(output: dict) -> dict:
    partial, full = output["steady"]["0.002"], output["steady"]["0.05"]
    steady = (
        "- **Steady state.** On a smooth rail at constant traction creepage the work per area "
        "the kernel laid down over one lap equals the closed form built from each step's "
        "contact, `P dt / (2 b)` at the contact point with `P = -V (xi F_x + eta F_y)`: the mean "
        f"over the ring within 1 % (measured {_pct(partial['mean_error'])} in partial slip, "
        f"traction creepage 0.002, `|F| <= {partial['force_ratio_max']:.2f} mu N`, and "
        f"{_pct(full['mean_error'])} in full slip, 0.05), point by point after smoothing over "
        f"50 mm within 1 % (measured {100 * partial['smoothed_max_error']:.1f} %, with a "
        f"sleeper-passage variation of {100 * partial['variation']:.1f} % to follow). In full "
        "slip it also equals `mu N |xi| / (2 b)`, the friction force times the slip velocity "
        "over the time the patch takes to pass, per unit width (measured "
        f"{_pct(full['full_slip_mean_error'])})."
    )
    o, n, loop = output["order"], output["order_steps"], output["loop_db_per_1e6"]
    rk4_one = loop["rk4_1"] / loop["rk4_2"] - 1.0
    euler_low = 1.0 - loop["euler_1"] / loop["rk4_2"]
    passages = (
        "- **Step in the passages** (`tests/test_corrugation_passages.py`). `passage_step` on "
        "`dr/dN = A r` for two coupled ring harmonics (cos and sin amplitudes: one growing at "
        "434 dB per 10^6 passages while its phase turns, one decaying while it turns faster) "
        "against the exact `expm(A N) r0` over 4 x 10^4 passages: the global error falls with "
        f"the step at order {o['rk4']:.2f} for RK4 ({n['rk4']} and {2 * n['rk4']} steps) and "
        f"{o['euler']:.2f} for Euler ({n['euler']} and {2 * n['euler']} steps), asked to be "
        "within 0.1 of 4 and 1; one lap per stage. On the loop (the 3.6 m ring, a 100 nm "
        f"harmonic at 31.6 mm growing at about {loop['rk4_2']:.0f} dB per 10^6 passages), the "
        "band's growth over 10^4 passages with RK4 in one step is within 1 % of RK4 in two "
        f"(measured {100 * abs(rk4_one):.2f} %), Euler in one step is "
        f"{100 * euler_low:.0f} % low."
    )
    s = output["small_amplitude"]
    mm = ", ".join(f"{w:.1f}" for w in s["wavelength_mm"])
    growth = ", ".join(f"{g:.0f}" for g in s["growth_db_per_1e6"])
    real = ", ".join(f"{r:.3f}" for r in s["real_ratio"])
    magnitude = ", ".join(f"{r:.3f}" for r in s["magnitude_ratio"])
    head = output["real_head_over_check_head"]
    small = (
        f"Growth is clearly positive at all three ({mm} mm: {growth} dB per 10^6 passages). "
        f"Time domain over prediction: the real parts (the growth) {real}, within 10 % at 30 "
        "and 25 mm and 15 % at the pinned-pinned 37.5 mm, where the receptance changes "
        "fastest along the bay and the linear model's wheel standing still at each position "
        f"is the poorest; the magnitudes {magnitude}, within 5 %. The linear model leaves out the "
        "creepage the rail head's longitudinal motion adds: with the head at its real 91 mm "
        "above the axis the loop's growth at 37.5 mm is "
        f"{head:.2f} times that with it 20 mm above, so the check puts the head 20 mm above "
        "the axis."
    )
    return {"steady": steady, "passages": passages, "small_amplitude": small}


if __name__ == "__main__":
    from page_numbers import script_main  # docs/, this script's folder

    script_main(__doc__, measure, render_blocks)
