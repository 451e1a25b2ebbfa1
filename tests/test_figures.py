"""Run figures: envelope and zoom, labels with units, legends that name what is drawn."""

import matplotlib
import numpy as np
import pytest

from railcyc.case import resolve_case
from railcyc.plot import (
    ENVELOPE_BINS,
    channel_component_labels,
    envelope,
    figure_note,
    merge_equal_columns,
    new_figure,
    plot_run,
    save_figure,
)
from railcyc.run.runner import run_case

matplotlib.use("Agg")


@pytest.fixture
def kept_figures(monkeypatch):
    """The figures railcyc draws, kept open (save_figure closes them) for inspection."""
    import matplotlib.pyplot as plt

    kept = []
    close = plt.close
    monkeypatch.setattr(plt, "close", lambda fig=None: kept.append(fig))
    yield kept
    for fig in kept:
        close(fig)


def test_envelope_holds_the_extremes_of_whole_sleeper_passages():
    # a 4 Hz sleeper-passing tone over 10 s: each envelope slice spans whole periods, so every
    # slice sees the full +-1 swing (an envelope of equal time bins would beat instead)
    t = np.linspace(0.0, 10.0, 100_001)
    passages = np.arange(0.125, 10.0, 0.25)
    values = np.column_stack([np.sin(2 * np.pi * 4 * (t - 0.125)), 0.5 * t])
    te, low, high = envelope(t, values, bins=12, passages_s=passages)
    assert te.size == low.shape[0] == high.shape[0] <= 2 * 12
    inner = slice(2, -2)  # the two part-period ends of the record are shorter
    assert np.allclose(high[inner, 0], 1.0, atol=1e-3) and np.allclose(
        low[inner, 0], -1.0, atol=1e-3
    )
    # a ramp: each slice's extremes are its end values (brute force, independent of reduceat)
    for k in range(0, te.size, 2):
        sel = (t >= te[k]) & (t <= te[k + 1])
        assert low[k, 1] == values[sel, 1].min() and high[k, 1] == values[sel, 1].max()


def test_equal_records_are_drawn_once_and_named_together():
    t = np.linspace(0.0, 1.0, 11)
    values = np.column_stack([np.sin(t), np.sin(t), np.cos(t)])
    merged, labels = merge_equal_columns(values, ["wheel 0", "wheel 1", "wheel 2"])
    assert labels == ["wheel 0 = wheel 1", "wheel 2"]
    assert np.array_equal(merged, values[:, [0, 2]])
    # a difference a figure could show keeps the lines apart
    values[5, 1] += 1e-6
    assert merge_equal_columns(values, ["a", "b", "c"])[1] == ["a", "b", "c"]


def test_channel_components_name_the_sleeper_the_rail_and_the_section():
    case = resolve_case(
        {
            "sleeper": {"model": "flexible"},
            "output": {"pad_force": [3], "ballast_force": [3, 7], "sleeper_moment": [[2, 0.75]]},
        }
    )
    assert channel_component_labels("pad_force_n", 2, case) == [
        "sleeper 3, left rail",
        "sleeper 3, right rail",
    ]
    assert channel_component_labels("ballast_force_n", 2, case) == ["sleeper 3", "sleeper 7"]
    assert channel_component_labels("sleeper_moment_n_m", 1, case) == [
        "sleeper 2, section +0.75 m from its centre"
    ]
    # a wheelset's wheel 0 runs on rail 0, the left one (docs/model.md section 6)
    assert channel_component_labels("normal_force_n", 2, case) == ["left wheel", "right wheel"]
    car = resolve_case({"vehicle": {"model": "car"}, "track": {"bays": 42}})
    assert channel_component_labels("normal_force_n", 8, car)[:3] == [
        "wheelset 1, left",
        "wheelset 1, right",
        "wheelset 2, left",
    ]
    half_car = resolve_case({"vehicle": {"model": "car"}, "track": {"bays": 42, "rails": 1}})
    assert channel_component_labels("normal_force_n", 4, half_car)[3] == "wheelset 4"
    # a vehicle channel is its coordinate, not a wheel
    assert channel_component_labels("car_body_bounce_acceleration_m_per_s2", 1, car) == [
        "car body bounce"
    ]


def test_vehicle_channels_have_their_units():
    from railcyc.plot import _scaled
    from railcyc.run.output import channel_label

    assert channel_label("car_body_bounce_acceleration_m_per_s2") == (
        "acceleration of the vehicle coordinate car_body_bounce",
        "m s-2",
    )
    assert channel_label("bogie_1_pitch_rad") == ("vehicle coordinate bogie_1_pitch", "rad")
    assert _scaled("car_body_bounce_acceleration_m_per_s2")[1].endswith("[m/s²]")
    assert _scaled("car_body_pitch_acceleration_rad_per_s2")[1].endswith("[rad/s²]")
    assert _scaled("car_body_bounce_m") == (1e3, "vehicle coordinate car_body_bounce [mm]")
    # the channels of a run keep their own labels (contact_position_m is not a vehicle one)
    assert channel_label("contact_position_m")[1] == "m"


@pytest.fixture(scope="module")
def long_run(tmp_path_factory):
    # 16 laps of a 10-bay half-track (0.15 s a lap): 400 sleeper passages
    case = resolve_case(
        {
            "track": {"rails": 1, "bays": 10},
            "rail": {"max_frequency_hz": 2500.0},
            "run": {"record_every": 5, "time_step_s": 2e-5},  # records of 0.1 ms
            "output": {"pad_force": [2, 5], "ballast_force": [4], "vehicle": ["wheel_0_bounce"]},
            "ballast": {"gap": [{"sleeper": 4, "gap_m": 1.0e-4}]},
        }
    )
    out = tmp_path_factory.mktemp("fig") / "run"
    run_case(case, out, duration_s=2.4, progress=False, plot=False)
    return out


def ln_is_red(ax, at_s):
    import matplotlib.colors

    red = matplotlib.colors.to_rgba("tab:red")
    return any(
        matplotlib.colors.to_rgba(ln.get_color()) == red and ln.get_xdata()[0] == at_s
        for ln in ax.get_lines()
    )


def _drawn_points(fig):
    return sum(len(line.get_xdata()) for ax in fig.axes for line in ax.get_lines())


def test_long_run_figure_is_an_envelope_and_a_zoom(long_run, kept_figures):
    plot_run(long_run, ["pad_force_n"])
    force_fig, pad_fig = kept_figures
    whole, zoom = force_fig.axes
    assert whole.get_title() == "whole run: range per sleeper passage"
    assert zoom.get_title() == "last 6 sleeper passages of wheel 0"
    assert zoom.get_xlabel() == "time [s]"
    assert zoom.get_ylabel() == "normal contact force on the wheel [kN]"
    # the cost of drawing does not grow with the run: the envelope has at most 2 points per
    # slice, the zoom 6 passages (0.09 s at 40 m/s; 1 record in 5 steps of 20 us: ~900 points)
    assert _drawn_points(force_fig) < 2 * 2 * ENVELOPE_BINS + 2 * 1000
    # the zoom shows what its title says: 6 passages (dotted lines), each with half a bay
    # (0.0075 s at 40 m/s) or more either side, and no 7th
    x = zoom.get_lines()[0].get_xdata()
    marks = [ln.get_xdata()[0] for ln in zoom.get_lines() if ln.get_linestyle() == ":"]
    assert len(marks) == 6
    assert marks[0] - x[0] == pytest.approx(0.0075, abs=1e-4)  # to one record, 0.1 ms
    assert x[-1] - marks[-1] >= 0.0075 - 1e-4
    # the hanging sleeper 4 (x = 2.7 m) is marked where wheel 0 is over it: from the start at
    # x = 0 (run.start_position_m) at 40 m/s, t = 2.7 / 40 + k 0.15 s (one lap of 6 m)
    hanging = [ln.get_xdata()[0] for ln in whole.get_lines() if ln.get_linestyle() == "--"]
    hanging = [tm for tm in hanging if ln_is_red(whole, tm)]
    expected = 2.7 / 40.0 + 0.15 * np.arange(16)
    np.testing.assert_allclose(hanging, expected, atol=2e-4)  # two records of 0.1 ms
    assert "wheel 0 over hanging sleeper 4" in [t.get_text() for t in whole.get_legend().texts]
    # every legend entry is something drawn in that panel, and every legend sits beside its
    # panel: it covers no data
    renderer = force_fig.canvas.get_renderer()
    for fig in (force_fig, pad_fig):
        for ax in fig.axes:
            legend = ax.get_legend()
            assert legend is not None
            names = [text.get_text() for text in legend.get_texts()]
            drawn = [a.get_label() for a in ax.get_children() if hasattr(a, "get_label")]
            assert all(name in drawn for name in names)
            box = legend.get_window_extent(renderer)
            assert box.x0 >= ax.get_window_extent(renderer).x1
    pad_whole, pad_zoom = pad_fig.axes
    assert pad_zoom.get_ylabel() == "vertical pad force (compressive positive)\n[kN]"
    labels = [text.get_text() for text in pad_zoom.get_legend().get_texts()]
    assert labels[:2] == ["sleeper 2, rail", "sleeper 5, rail"]
    assert "pad force" in pad_fig._suptitle.get_text()


def test_a_long_label_and_a_vehicle_channel_fit_their_figure(long_run, kept_figures):
    # the ballast force's label is wrapped and stays left of the axes, below the title; the
    # vehicle channel is labelled by its coordinate and unit, with no wheel in its legend
    plot_run(long_run, ["ballast_force_n", "wheel_0_bounce_acceleration_m_per_s2"])
    _, ballast_fig, vehicle_fig = kept_figures
    renderer = ballast_fig.canvas.get_renderer()
    for ax in ballast_fig.axes:
        label = ax.yaxis.label
        assert "\n" in label.get_text()
        box = label.get_window_extent(renderer)
        assert box.y1 <= ballast_fig._suptitle.get_window_extent(renderer).y0
        assert box.x0 >= 0 and box.x1 <= ax.get_window_extent(renderer).x0
    zoom = vehicle_fig.axes[-1]
    assert zoom.get_ylabel().endswith("[m/s²]") and "wheel_0_bounce" in zoom.get_ylabel()
    legend = [t.get_text() for t in zoom.get_legend().get_texts()]
    assert legend[0] == "wheel 0 bounce" and not any(t.startswith("wheel 0 =") for t in legend)


def test_many_wheelsets_get_an_envelope_panel_each(tmp_path, kept_figures):
    # four wheelsets whose forces overlap: one band each above the zoom, on shared axes
    from railcyc.plot import _two_panels

    t = np.linspace(0.0, 2.0, 20_001)
    bay_s = 0.015
    passages = np.arange(0.5 * bay_s, 2.0, bay_s)
    values = np.column_stack([np.sin(2 * np.pi * t / bay_s + k) for k in range(4)])
    labels = [f"wheelset {k + 1}, left" for k in range(4)]
    _two_panels(tmp_path / "f.png", t, values, labels, "force [kN]", "t", passages, bay_s)
    fig = kept_figures[0]
    assert len(fig.axes) == 5
    for ax, label in zip(fig.axes[:4], labels):
        assert label in [text.get_text() for text in ax.get_legend().get_texts()]
    assert fig.axes[0].get_ylim() == fig.axes[3].get_ylim()


def test_corrugation_figures_share_their_wavelength_direction_and_fit():
    from types import SimpleNamespace

    import matplotlib.pyplot as plt

    from railcyc.studies.corrugation import corrugation_figures

    band_list = [(None, w) for w in (0.02, 0.025, 0.0315, 0.04, 0.05, 0.063, 0.08, 0.1)]
    levels = [np.zeros(8), np.ones(8)]
    figures = corrugation_figures(
        band_list, [(40.0, levels, np.ones(8))], SimpleNamespace(passages_per_iteration=1e5), 800
    )
    spectra, growth = figures["roughness_spectra.png"], figures["growth_rate.png"]
    for fig in (spectra, growth):
        renderer = fig.canvas.get_renderer()
        fig.draw(renderer)
        left, right = fig.axes[0].get_xlim()
        assert left < right  # short wavelengths on the left in both
        frame = fig.bbox
        for text in [fig._suptitle] + [ax.title for ax in fig.axes]:
            if text is not None and text.get_text():
                box = text.get_window_extent(renderer)
                assert box.x0 >= frame.x0 and box.x1 <= frame.x1, text.get_text()
        plt.close(fig)
    assert spectra.axes[0].get_ylabel() == "roughness level [dB re 1 µm]"


def test_an_unknown_channel_is_named(long_run):
    from railcyc.errors import CaseError

    with pytest.raises(CaseError, match="--channel 'pad_force'.*pad_force_n"):
        plot_run(long_run, ["pad_force"])


def test_a_figure_note_says_reduced_size(tmp_path, kept_figures):
    with figure_note("reduced size"):
        fig, ax = new_figure()
        ax.plot([0, 1], [0, 1], label="x")
        save_figure(fig, ax, tmp_path / "f.png", "a [s]", "b [kN]", "title")
    assert kept_figures[0]._suptitle.get_text() == "reduced size"
    fig, ax = new_figure()
    save_figure(fig, ax, tmp_path / "g.png", "a [s]", "b [kN]", "title")
    assert kept_figures[1]._suptitle is None
