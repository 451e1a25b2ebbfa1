"""Ballast settlement (docs/settlement.md): the kernel's gaps set between laps, the laws'
closed forms on a uniform track, the zero-load rate, the redistribution around a void against
the linear track's static solution, convergence in the passages, bad keys and resume.

Every case is the half-track (one rail, rigid sleepers, one vertical support each) on a short
ring with the rail modes below 2.5 kHz, or the two-rail track with flexible sleepers on springs
for the zone pattern, so that a lap is a few thousand steps.
"""

import json
import math
from dataclasses import replace

import numpy as np
import pytest

import railcyc.studies.settlement as settlement_module
from railcyc.case import resolve_case
from railcyc.errors import CaseError
from railcyc.model.modal import W_Z
from railcyc.run.simulate import Simulation
from railcyc.studies.receptance import assemble_linear_track
from railcyc.studies.settlement import run_settlement, settlement_settings

BAYS = 10


def half_track(**tables) -> dict:
    user = {
        "preset": "paper",
        "track": {"rails": 1, "bays": BAYS},
        "rail": {"max_frequency_hz": 2500.0},
        "run": {"record_every": 5, "start": "quasi_static"},
        "settlement": {"iterations": 1, "passages_per_iteration": 1e4, "restage_laps": 1},
    }
    for table, values in tables.items():
        if isinstance(values, dict):
            user.setdefault(table, {}).update(values)
        else:
            user[table] = values
    return resolve_case(user)


def discrete_varandas(force_n, cycles, alpha=0.6, beta=0.82, gamma=0.01, f0=5e4, n0=10**6):
    """Varandas' law as its source writes it, cycle by cycle, under a load that never changes:
    gamma (F / F0)^(alpha + 1) sum_{n<=N} n^-beta / sum_{n<=N0} n^-beta."""
    n = np.arange(1, n0 + 1, dtype=float)
    partial = np.sum(n[: int(cycles)] ** -beta)
    return gamma * (force_n / f0) ** (alpha + 1) * partial / np.sum(n**-beta)


def test_gaps_set_between_laps_act_as_gaps_built_in():
    """A run whose support gaps are set after the start continues as a run built with those
    gaps from the same state (the same kernel, so the same bits)."""
    case = half_track(ballast={"gap": [{"sleeper": 3, "gap_m": 2e-4}]})
    plain = Simulation(half_track(), record_supports=True)
    gapped = Simulation(case, checkpoint=plain.checkpoint(), record_supports=True)
    gaps = [np.array(s.supports.gap_m) for s in plain.model.sleepers]
    gaps[3][:] = 2e-4
    plain.set_support_gaps(gaps)
    a, b = plain.run_steps(400), gapped.run_steps(400)
    assert np.array_equal(a["support_force_n"], b["support_force_n"])
    assert np.array_equal(plain.core.state, gapped.core.state)
    # the gap opened the support: it carries nothing while the static deflection is less
    assert np.all(a["support_force_n"][:, 3] == 0.0)
    with pytest.raises(CaseError, match="gaps_m: 2 arrays given, expected one per sleeper"):
        plain.set_support_gaps(gaps[:2])
    gaps[0] = np.array([-1e-3])
    with pytest.raises(CaseError, match="gap_m = -0.001"):
        plain.set_support_gaps(gaps)


def test_uniform_rigid_track_settles_evenly_by_the_closed_form(tmp_path):
    case = half_track(settlement={"iterations": 2})
    summary = run_settlement(case, tmp_path / "out", progress=False, plot=False)
    data = np.load(tmp_path / "out" / "settlement.npz")
    s = data["settlement_m"]
    force = data["force_per_axle_n"][0, :, 0]
    # a uniform ring: every sleeper's load and settlement alike, up to what is left of the
    # start's transient after a lap and where the records fall along each bay (measured
    # 6e-5 of the load from the static start)
    assert np.ptp(force) <= 2e-4 * force.mean()
    assert np.ptp(s[-1]) <= 4e-4 * s[-1].mean()
    # so the gaps stay far below the ballast's deflection (0.85 mm): a micrometre at most,
    # which moves a load by 50 MN/m x 1 um = 50 N, 1.2e-3 of it
    assert np.max(data["gap_m"]) <= 1e-3 * s[-1].mean()
    assert np.ptp(data["force_per_axle_n"][:, :, 0]) <= 2e-3 * force.mean()
    # one wheel: one cycle per passage; the rate form's midpoint integral of the source's sum
    # is within 0.3 % of it at 10^4 cycles (the first cycle's 7 % shared over ~25 terms)
    for k, passages in enumerate(data["passages"][1:], start=1):
        expected = discrete_varandas(force.mean(), passages)
        assert s[k].mean() == pytest.approx(expected, rel=0.01)
    assert summary["hanging_sleepers"] == 0
    assert summary["largest_gap_m"] <= 1e-3 * s[-1].mean()
    rows = (tmp_path / "out" / "settlement.csv").read_text().splitlines()
    assert rows[0] == "iteration,passages,sleeper,support,settlement_m,gap_m,peak_force_n"
    assert len(rows) == 1 + 3 * BAYS


def test_a_car_is_one_load_cycle_per_axle(tmp_path):
    """A car on the half-track's uniform ring (42 bays: the shortest that holds its 21.5 m of
    wheelsets): its four axles are four load cycles per passage, and the settlement is
    Varandas' law summed cycle by cycle over them.  The axles' peaks differ a little (the
    car's pitch), so the sum is taken band by band: between two axles' peaks the cycles that
    reach a force are the m axles above it, m per passage, the j-th of them weighted j^-beta."""
    passages = 5e3
    case = half_track(
        track={"rails": 1, "bays": 42},
        vehicle={"model": "car"},
        run={"speed_m_per_s": 40.0, "record_every": 5, "start": "quasi_static"},
        # the loads do not change on a uniform ring: one Euler step is the law's exact flow
        settlement={"passages_per_iteration": passages, "scheme": "euler", "restage_laps": 0},
    )
    run_settlement(case, tmp_path / "out", progress=False, plot=False)
    data = np.load(tmp_path / "out" / "settlement.npz")
    force = data["force_per_axle_n"][0]  # (supports, axles)
    assert force.shape == (42, 4)
    history = np.load(tmp_path / "out" / "iterations" / "iteration_0001.npz")["law_cycles"]
    # below every axle's peak all four axles count: four cycles per passage, exactly
    assert np.all(history[:, 0] == 4 * passages)
    alpha, beta, gamma, f0, n0 = 0.6, 0.82, 0.01, 5e4, 10**6
    n = np.arange(1, 4 * int(passages) + 1, dtype=float) ** -beta
    reference = np.sum(np.arange(1, n0 + 1, dtype=float) ** -beta)
    normaliser = f0 ** (alpha + 1) / (alpha + 1) * reference
    for i in range(42):
        peaks = np.sort(force[i])
        bounds = np.concatenate([[0.0], peaks])
        expected = 0.0
        for k in range(4):  # the band up to the k-th smallest peak: 4 - k axles reach it
            band = (bounds[k + 1] ** (alpha + 1) - bounds[k] ** (alpha + 1)) / (alpha + 1)
            expected += band * np.sum(n[: (4 - k) * int(passages)])
        expected *= gamma / normaliser
        # 1 %: the rate form's midpoint integral of the sum (0.3 % at 2 x 10^4 cycles) and
        # its force levels (0.5 % of the range: a band narrower than a level takes its lower
        # level's count)
        assert data["settlement_m"][1, i] == pytest.approx(expected, rel=0.01)


def test_guerin_law_on_a_uniform_track_is_linear_in_the_passages(tmp_path):
    case = half_track(settlement={"law": "guerin", "iterations": 1, "passages_per_iteration": 2e4})
    run_settlement(case, tmp_path / "out", progress=False, plot=False)
    data = np.load(tmp_path / "out" / "settlement.npz")
    y = data["deflection_per_axle_m"][0, :, 0]
    # the elastic compression under the wheel is the load over the ballast spring (the half
    # track's half ballast, 50 MN/m), up to its damper's share at the peak
    k = 0.5e8
    assert y.mean() == pytest.approx(data["force_per_axle_n"][0, :, 0].mean() / k, rel=0.02)
    expected = 5e-8 * (y / 1e-3) * 2e4
    # the loads of the RK4 stages differ from the first lap's by what is left of the start's
    # transient (2e-5, measured)
    assert data["settlement_m"][1] == pytest.approx(expected, rel=2e-4)


def test_flexible_sleeper_springs_settle_in_their_symmetric_pattern(tmp_path):
    """Two rails, flexible sleepers on springs (zone type a), a wheelset: each spring settles by
    its own load, left as right; a small gamma keeps the gaps far below the deflections so the
    loads stay what they were (the closed form holds)."""
    case = resolve_case(
        {
            "track": {"bays": 6},
            # without R, whose reach (3 bays either side of a load) is half this short ring
            "rail": {
                "modes_vertical": 24,
                "modes_lateral": 8,
                "modes_torsion": 8,
                "residual_flexibility": False,
            },
            "sleeper": {"model": "flexible", "bed": "springs", "modes": 6},
            "contact": {"tangential": "none"},
            "run": {"time_step_s": 1.8e-5, "time_step_auto": True},  # 24 modes reach 6.4 kHz
            # the loads do not change: one Euler step is the law's exact flow, no settling laps
            "settlement": {
                "iterations": 1,
                "passages_per_iteration": 1e4,
                "varandas_gamma_m": 1e-6,
                "scheme": "euler",
                "restage_laps": 0,
            },
        }
    )
    run_settlement(case, tmp_path / "out", progress=False, plot=False)
    data = np.load(tmp_path / "out" / "settlement.npz")
    s = data["settlement_m"][1]
    support = data["support"]
    sleeper = data["sleeper"]
    n_springs = int(support.max()) + 1
    assert n_springs == 13  # the 13 nodes of 12 elements, all in zone a
    force = data["force_per_axle_n"][0].max(axis=1)  # the wheelset: one axle
    # the share of each spring's stiffness: the end nodes carry half an element each
    share = np.where((support == 0) | (support == n_springs - 1), 0.5, 1.0) / 12.0
    # the law sees the force of one rail seat (half the sleeper) at the spring's pressure
    expected = np.array(
        [discrete_varandas(f / (2 * sh), 1e4, gamma=1e-6) for f, sh in zip(force, share)]
    )
    # 1 %: the midpoint integral (0.3 %) and the loads' change as the gaps open (1e-6 m of
    # settlement against a ballast deflection of about 1e-4 m)
    assert s == pytest.approx(expected, rel=0.01)
    for j in range(6):
        mine = s[sleeper == j]
        # symmetric about the sleeper centre (rails and wheels alike): round-off only
        assert mine == pytest.approx(mine[::-1], rel=1e-6)
    # the springs under the rail seats carry and settle most; the centre and the ends less
    per = s[sleeper == 0]
    seat = int(np.argmax(per[: n_springs // 2 + 1]))
    assert 2 <= seat <= 4  # the seat at 0.75 m from the centre, 1.3 m half: node 2.5 of 6


def _void_case(speed, **settle):
    return half_track(
        run={"speed_m_per_s": speed, "record_every": 5, "start": "quasi_static"},
        ballast={"gap": [{"sleeper": 4, "gap_m": 5e-3}]},
        settlement={"settle_laps": 0, **settle},
    )


def _static_support_forces(case, wheel_x_m, load_n):
    """The static ballast forces of the linear track (Python, no kernel): the voided sleeper's
    ballast left out, the wheel load on the rail head at each position plus the weight of rail
    and sleepers; (positions, sleepers)."""
    from railcyc.model.assembly import build_model

    model = build_model(case)
    sleepers = []
    for sub in model.sleepers:
        open_ = sub.supports.gap_m > 0.0
        stiffness = np.where(open_, 0.0, sub.supports.stiffness_n_per_m)
        sleepers.append(sub.with_supports(replace(sub.supports, stiffness_n_per_m=stiffness)))
    model.sleepers = sleepers
    linear = assemble_linear_track(model)
    k = linear["stiffness"]
    n_r = linear["n_rail_modes"]
    g = model.gravity_m_per_s2
    gravity = np.concatenate(
        [model.rail_gravity_force()] + [np.asarray(s.gravity_force) for s in sleepers]
    )
    phi, _ = model.basis.shapes(np.asarray(wheel_x_m))
    out = []
    for row in phi[:, :, W_Z]:
        f = g * gravity.copy()
        f[:n_r] -= load_n * row
        d = np.linalg.solve(k, f)
        forces, offset = [], n_r
        for s in sleepers:
            q = d[offset : offset + s.n_q]
            forces.append(
                float(np.sum(s.supports.stiffness_n_per_m * (s.supports.compression_shapes @ q)))
            )
            offset += s.n_q
        out.append(forces)
    return np.array(out)


def test_a_void_loads_its_neighbours_as_the_static_track_predicts(tmp_path):
    """A sleeper 5 mm above its ballast (it never touches): at 2 m/s the neighbours' peak
    ballast forces are those of the static linear track without that sleeper's ballast, with
    the wheel over each of them; they settle faster than the sleepers far away, and the hanging
    sleeper settles at the law's zero-load rate, zero."""
    # one measuring lap at the start and one at the end: Euler, no settling laps (the run
    # starts on the quasi-static trajectory)
    case = _void_case(2.0, iterations=1, passages_per_iteration=1e3, scheme="euler", restage_laps=0)
    run_settlement(case, tmp_path / "out", progress=False, plot=False)
    data = np.load(tmp_path / "out" / "settlement.npz")
    peak = data["force_per_axle_n"][0, :, 0]
    sim = Simulation(case)
    load = float(sim.static_contact.normal_force_n[0])
    bay = case["track"]["bay_length_m"]
    for j in (3, 5):
        x = (j + 0.5) * bay + np.linspace(-0.3, 0.3, 31)  # the peak lies within the bay
        static = _static_support_forces(case, x, load)[:, j].max()
        # 5 %: the quasi-static limit's bar; the modal truncation of the rail (2.5 kHz) and the
        # inertia at 2 m/s are the differences left
        assert peak[j] == pytest.approx(static, rel=0.05)
    far = _static_support_forces(case, 0.5 * bay + np.linspace(-0.3, 0.3, 31), load)[:, 0].max()
    assert peak[0] == pytest.approx(far, rel=0.05)
    assert peak[4] == 0.0
    s = data["settlement_m"][1]
    assert s[4] == 0.0  # no load: the law's zero-load rate
    assert s[3] > s[1] and s[5] > s[7]
    # at the start only the void hangs (5 mm above a dead-load compression of 36 um); after the
    # step the neighbours have settled below the rest of the ring by more than that and hang too
    assert data["hanging_sleepers"][0] == 1
    assert data["hanging_sleepers"][1] >= 3


def _converge(tmp_path, name, iterations, scheme):
    """A 0.3 mm void on fresh ballast that its neighbours settle onto within 2 x 10^4
    passages, in ``iterations`` steps: the differential settlement at the end."""
    case = half_track(
        ballast={"gap": [{"sleeper": 4, "gap_m": 3e-4}]},
        settlement={
            "iterations": iterations,
            "passages_per_iteration": 2e4 / iterations,
            "scheme": scheme,
            "varandas_gamma_m": 2e-3,
        },
    )
    run_settlement(case, tmp_path / name, progress=False, plot=False)
    data = np.load(tmp_path / name / "settlement.npz")
    s = data["settlement_m"][-1]
    return s - s.min(), data["gap_m"][-1][4]


def test_settlement_converges_in_the_passages(tmp_path):
    """RK4 in one step against RK4 in two; Euler in one step is far further off."""
    one, gap = _converge(tmp_path, "rk4_1", 1, "rk4")
    two, _ = _converge(tmp_path, "rk4_2", 2, "rk4")
    euler, _ = _converge(tmp_path, "euler_1", 1, "euler")
    assert gap < 0.9 * 3e-4  # the loads changed over the step: the void closed in part
    scale = np.max(two)
    # 5 %: measured 4.6 % (against four steps: 7.5 % in one, 3.1 % in two, so about first
    # order: the void's support closes within the step and the loads change where it does)
    assert np.max(np.abs(one - two)) <= 0.05 * scale
    # Euler in one step: measured 69 % off four RK4 steps
    assert np.max(np.abs(euler - two)) > 5 * np.max(np.abs(one - two))


@pytest.mark.slow
def test_settlement_converges_as_the_step_shrinks(tmp_path):
    """RK4 in one, two and four steps: the error against four halves with each halving at
    least (measured 7.5 % and 3.1 % of the largest differential settlement)."""
    runs = {n: _converge(tmp_path, f"rk4_{n}", n, "rk4")[0] for n in (1, 2, 4)}
    error = {n: np.max(np.abs(runs[n] - runs[4])) / np.max(runs[4]) for n in (1, 2)}
    assert error[2] < 0.6 * error[1]
    assert error[2] < 0.05


@pytest.mark.parametrize(
    "tables, message",
    [
        ({"settlement": {"varandas_gamma_m": -1.0}}, r"settlement.varandas_gamma_m = -1.0"),
        ({"settlement": {"passages_per_iteration": 0.0}}, r"settlement.passages_per_iteration"),
        ({"settlement": {"law": "sato"}}, r"settlement.law = 'sato'.*'varandas', 'guerin'"),
        ({"settlement": {"iterations": 0}}, r"settlement.iterations = 0"),
        ({"settlement": {"guerin_exponent": -2.0}}, r"settlement.guerin_exponent = -2.0"),
    ],
)
def test_bad_keys_are_refused_before_any_work(tables, message, monkeypatch, tmp_path):
    monkeypatch.setattr(settlement_module, "Simulation", _no_work)
    with pytest.raises(CaseError, match=message):
        run_settlement(half_track(**tables), tmp_path / "out", progress=False)
    assert not (tmp_path / "out").exists()


def _no_work(*args, **kwargs):
    raise AssertionError("a Simulation was built before the keys were checked")


def test_a_case_without_ballast_supports_is_refused(monkeypatch, tmp_path):
    monkeypatch.setattr(settlement_module, "Simulation", _no_work)
    case = resolve_case({"sleeper": {"model": "flexible"}})  # the Winkler bed
    with pytest.raises(CaseError, match=r"no ballast supports.*Winkler bed.*'springs'"):
        run_settlement(case, tmp_path / "out", progress=False)
    bad = half_track(settlement={"support": [{"sleeper": 99, "factor": 2.0}]})
    with pytest.raises(CaseError, match=r"settlement.support\[0\].sleeper = 99"):
        settlement_settings(bad)
    bad = half_track(settlement={"support": [{"sleeper": 1, "factor": -2.0}]})
    with pytest.raises(CaseError, match=r"settlement.support\[0\].factor = -2.0"):
        settlement_settings(bad)
    with pytest.raises(CaseError, match=r"unknown key settlement.support\[0\].weight"):
        half_track(settlement={"support": [{"sleeper": 1, "weight": 2.0}]})


def test_a_weak_support_settles_by_its_factor(tmp_path):
    """Guerin's law has no history: a support with twice the coefficient settles twice as far
    in the first step (its load is the load of the uniform track, measured before it)."""
    case = half_track(
        settlement={
            "law": "guerin",
            "scheme": "euler",
            "support": [{"sleeper": 2, "factor": 2.0}],
        }
    )
    run_settlement(case, tmp_path / "out", progress=False, plot=False)
    s = np.load(tmp_path / "out" / "settlement.npz")["settlement_m"][1]
    # the loads of the two sleepers differ by the uniform track's spread (2e-4, see above)
    assert s[2] == pytest.approx(2.0 * s[3], rel=2e-4)


def interrupt_and_resume(case, tmp_path, monkeypatch, whole: dict, at_lap: int) -> None:
    """Run ``case`` into ``tmp_path / "broken"``, interrupted at its ``at_lap``-th measuring lap
    (within iteration 2), then again on the same folder: the outputs equal the uninterrupted
    run's (``whole``, in ``tmp_path / "whole"``) to the last bit."""
    calls = {"n": 0}
    measure = settlement_module.measure_lap

    def interrupted(*args, **kwargs):
        calls["n"] += 1
        if calls["n"] == at_lap:
            raise KeyboardInterrupt
        return measure(*args, **kwargs)

    monkeypatch.setattr(settlement_module, "measure_lap", interrupted)
    with pytest.raises(KeyboardInterrupt):
        run_settlement(case, tmp_path / "broken", progress=False, plot=False)
    assert len(list((tmp_path / "broken" / "iterations").glob("*.npz"))) == 2
    monkeypatch.setattr(settlement_module, "measure_lap", measure)
    resumed = run_settlement(case, tmp_path / "broken", progress=False, plot=False)
    assert resumed == whole
    a = np.load(tmp_path / "whole" / "settlement.npz")
    b = np.load(tmp_path / "broken" / "settlement.npz")
    for name in a.files:
        assert np.array_equal(a[name], b[name]), name


def test_resume_equals_the_uninterrupted_run(tmp_path, monkeypatch):
    case = half_track(
        ballast={"gap": [{"sleeper": 4, "gap_m": 3e-4}]},
        settlement={"iterations": 2, "passages_per_iteration": 5e3},
    )
    whole = run_settlement(case, tmp_path / "whole", progress=False, plot=False)
    # iteration 2, its third stage (1 + 4 measuring laps before it)
    interrupt_and_resume(case, tmp_path, monkeypatch, whole, at_lap=7)
    other = half_track(settlement={"iterations": 2, "passages_per_iteration": 5e3})
    with pytest.raises(CaseError, match=r"another case \(ballast.gap"):
        run_settlement(other, tmp_path / "broken", progress=False, plot=False)
    assert json.loads((tmp_path / "whole" / "summary.json").read_text())["iterations"] == 2
    assert math.isfinite(whole["max_differential_settlement_m"])


HALF_TRACK_TOML = """
preset = "paper"
[track]
rails = 1
bays = 10
[rail]
max_frequency_hz = 2500.0
[run]
record_every = 5
start = "quasi_static"
[settlement]
iterations = 1
passages_per_iteration = 1e3
scheme = "euler"
restage_laps = 0
"""


def test_the_command_runs_and_refuses_a_bad_key(tmp_path, capsys):
    from railcyc.cli import main

    case = tmp_path / "case.toml"
    case.write_text(HALF_TRACK_TOML)
    out = tmp_path / "out"
    assert main(["settlement", str(case), "--out", str(out), "--no-progress", "--no-plot"]) == 0
    for name in ("settlement.csv", "settlement.npz", "summary.json", "case.toml"):
        assert (out / name).exists(), name
    assert "hanging sleeper(s)" in capsys.readouterr().out
    case.write_text(HALF_TRACK_TOML.replace("scheme = ", 'law = "sato"\nscheme = '))
    assert main(["settlement", str(case), "--out", str(tmp_path / "bad"), "--no-progress"]) == 2
    assert "settlement.law = 'sato'" in capsys.readouterr().err
    assert not (tmp_path / "bad").exists()


# ---------------------------------------------------------------------------------------------
# adaptive steps in the passages (settlement.step_tolerance_m)


def consolidated_void(**settlement):
    """The cheap void case of docs/settlement.md "The step in the passages": the half-track's
    10-bay ring, a 1 mm void under sleeper 4, ballast that has carried 10^6 cycles at its
    loads of the first lap, Euler steps with the settling laps of the presets."""
    return half_track(
        ballast={"gap": [{"sleeper": 4, "gap_m": 1e-3}]},
        settlement={"scheme": "euler", "varandas_initial_cycles": 1e6, **settlement},
    )


class ClosingVoid:
    """A void that closes, in closed form, without the kernel: two supports under Guérin's
    law with exponent 1 (a settlement per passage of ``RATE`` times the deflection over the
    reference), support 0 the void.  Its gap g (its level less support 1's) sets the loads as a
    linear track would: support 0 is deflected ``y_ref (1 - g / G_C)`` once the rail reaches it
    (g < G_C; open and unloaded before), support 1 ``y_ref (1 + LAM g)`` (it takes the void's
    load).  So g' = -RATE (1 + LAM g) while open, and g' = -RATE (1 / G_C + LAM) g once closed:
    exponentials on either side of the passage where it closes."""

    RATE = 1e-8  # m per passage at the reference deflection
    G_C = 1e-3  # m: the rail reaches the void's ballast below this gap
    LAM = 500.0  # 1/m
    PASSAGES = 1e5

    def __init__(self, gap0_m: float, **settlement) -> None:
        self.gap0_m = gap0_m
        case = half_track(settlement={"law": "guerin", "guerin_exponent": 1.0, **settlement})
        self.settings = replace(
            settlement_settings(case),
            guerin_rate_m_per_cycle=self.RATE,
            passages_per_iteration=self.PASSAGES,
        )
        self.y_ref = self.settings.guerin_reference_deflection_m
        self.initial = np.array([gap0_m, 0.0])

    def gaps(self, settlement_m):
        level = self.initial + settlement_m
        return level - level.min()

    def loads(self, state):
        g = self.gaps(state["settlement_m"])[0]
        y = self.y_ref * np.array([max(0.0, 1.0 - g / self.G_C), 1.0 + self.LAM * g])
        return settlement_module.Loads(1e4 * y[:, None] / self.y_ref, y[:, None])

    def flow(self, state, loads, passages):
        ones = np.ones(2)
        return settlement_module.law_flow(self.settings, state, loads, passages, ones, ones)

    def exact_gap_m(self, passages: float) -> float:
        g, n, inv = self.gap0_m, passages, 1.0 / self.LAM
        if g > self.G_C:  # open: g + 1/LAM decays at RATE LAM until g = G_C
            to_close = math.log((g + inv) / (self.G_C + inv)) / (self.RATE * self.LAM)
            if n <= to_close:
                return (g + inv) * math.exp(-self.RATE * self.LAM * n) - inv
            g, n = self.G_C, n - to_close
        return g * math.exp(-self.RATE * (1.0 / self.G_C + self.LAM) * n)

    def fixed(self, steps: int, scheme: str) -> float:
        state = {"settlement_m": np.zeros(2)}
        for _ in range(steps):
            state, _ = settlement_module.settlement_step(
                state, self.loads, self.flow, self.PASSAGES / steps, scheme
            )
        return self.gaps(state["settlement_m"])[0]

    def adaptive(self) -> tuple:
        def take_step(state, start_loads, passages):
            after, _ = settlement_module.settlement_step(
                state, self.loads, self.flow, passages, "euler"
            )
            return after, self.loads(after)

        def error(state, start, end, passages):
            return settlement_module.step_error_m(self.gaps, self.flow, state, start, end, passages)

        state = {"settlement_m": np.zeros(2)}
        control = settlement_module._initial_control(self.settings)
        state, _ = settlement_module.adaptive_iteration(
            state, self.loads(state), take_step, error, self.settings, control
        )
        return self.gaps(state["settlement_m"])[0], control


def test_the_fixed_steps_converge_at_their_order_to_the_closed_form():
    """The step's tableau against the closed form where the loads follow the gap smoothly
    (the void in contact throughout): Euler's error halves as the step halves, RK4's falls
    sixteenfold (Guérin's rate does not depend on the state but through the loads, so a stage
    is the classical scheme's)."""
    void = ClosingVoid(0.8e-3, scheme="euler")
    exact = void.exact_gap_m(void.PASSAGES)
    assert exact < 0.5 * 0.8e-3  # the loads change a lot over the passages
    euler = [abs(void.fixed(n, "euler") - exact) for n in (20, 40, 80)]
    rk4 = [abs(void.fixed(n, "rk4") - exact) for n in (5, 10, 20)]
    # the asymptotic ratios 2 and 16, up to the next term of the error's expansion (a h =
    # 0.075 ... 0.019 for Euler, 0.3 ... 0.075 for RK4): measured 2.02, 2.01 and 18.1, 17.0
    for coarse, fine in zip(euler, euler[1:]):
        assert coarse / fine == pytest.approx(2.0, rel=0.05)
    for coarse, fine in zip(rk4, rk4[1:]):
        assert coarse / fine == pytest.approx(16.0, rel=0.15)


@pytest.mark.parametrize("gap0_m", [0.8e-3, 1.5e-3])
def test_adaptive_steps_keep_the_closed_form_within_their_tolerance(gap0_m):
    """Adaptive Euler steps against the closed form: a void in contact throughout (0.8 mm),
    and one that is open until its neighbour has settled by a third of its gap (1.5 mm), where
    the void's rate jumps from zero within a step.  The errors of the steps taken add up to the
    tolerance at most, and this problem damps an error as it goes (|1 - a h| < 1), so the
    gap's error is within the tolerance; a first-order step's error is proportional to its
    length, so to the tolerance: a tolerance four times tighter is four times closer."""
    void = ClosingVoid(gap0_m, scheme="euler", step_tolerance_m=1e-6)
    exact = void.exact_gap_m(void.PASSAGES)
    errors, controls = {}, {}
    for tolerance in (4e-6, 1e-6):
        void.settings = replace(void.settings, step_tolerance_m=tolerance)
        gap, controls[tolerance] = void.adaptive()
        errors[tolerance] = abs(gap - exact)
        # measured 0.45 ... 0.47 of the tolerance
        assert errors[tolerance] <= tolerance
    # measured 3.89 and 3.93: the steps' lengths follow the tolerance but for the controller's
    # discrete choices (the refused steps, a step spread over what is left of the iteration)
    assert errors[4e-6] / errors[1e-6] == pytest.approx(4.0, rel=0.1)
    # the first step tried is the whole iteration, far too long: refused
    assert controls[1e-6]["refused"] >= 1
    assert controls[1e-6]["at_min"] == 0


@pytest.mark.parametrize(
    "keys, message",
    [
        ({"first_step_passages": 100.0}, r"settlement.first_step_passages = 100.0: read only"),
        ({"min_step_passages": 10.0}, r"settlement.min_step_passages = 10.0: read only"),
        (
            {"step_tolerance_m": 1e-6, "scheme": "euler", "min_step_passages": 2e4},
            r"settlement.min_step_passages = 20000.0: expected <= "
            r"settlement.passages_per_iteration = 10000.0",
        ),
        (
            {"step_tolerance_m": 1e-6, "scheme": "euler", "first_step_passages": 0.5},
            r"settlement.first_step_passages = 0.5: expected between "
            r"settlement.min_step_passages = 1.0",
        ),
        ({"step_tolerance_m": -1e-6}, r"settlement.step_tolerance_m = -1e-06"),
        # the error estimate is the Euler step's: it does not control an RK4 step
        ({"step_tolerance_m": 1e-6}, r"settlement.scheme = 'rk4': adaptive steps .* 'euler'"),
    ],
)
def test_bad_step_control_keys_are_refused_before_any_work(keys, message, monkeypatch, tmp_path):
    monkeypatch.setattr(settlement_module, "Simulation", _no_work)
    with pytest.raises(CaseError, match=message):
        run_settlement(half_track(settlement=keys), tmp_path / "out", progress=False)
    assert not (tmp_path / "out").exists()


def test_adaptive_steps_on_a_uniform_track_keep_the_closed_form(tmp_path):
    """No gap opens on a uniform ring, so the loads do not change and the step's error
    estimate is what the lap-to-lap spread of the loads gives: the steps grow to the longest
    the iteration allows, and the settlement is Varandas' law summed cycle by cycle."""
    case = half_track(
        settlement={
            "iterations": 2,
            "scheme": "euler",
            "step_tolerance_m": 1e-6,
            "first_step_passages": 2500.0,
        }
    )
    summary = run_settlement(case, tmp_path / "out", progress=False, plot=False)
    data = np.load(tmp_path / "out" / "settlement.npz")
    force = data["force_per_axle_n"][0, :, 0]
    for k, passages in enumerate(data["passages"][1:], start=1):
        # 1 %: the rate form's midpoint integral (0.3 % at 10^4 cycles) and the loads' spread
        # (2e-4), as for the fixed step
        assert data["settlement_m"][k].mean() == pytest.approx(
            discrete_varandas(force.mean(), passages), rel=0.01
        )
    # the gaps stay at 2e-8 m (the loads' spread), so no step's error comes near the
    # tolerance and each step may double: 2500, then the 7500 left of the first iteration in
    # two steps of 3750 (at most 5000 each, spread evenly), then the second in one step
    assert summary["refused_steps"] == 0
    assert summary["steps"] == 4
    assert summary["laps"] == 2 * (summary["steps"] + summary["refused_steps"])


def test_adaptive_resume_equals_the_uninterrupted_run(tmp_path, monkeypatch):
    """The step control's state (the next step, the counts) is written with each iteration:
    a run interrupted within its second iteration's adaptive steps, run again, writes the
    uninterrupted run's outputs to the last bit."""
    case = consolidated_void(
        iterations=2, passages_per_iteration=1e4, step_tolerance_m=1e-5, first_step_passages=2e3
    )
    calls = {"n": 0}
    measure = settlement_module.measure_lap

    def counted(*args, **kwargs):
        calls["n"] += 1
        return measure(*args, **kwargs)

    monkeypatch.setattr(settlement_module, "measure_lap", counted)
    whole = run_settlement(case, tmp_path / "whole", progress=False, plot=False)
    total = calls["n"]
    first = np.load(tmp_path / "whole" / "iterations" / "iteration_0001.npz")
    laps_to_first = 1 + int(first["control_steps"] + first["control_refused"])
    # several steps in the second iteration, so the interruption falls among them
    assert total - laps_to_first >= 3
    assert whole["steps"] >= 4

    monkeypatch.setattr(settlement_module, "measure_lap", measure)
    interrupt_and_resume(case, tmp_path, monkeypatch, whole, at_lap=laps_to_first + 2)


@pytest.mark.slow
def test_adaptive_steps_converge_within_their_tolerance(tmp_path):
    """The void's gap after 10^5 passages (docs/settlement_steps.toml): adaptive steps against
    400 fixed Euler steps, whose own error is 0.10 um (the fixed steps converge at first
    order there: docs/settlement.md "The void's gap against the step").  The tolerance bounds
    the errors the steps of the iteration add up to; the error at the end is within it here
    (measured 0.19 and 0.32 of it), and the tighter tolerance is the closer."""
    reference = consolidated_void(iterations=400, passages_per_iteration=1e5 / 400)
    run_settlement(reference, tmp_path / "fixed", progress=False, plot=False)
    gap = np.load(tmp_path / "fixed" / "settlement.npz")["gap_m"][-1, 4]
    # the gap closed from 1 mm by about 43 um: the loads changed over the run
    assert 1e-3 - gap > 3e-5
    error = {}
    for tolerance in (1e-5, 3e-6):
        case = consolidated_void(passages_per_iteration=1e5, step_tolerance_m=tolerance)
        run_settlement(case, tmp_path / f"{tolerance:g}", progress=False, plot=False)
        data = np.load(tmp_path / f"{tolerance:g}" / "settlement.npz")
        error[tolerance] = abs(data["gap_m"][-1, 4] - gap)
        # the reference's own error (0.10 um) is a thirtieth of the tighter tolerance
        assert error[tolerance] <= tolerance
    assert error[3e-6] < error[1e-5]
