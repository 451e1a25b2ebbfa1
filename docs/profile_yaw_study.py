"""The numbers and figure of the 5 mrad yaw study in docs/wheel-rail-geometry.md: the default
preset's wheelset with a 5 mrad yaw angle, on S1002 wheels and 60E1 rails at 1:40 and on the
cylindrical wheels without profiles, each run by `railcyc run` from its static start.

    python docs/profile_yaw_study.py    # about 40 s of CPU
"""

from __future__ import annotations

import os
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

import railcyc

HERE = Path(__file__).resolve().parent
YAW_RAD = 0.005
#: Long enough for the static start's steady state: the means of the run's two halves are
#: compared in the output (`drift`), and the page quotes the second half's.
DURATION_S = 0.01
PROFILES = (
    '[vehicle]\nwheel_profile = "S1002"\nyaw_angle_rad = {yaw}\n'
    '[track]\nrail_profile = "60E1"\nrail_inclination = "1:40"\n'
)
CYLINDRICAL = "[vehicle]\nyaw_angle_rad = {yaw}\n"
OUTPUT = '[output]\nvehicle = ["wheelset_lateral"]\n'
CASES = {"profiles": PROFILES, "cylindrical": CYLINDRICAL}


def _run(case: str, work: Path) -> dict:
    path = work / "case.toml"
    path.write_text(CASES[case].format(yaw=YAW_RAD) + OUTPUT)
    out = work / case
    # the railcyc this script imported (the source tree's or an installed one), found from any
    # working directory
    env = dict(os.environ, PYTHONPATH=str(Path(railcyc.__file__).resolve().parent.parent))
    command = [sys.executable, "-m", "railcyc", "run", str(path), "--out", str(out)]
    command += ["--duration", str(DURATION_S), "--no-plot"]
    subprocess.run(command, check=True, env=env, cwd=work, stdout=subprocess.DEVNULL)
    with np.load(out / "series.npz") as data:
        return {key: np.asarray(data[key]) for key in data.files}


def _late_mean(x: np.ndarray) -> list:
    """The mean over the run's second half, per wheel (or of a scalar channel)."""
    return np.mean(x[x.shape[0] // 2 :], axis=0).tolist()


def measure(figures_dir=None) -> dict:
    out: dict = {"yaw_rad": YAW_RAD, "duration_s": DURATION_S, "cases": {}}
    series = {}
    with tempfile.TemporaryDirectory() as tmp:
        for case in CASES:
            s = series[case] = _run(case, Path(tmp))
            profiled = "track_lateral_force_n" in s
            # Without profiles the wheel's Y and Q are its creep lateral and normal forces.
            y = s["track_lateral_force_n"] if profiled else s["lateral_force_n"]
            q = s["track_vertical_force_n"] if profiled else s["normal_force_n"]
            half = y.shape[0] // 2
            row = {
                "wheelset_lateral_m": _late_mean(s["wheelset_lateral_m"]),
                "y_n": _late_mean(y),
                "q_n": _late_mean(q),
                "y_over_q": _late_mean(y / q),
                "creep_longitudinal_n": _late_mean(s["longitudinal_force_n"]),
                "creep_lateral_n": _late_mean(s["lateral_force_n"]),
                "drift_y_n": (np.mean(y[half:], 0) - np.mean(y[:half], 0)).tolist(),
            }
            if profiled:
                second = s["second_normal_force_n"]
                row |= {
                    "contact_angle_rad": _late_mean(s["contact_angle_rad"]),
                    "contact_on_rail_m": _late_mean(s["contact_on_rail_m"]),
                    "contact_on_wheel_m": _late_mean(s["contact_on_wheel_m"]),
                    "normal_force_n": _late_mean(s["normal_force_n"]),
                    "second_normal_force_n": _late_mean(second),
                    "second_contact_on_rail_m": _late_mean(s["second_contact_on_rail_m"]),
                    "second_contact_angle_rad": _late_mean(s["second_contact_angle_rad"]),
                    # Two-point wherever the second patch carries load all the run.
                    "two_point": np.all(second > 0, axis=0).tolist(),
                }
            out["cases"][case] = row
    if figures_dir is not None:
        _figure(Path(figures_dir), series)
    return out


def _figure(figures_dir: Path, series: dict) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7, 4))
    for case, style in (("profiles", "-"), ("cylindrical", "--")):
        s = series[case]
        y = s.get("track_lateral_force_n", s["lateral_force_n"])
        for wheel, colour in ((0, "C0"), (1, "C1")):
            label = f"{('left', 'right')[wheel]} wheel, " + (
                "S1002 on 60E1 1:40" if case == "profiles" else "no profiles"
            )
            ax.plot(s["time_s"] * 1e3, y[:, wheel] * 1e-3, style, color=colour, label=label)
    ax.set_xlabel("time (ms)")
    ax.set_ylabel("lateral force on the wheel Y (kN)")
    ax.set_title(f"{YAW_RAD * 1e3:g} mrad yaw, default preset")
    ax.set_ylim(0, None)
    ax.legend(fontsize=8, loc="center right")
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(figures_dir / "profile_yaw_lateral_force.png", dpi=120)
    plt.close(fig)


def render_blocks(output: dict) -> dict:
    p, c = output["cases"]["profiles"], output["cases"]["cylindrical"]

    def kn(values) -> str:
        return " / ".join(f"{v * 1e-3:.1f}" for v in values)

    def mm(values) -> str:
        return " / ".join(f"{v * 1e3:.1f}" for v in values)

    second = [
        f"{n * 1e-3:.1f} kN at {r * 1e3:.1f} mm, {a:.3f} rad" if two else "none"
        for n, r, a, two in zip(
            p["second_normal_force_n"],
            p["second_contact_on_rail_m"],
            p["second_contact_angle_rad"],
            p["two_point"],
            strict=True,
        )
    ]
    rows = [
        "| left / right wheel | S1002 on 60E1 at 1:40 | no profiles |",
        "|---|---|---|",
        f"| wheelset lateral shift (mm) | {p['wheelset_lateral_m'] * 1e3:.2f} | "
        f"{c['wheelset_lateral_m'] * 1e3:.2f} |",
        f"| Y (kN) | {kn(p['y_n'])} | {kn(c['y_n'])} |",
        f"| Q (kN) | {kn(p['q_n'])} | {kn(c['q_n'])} |",
        "| Y / Q | "
        + " / ".join(f"{v:.3f}" for v in p["y_over_q"])
        + " | "
        + " / ".join(f"{v:.3f}" for v in c["y_over_q"])
        + " |",
        "| contact angle, first patch (rad) | "
        + " / ".join(f"{v:.3f}" for v in p["contact_angle_rad"])
        + " | 0 |",
        f"| first patch on the rail (mm from its centre line) | {mm(p['contact_on_rail_m'])} | - |",
        f"| first patch on the wheel (mm from its taping line) | {mm(p['contact_on_wheel_m'])} "
        "| - |",
        f"| first patch's normal force (kN) | {kn(p['normal_force_n'])} | {kn(c['q_n'])} |",
        f"| second patch: N, on the rail, angle | {' / '.join(second)} | - |",
        f"| creep force, longitudinal (kN, first patch) | {kn(p['creep_longitudinal_n'])} | "
        f"{kn(c['creep_longitudinal_n'])} |",
        f"| creep force, lateral (kN, first patch) | {kn(p['creep_lateral_n'])} | "
        f"{kn(c['creep_lateral_n'])} |",
    ]
    drift = max(abs(v) for case in (p, c) for v in case["drift_y_n"])
    findings = (
        f"With a {output['yaw_rad'] * 1e3:g} mrad yaw the wheelset stands "
        f"{p['wheelset_lateral_m'] * 1e3:.2f} mm to the left on S1002/60E1 at 1:40 and "
        f"{c['wheelset_lateral_m'] * 1e3:.2f} mm on the cylindrical wheels. On the profiles the "
        f"left wheel's Y/Q is {p['y_over_q'][0]:.3f} and the right's {p['y_over_q'][1]:.3f} "
        f"({c['y_over_q'][0]:.3f} and {c['y_over_q'][1]:.3f} without profiles)"
        + ("; the left wheel stands in two-point contact" if p["two_point"][0] else "")
        + f". Means over the second half of {output['duration_s']:g} s from the static start; "
        f"Y's mean moves by at most {drift * 1e-3:.2f} kN between the run's two halves."
    )
    return {"table": "\n".join(rows), "findings": findings}


if __name__ == "__main__":
    from page_numbers import figures_main  # docs/, this script's folder

    figures_main(__doc__, measure, render_blocks, HERE)
