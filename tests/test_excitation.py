"""Rail roughness and wheel defects (railcyc.model.excitation) against their definitions."""

import math
import warnings

import numpy as np
import pytest

from railcyc.case import resolve_case
from railcyc.errors import CaseError
from railcyc.model.excitation import (
    ISO3095_LIMIT,
    MAX_WHEEL_DEVIATION,
    SAMPLES_PER_WAVELENGTH,
    ExcitationWarning,
    ProfileFitWarning,
    iso3095_level_db,
    profiles_from_case,
    rail_profile,
    third_octave_levels,
    wheel_profile,
)

RING_M = 36.0  # the paper's ring: 60 bays of 0.6 m
WHEEL_RADIUS_M = 0.46
TARGET_DB = np.array([level for _, level in ISO3095_LIMIT])
NOMINAL_M = np.array([w for w, _ in ISO3095_LIMIT])


def quiet(function, *args, **kwargs):
    """Call, expecting the warning that a wavelength moved to fit the ring."""
    with pytest.warns(ProfileFitWarning, match="to fit"):
        return function(*args, **kwargs)


def ring_harmonics_per_band(length_m):
    """How many ring harmonics m each band holds, by the definition of the bands: exact centres
    lambda_c = 10^(k/10) mm (k = 33 ... -1, IEC 61260-1), edges k_c 10^(-+1/20), lower edge
    included: L / (lambda_c g) <= m < L g / lambda_c."""
    centres = 10.0 ** ((33 - np.arange(len(NOMINAL_M))) / 10) * 1e-3
    g = 10 ** (1 / 20)
    return np.ceil(length_m * g / centres) - np.ceil(length_m / (centres * g))


def interpolation_bound(amplitude, wavelength, spacing):
    """Largest error of linear interpolation of A sin(2 pi x / lambda): |f''| h^2 / 8."""
    return amplitude * (2.0 * math.pi * spacing / wavelength) ** 2 / 8.0


# ---------------------------------------------------------------------------------------------
# ISO 3095


@pytest.fixture(scope="module")
def iso_ring():
    return rail_profile([{"kind": "iso3095"}], RING_M)


def test_iso3095_band_levels_come_back_within_half_a_db(iso_ring):
    wavelengths, levels = third_octave_levels(iso_ring.samples_m, RING_M)
    np.testing.assert_array_equal(wavelengths, NOMINAL_M)
    # every band of the table fits the 36 m ring (2 m < L, and each band holds ring harmonics)
    assert np.all(np.isfinite(levels))
    error = np.abs(levels - TARGET_DB)
    # 0.5 dB: a few times the 0.1 dB the limit table is given to
    assert error.max() <= 0.5
    # Much tighter in fact: every component is a whole ring harmonic, so the DFT separates them
    # without leakage; what is left is double-precision FFT rounding on 1.2e6 samples, where the
    # shortest bands lie ~40 dB below the total power (measured: <= 3e-8 dB).
    assert error.max() <= 1e-5
    assert iso_ring.notes == []
    # the table is resolved with the promised samples per shortest wavelength
    shortest = min(c.wavelength_m for c in iso_ring.components)
    assert shortest / iso_ring.spacing_m >= SAMPLES_PER_WAVELENGTH


def test_iso3095_levels_as_the_kernel_sees_them(iso_ring):
    # The kernel interpolates the table linearly.  Resampled that way on a 3x finer grid, a
    # harmonic sampled >= 24 times per wavelength keeps its level within 20 log10(sinc^2(1/24))
    # = -0.05 dB, and the interpolation images land far below the shortest band: 0.5 dB holds.
    fine = np.arange(3 * len(iso_ring.samples_m)) * (iso_ring.spacing_m / 3.0)
    _, levels = third_octave_levels(iso_ring.at(fine), RING_M)
    error = levels - TARGET_DB
    assert np.all(error <= 1e-6)  # interpolation only removes power
    assert error.min() >= -0.1  # 0.05 dB bound plus margin for the band's upper edge


def test_iso3095_seed_reproducible_and_different(iso_ring):
    again = rail_profile([{"kind": "iso3095", "seed": 0}], RING_M)
    np.testing.assert_array_equal(again.samples_m, iso_ring.samples_m)  # seed 0 is the default
    other = rail_profile([{"kind": "iso3095", "seed": 1}], RING_M)
    assert other.samples_m.shape == iso_ring.samples_m.shape
    # independent random phases: the profiles are nearly uncorrelated (|rho| ~ 1/sqrt(#bands))
    rho = np.corrcoef(other.samples_m, iso_ring.samples_m)[0, 1]
    assert abs(rho) < 0.5
    _, levels = third_octave_levels(other.samples_m, RING_M)
    assert np.abs(levels - TARGET_DB).max() <= 1e-5  # same spectrum, as above


def test_iso3095_band_limits_and_a_short_ring():
    limited = rail_profile(
        [{"kind": "iso3095", "min_wavelength_m": 0.01, "max_wavelength_m": 0.1}], RING_M
    )
    _, levels = third_octave_levels(limited.samples_m, RING_M)
    used = (NOMINAL_M >= 0.01) & (NOMINAL_M <= 0.1)
    assert np.abs(levels[used] - TARGET_DB[used]).max() <= 1e-5
    # no leakage into the other bands: what they hold is FFT rounding, > 250 dB below the
    # targets (1e-16 of the signal per harmonic)
    assert not np.any(levels[~used] > -250.0)  # (NaN: beyond the table's Nyquist)
    # and the table stops where it is no longer needed: 24 samples on the 10 mm band's upper
    # edge (8.9 mm) resolve down to 0.74 mm, so only the 0.8 mm band is cut
    assert np.isnan(levels[-1]) and not np.any(np.isnan(levels[:-1]))

    # one bay: bands longer than the ring, or holding no ring harmonic, are left out and said so
    bay = rail_profile([{"kind": "iso3095"}], 0.6)
    # (the 315 mm band fits: its ring harmonic m = 2 has a wavelength of 300 mm)
    assert bay.notes == [
        "excitation.rail[0]: ISO 3095 bands 2000, 1600, 1250, 1000, 800, 630, "
        "500, 400, 250 mm do not fit the 0.6 m ring (wavelength > L or no ring "
        "harmonic in the band) and are left out"
    ]
    _, levels = third_octave_levels(bay.samples_m, 0.6)
    fits = (NOMINAL_M <= 0.6) & (ring_harmonics_per_band(0.6) > 0)
    assert np.count_nonzero(fits) == 26
    assert np.abs(levels[fits] - TARGET_DB[fits]).max() <= 1e-5
    # the bands left out hold no ring harmonic (NaN) or only FFT rounding (630 mm: m = 1)
    assert not np.any(levels[~fits] > -250.0)


def test_iso3095_components_are_the_samples():
    profile = rail_profile([{"kind": "iso3095", "components_per_band": 3, "seed": 7}], 0.6)
    x = np.arange(len(profile.samples_m)) * profile.spacing_m
    direct = sum(
        c.amplitude_m * np.sin(2 * np.pi * x / c.wavelength_m + c.phase_rad)
        for c in profile.components
    )
    # the synthesis by inverse FFT is the sum of the listed sines; 1e-12 of the largest
    # amplitude covers the rounding of both sums
    peak = max(c.amplitude_m for c in profile.components)
    np.testing.assert_allclose(profile.samples_m, direct, rtol=0, atol=1e-12 * peak)
    # at most 3 components per band, fewer where the band holds fewer ring harmonics
    available = ring_harmonics_per_band(0.6)
    fits = (NOMINAL_M <= 0.6) & (available > 0)
    assert len(profile.components) == np.minimum(3, available[fits]).sum() == 66
    for c in profile.components:
        assert 0.6 / c.wavelength_m == pytest.approx(round(0.6 / c.wavelength_m), abs=1e-9)
    _, levels = third_octave_levels(profile.samples_m, 0.6)
    assert np.abs(levels[fits] - TARGET_DB[fits]).max() <= 1e-5


# ---------------------------------------------------------------------------------------------
# rail harmonic


def test_harmonic_fits_whole_wavelengths_and_says_how_far_it_moved():
    entry = {"kind": "harmonic", "wavelength_m": 0.0374, "amplitude_m": 1.66e-6}
    with pytest.warns(ProfileFitWarning) as record:
        profile = rail_profile([entry], RING_M, speed_m_per_s=40.0)
    message = str(record[0].message)
    assert message.startswith("excitation.rail[0]: wavelength 0.0374 m -> 0.0373832 m (-0.04 %)")
    assert "963 whole wavelengths on the 36 m ring" in message
    assert "1070.0 Hz instead of 1069.5 Hz" in message
    assert profile.notes == [message]
    (component,) = profile.components
    assert component.wavelength_m * 963 == pytest.approx(RING_M, rel=1e-15)
    # exactly one harmonic, of the given amplitude, in the sampled table (DFT, no leakage)
    spectrum = np.fft.rfft(profile.samples_m) / len(profile.samples_m)
    assert np.argmax(np.abs(spectrum)) == 963
    assert 2 * abs(spectrum[963]) == pytest.approx(1.66e-6, rel=1e-12)


def test_harmonic_table_reproduces_the_sine_within_the_interpolation_bound():
    amplitude, phase = 2.0e-6, 0.7
    # 0.05 m fits 722 times on the 36.1 m ring: no wavelength moves, no warning
    profile = rail_profile(
        [{"kind": "harmonic", "wavelength_m": 0.05, "amplitude_m": amplitude, "phase_rad": phase}],
        36.1,
    )
    (c,) = profile.components
    x = np.random.default_rng(3).uniform(0.0, 3 * 36.1, 200_000)  # across laps, too
    exact = amplitude * np.sin(2 * np.pi * x / c.wavelength_m + phase)
    error = np.abs(profile.at(x) - exact)
    # the |f''| h^2 / 8 bound of linear interpolation, and the documented 1 % it implies
    bound = interpolation_bound(amplitude, c.wavelength_m, profile.spacing_m)
    assert error.max() <= bound * (1 + 1e-9)
    assert bound <= 0.01 * amplitude
    # the table samples the sine exactly, up to the rounding of an argument of up to
    # 2 pi * 722 = 4.5e3 rad (1e-12 rad)
    x_samples = np.arange(len(profile.samples_m)) * profile.spacing_m
    np.testing.assert_allclose(
        profile.samples_m,
        amplitude * np.sin(2 * np.pi * x_samples / c.wavelength_m + phase),
        rtol=0,
        atol=1e-11 * amplitude,
    )


def test_harmonic_that_fits_already_does_not_warn():
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        profile = rail_profile(
            [{"kind": "harmonic", "wavelength_m": 0.036, "amplitude_m": 1e-6}], RING_M
        )
    assert profile.notes == []
    assert profile.components[0].wavelength_m == pytest.approx(0.036, rel=1e-12)


def test_paper_appendix_a_corrugation():
    # the example block of docs/case-format.md through the case loader
    case = resolve_case(
        {
            "preset": "paper",
            "excitation": {
                "rail": [{"kind": "harmonic", "wavelength_m": 0.0374, "amplitude_m": 1.66e-6}]
            },
        }
    )
    with pytest.warns(ProfileFitWarning, match="963 whole wavelengths"):
        rail, wheel = profiles_from_case(case)
    assert rail.period_m == pytest.approx(RING_M)
    (c,) = rail.components
    assert c.amplitude_m == 1.66e-6
    assert c.wavelength_m == pytest.approx(RING_M / 963)
    # 40 m/s over the fitted wavelength excites the pinned-pinned mode, 1069.0 Hz (docs/model.md
    # section 10): 37.4 mm is 40/1069 rounded (-0.05 %), the fit moves it by at most lambda / 2L
    # (0.05 %)
    assert 40.0 / c.wavelength_m == pytest.approx(1069.0, rel=2e-3)
    # the table's peak is the amplitude, to the sampling (cos(pi / 24) at worst)
    assert rail.samples_m.max() == pytest.approx(1.66e-6, rel=1 - math.cos(math.pi / 24))
    # the paper calls 1.66 um the ISO 3095 limit; the 2013 table gives a sine of about 0.98 um
    # at 37.4 mm (40 mm band, -3.2 dB re 1 um rms): the paper's value is 4.6 dB above it
    assert iso3095_level_db(0.0374) == -3.2
    iso_amplitude = math.sqrt(2) * 10 ** (-3.2 / 20) * 1e-6
    assert iso_amplitude == pytest.approx(0.98e-6, abs=0.01e-6)
    assert wheel.samples_m.tolist() == [0.0]  # no wheel entries


def test_the_default_harmonic_is_the_paper_corrugation():
    profile = quiet(rail_profile, [{"kind": "harmonic"}], RING_M)
    (c,) = profile.components
    assert (c.amplitude_m, round(RING_M / c.wavelength_m)) == (1.66e-6, 963)


# ---------------------------------------------------------------------------------------------
# wheel


def test_flat_geometry():
    length, depth = 0.05, 0.2e-3
    profile = wheel_profile(
        [{"kind": "flat", "length_m": length, "depth_m": depth}], WHEEL_RADIUS_M
    )
    circumference = 2 * math.pi * WHEEL_RADIUS_M
    assert profile.period_m == pytest.approx(circumference)
    assert profile.notes == []
    # resolved: at least 200 samples over the flat
    assert length / profile.spacing_m >= 200
    s = np.arange(len(profile.samples_m)) * profile.spacing_m
    offset = s - circumference / 2  # the default centre: half a revolution after the start
    # the deepest point is the centre, a sample (even count), at exactly the depth
    assert profile.samples_m.min() == pytest.approx(-depth, rel=1e-12)
    assert abs(offset[np.argmin(profile.samples_m)]) < 1e-12
    # zero outside the flat, strictly negative inside: the support is the length
    inside = np.abs(offset) < length / 2
    assert np.all(profile.samples_m[~inside] == 0.0)
    assert np.all(profile.samples_m[inside] < 0.0)
    # k samples inside an open interval of length l: (k - 1) h < l <= (k + 1) h
    k = np.count_nonzero(inside)
    assert (k - 1) * profile.spacing_m < length <= (k + 1) * profile.spacing_m
    # the raised cosine itself, exact at the samples
    expected = np.where(inside, -depth / 2 * (1 + np.cos(2 * np.pi * offset / length)), 0.0)
    np.testing.assert_allclose(profile.samples_m, expected, rtol=0, atol=1e-15)
    # the kernel's interpolation at the centre (between samples if the centre moves):
    # (d/2)(2 pi / l)^2 h^2 / 8, a few 1e-5 of the depth
    moved = wheel_profile(
        [{"kind": "flat", "length_m": length, "depth_m": depth, "position_m": 1.0}], WHEEL_RADIUS_M
    )
    bound = interpolation_bound(depth / 2, length, moved.spacing_m)
    assert moved.at(1.0 + 5 * circumference) == pytest.approx(-depth, abs=bound)
    assert abs(moved.at(1.0 + length / 2)) <= bound  # the edge: smooth, zero slope
    assert moved.at(1.0 + length / 2 + moved.spacing_m) == 0.0


def test_flat_default_and_limits():
    # the preset's flat has no depth: the zero profile
    assert wheel_profile([{"kind": "flat"}], WHEEL_RADIUS_M).samples_m.tolist() == [0.0]
    with pytest.raises(CaseError, match=r"excitation\.wheel\[0\]\.length_m = 3\.0: expected"):
        wheel_profile([{"kind": "flat", "length_m": 3.0, "depth_m": 1e-4}], WHEEL_RADIUS_M)
    with pytest.raises(CaseError, match=r"excitation\.wheel\[0\]\.depth_m = -0\.001"):
        wheel_profile([{"kind": "flat", "depth_m": -1e-3}], WHEEL_RADIUS_M)
    with pytest.raises(CaseError, match=r"excitation\.wheel\[0\]\.depth_m = 0\.01: .*<= 0\.0046"):
        wheel_profile([{"kind": "flat", "depth_m": 0.01}], WHEEL_RADIUS_M)
    # a flat deeper than l^2 / (2 pi^2 R) (0.275 mm here) is concave: warned, still built
    with pytest.warns(ExcitationWarning, match="concave"):
        deep = wheel_profile([{"kind": "flat", "depth_m": 0.34e-3}], WHEEL_RADIUS_M)
    assert deep.samples_m.min() == pytest.approx(-0.34e-3)


def test_wheel_harmonic_by_order_and_by_wavelength():
    amplitude, phase = 5e-5, 0.3
    polygon = wheel_profile(
        [{"kind": "harmonic", "order": 3, "amplitude_m": amplitude, "phase_rad": phase}],
        WHEEL_RADIUS_M,
    )
    s = np.arange(len(polygon.samples_m)) * polygon.spacing_m
    np.testing.assert_allclose(
        polygon.samples_m,
        amplitude * np.cos(3 * s / WHEEL_RADIUS_M + phase),
        rtol=0,
        atol=1e-14 * amplitude,
    )
    (c,) = polygon.components
    assert c.wavelength_m == pytest.approx(2 * math.pi * WHEEL_RADIUS_M / 3)

    with pytest.warns(
        ProfileFitWarning,
        match=r"wheel\[0\]: wavelength 0\.3 m .* 10 whole "
        r"wavelengths on the 2\.89027 m wheel",
    ):
        fitted = wheel_profile(
            [{"kind": "harmonic", "wavelength_m": 0.3, "amplitude_m": amplitude}], WHEEL_RADIUS_M
        )
    assert fitted.components[0].wavelength_m == pytest.approx(2 * math.pi * WHEEL_RADIUS_M / 10)
    with pytest.raises(CaseError, match="either order .* or wavelength_m, not both"):
        wheel_profile(
            [{"kind": "harmonic", "order": 2, "wavelength_m": 0.3, "amplitude_m": amplitude}],
            WHEEL_RADIUS_M,
        )
    with pytest.raises(CaseError, match=r"excitation\.wheel\[0\]\.order = 0: expected an integer"):
        wheel_profile([{"kind": "harmonic", "order": 0, "amplitude_m": amplitude}], WHEEL_RADIUS_M)


# ---------------------------------------------------------------------------------------------
# files


def write(path, text):
    path.write_text(text)
    return path


def test_file_profile_round_trips(tmp_path):
    count = 720
    x = np.arange(count) * (RING_M / count)
    z = 1e-6 * np.sin(2 * np.pi * 5 * x / RING_M) + 3e-7 * np.cos(2 * np.pi * 40 * x / RING_M)
    rows = "\n".join(f"{a:.17g},{b:.17g}" for a, b in zip(x, z))
    write(tmp_path / "rail.csv", "x_m,z_m\n" + rows + "\n")
    # relative to base_dir, the case file's folder
    profile = rail_profile([{"kind": "file", "path": "rail.csv"}], RING_M, base_dir=tmp_path)
    # a uniform file keeps its own points: the table is the file
    assert len(profile.samples_m) == count
    np.testing.assert_array_equal(profile.samples_m, z)
    assert profile.notes == [] and profile.components == []

    # whitespace columns with comments, a closing point at x0 + L and a wheel file
    write(
        tmp_path / "wheel.txt",
        f"# s_m r_m\n0.0 0.0\n1.0 -1e-5\n2.0 0.0\n{2 * math.pi * WHEEL_RADIUS_M!r} 0.0\n",
    )
    wheel = wheel_profile([{"kind": "file", "path": str(tmp_path / "wheel.txt")}], WHEEL_RADIUS_M)
    assert wheel.notes == []
    # a non-uniform file: 16 table samples on its shortest interval; where the slope of the
    # data changes by ds the table is off by at most h |ds| / 4
    assert wheel.spacing_m <= (2 * math.pi * WHEEL_RADIUS_M - 2.0) / 16
    bound = wheel.spacing_m * (2 * 1e-5) / 4
    assert wheel.at(1.0) == pytest.approx(-1e-5, abs=bound)
    assert wheel.at(0.5) == pytest.approx(-0.5e-5, abs=1e-18)  # straight part: exact


def test_file_shorter_than_the_ring_closes_the_gap_linearly(tmp_path):
    write(tmp_path / "short.csv", "9.0,1e-6\n18.0,3e-6\n27.0,-1e-6\n")
    profile = rail_profile([{"kind": "file", "path": "short.csv"}], RING_M, base_dir=tmp_path)
    (note,) = profile.notes
    assert "covers 18 m of the 36 m ring; the remaining 18 m are joined linearly" in note
    # positions are places on the ring: the data sit where the file puts them (every 9 m from
    # a multiple of 9 m: the table's points are the file's, exact) ...
    assert profile.at(18.0) == pytest.approx(3e-6, abs=1e-18)
    assert profile.at(22.5) == pytest.approx(1e-6, abs=1e-18)
    # ... and the gap 27 m -> 45 m (= 9 m on the next lap) is a straight line from -1 to 1 um
    for x, expected in ((31.5, -0.5e-6), (36.0, 0.0), (40.5 - RING_M, 0.5e-6)):
        assert profile.at(x) == pytest.approx(expected, abs=1e-18)


@pytest.mark.parametrize(
    "text, problem",
    [
        (
            "x_m,z_m\n0.0,0.0\n0.2,1e-6\n0.1,2e-6\n",
            r"line 4 of .*bad\.csv: x_m = 0\.1 does not exceed 0\.2 on line 3 .*increase strictly",
        ),
        ("0.0,0.0\n0.1\n0.2,0.0\n", r"line 2 of .*bad\.csv has 1 column \(a column is missing\)"),
        ("0.0,0.0\n0.1,abc\n", r"line 2 of .*bad\.csv: 'abc' in column 2 \(z_m\) is not a finite"),
        ("0.0,0.0\n0.1,\n", r"line 2 of .*bad\.csv: missing value in column 2 \(z_m\)"),
        ("0.0,0.0,1.0\n", r"line 1 of .*bad\.csv has 3 columns: expected exactly 2"),
        ("0.0,0.0\n40.0,0.0\n", r"x_m spans 40 m in .*bad\.csv: expected at most one period"),
    ],
)
def test_bad_files_name_the_key_the_file_and_the_line(tmp_path, text, problem):
    write(tmp_path / "bad.csv", text)
    with pytest.raises(CaseError, match=r"^excitation\.rail\[1\]\.path = 'bad\.csv': " + problem):
        quiet(
            rail_profile,
            [{"kind": "harmonic"}, {"kind": "file", "path": "bad.csv"}],
            RING_M,
            base_dir=tmp_path,
        )


def test_missing_file_and_wheel_file_in_millimetres(tmp_path):
    with pytest.raises(
        CaseError,
        match=r"^excitation\.rail\[0\]\.path = 'nowhere\.csv': cannot "
        r"read .*nowhere\.csv: No such file or directory",
    ):
        rail_profile([{"kind": "file", "path": "nowhere.csv"}], RING_M, base_dir=tmp_path)
    with pytest.raises(CaseError, match=r"excitation\.rail\[0\]\.path is missing"):
        rail_profile([{"kind": "file"}], RING_M)
    write(tmp_path / "mm.csv", "0.0,0.0\n1.0,-5.0\n")
    limit = MAX_WHEEL_DEVIATION * WHEEL_RADIUS_M
    with pytest.raises(CaseError, match=rf"\|r_m\| reaches 5 m .*at most {limit:g} m"):
        wheel_profile([{"kind": "file", "path": "mm.csv"}], WHEEL_RADIUS_M, base_dir=tmp_path)


# ---------------------------------------------------------------------------------------------
# superposition, keys, empty


def test_entries_superpose(tmp_path):
    ring = 0.6
    first = {"kind": "harmonic", "wavelength_m": 0.05, "amplitude_m": 1e-6}
    second = {"kind": "harmonic", "wavelength_m": 0.0374, "amplitude_m": 2e-6, "phase_rad": 1.0}
    iso = {"kind": "iso3095", "seed": 3}
    both = quiet(rail_profile, [first, second, iso], ring)
    alone = rail_profile([iso], ring)
    assert len(both.samples_m) == len(alone.samples_m)  # the iso table is the finest need
    assert len(both.components) == 2 + len(alone.components)
    x = np.arange(len(both.samples_m)) * both.spacing_m
    harmonics = sum(
        c.amplitude_m * np.sin(2 * np.pi * x / c.wavelength_m + c.phase_rad)
        for c in both.components[:2]
    )
    # addition is exact up to rounding (1e-12 of the largest sample)
    np.testing.assert_allclose(
        both.samples_m,
        alone.samples_m + harmonics,
        rtol=0,
        atol=1e-12 * np.abs(both.samples_m).max(),
    )
    assert [round(ring / c.wavelength_m) for c in both.components[:2]] == [12, 16]

    # a file and a harmonic on the file's grid
    count = 300
    xf = np.arange(count) * (ring / count)
    write(tmp_path / "p.csv", "\n".join(f"{a:.17g} {b:.17g}" for a, b in zip(xf, 1e-6 * xf)))
    mixed = rail_profile(
        [
            {"kind": "file", "path": "p.csv"},
            {"kind": "harmonic", "wavelength_m": 0.2, "amplitude_m": 1e-6},
        ],
        ring,
        base_dir=tmp_path,
    )
    assert len(mixed.samples_m) == count  # 300 > 24 * 3
    np.testing.assert_allclose(
        mixed.samples_m, 1e-6 * xf + 1e-6 * np.sin(2 * np.pi * xf / 0.2), rtol=0, atol=1e-20
    )

    # wheel: a flat on a polygonal wheel
    flat = {"kind": "flat", "length_m": 0.05, "depth_m": 1e-4}
    lobes = {"kind": "harmonic", "order": 2, "amplitude_m": 1e-5}
    wheel = wheel_profile([flat, lobes], WHEEL_RADIUS_M)
    s = np.arange(len(wheel.samples_m)) * wheel.spacing_m
    np.testing.assert_allclose(
        wheel.samples_m,
        wheel_profile([flat], WHEEL_RADIUS_M).samples_m + 1e-5 * np.cos(2 * s / WHEEL_RADIUS_M),
        rtol=0,
        atol=1e-18,
    )


def test_no_entries_is_the_zero_profile():
    rail = rail_profile([], RING_M)
    assert rail.samples_m.tolist() == [0.0] and rail.period_m == RING_M
    assert rail.at([0.0, 17.3]).tolist() == [0.0, 0.0]
    wheel = wheel_profile(None, WHEEL_RADIUS_M)
    assert wheel.samples_m.tolist() == [0.0]
    assert wheel.period_m == pytest.approx(2 * math.pi * WHEEL_RADIUS_M)
    case = resolve_case({"preset": "paper"})
    rail, wheel = profiles_from_case(case)
    assert rail.samples_m.tolist() == [0.0] and wheel.samples_m.tolist() == [0.0]


def test_keys_are_checked_and_named():
    with pytest.raises(
        CaseError,
        match=r"^excitation\.rail\[0\]\.wavelength_m = -1\.0: "
        r"expected a finite number > 0$",
    ):
        rail_profile([{"kind": "harmonic", "wavelength_m": -1.0}], RING_M)
    with pytest.raises(CaseError, match=r"excitation\.rail\[0\]\.kind = 'sine': expected one of"):
        rail_profile([{"kind": "sine"}], RING_M)
    with pytest.raises(CaseError, match=r"excitation\.rail\[0\]\.seed = -1"):
        rail_profile([{"kind": "iso3095", "seed": -1}], RING_M)
    with pytest.raises(
        CaseError,
        match=r"excitation\.rail\[0\]\.max_wavelength_m = 0\.01: "
        r"expected a number >= .*min_wavelength_m = 0\.1",
    ):
        rail_profile(
            [{"kind": "iso3095", "min_wavelength_m": 0.1, "max_wavelength_m": 0.01}], RING_M
        )
    with pytest.raises(CaseError, match="unknown key excitation.rail.0..colour"):
        rail_profile([{"kind": "iso3095", "colour": "red"}], RING_M)
    with pytest.warns(
        ExcitationWarning,
        match=r"excitation\.rail\[0\]\.seed is not used by "
        r"kind 'harmonic'",
    ):
        quiet(rail_profile, [{"kind": "harmonic", "seed": 2}], RING_M)
    # the case loader takes the keys this module adds
    case = resolve_case(
        {
            "preset": "paper",
            "excitation": {
                "rail": [
                    {
                        "kind": "iso3095",
                        "min_wavelength_m": 0.01,
                        "max_wavelength_m": 0.1,
                        "components_per_band": 2,
                    }
                ],
                "wheel": [{"kind": "flat", "length_m": 0.04, "depth_m": 1e-4, "position_m": 0.5}],
            },
        }
    )
    rail, wheel = profiles_from_case(case)
    assert len(rail.components) == 2 * 11  # 100 ... 10 mm
    assert np.argmin(wheel.samples_m) * wheel.spacing_m == pytest.approx(0.5, abs=wheel.spacing_m)


@pytest.mark.parametrize(
    "entry",
    [
        {"wavelength_m": 0.05, "amplitude_m": 1e-6},  # a harmonic's keys
        {"path": "rough.csv"},  # a file's: without its kind it would be read as nothing
        {},
    ],
)
def test_a_rail_entry_without_its_kind_is_refused_when_the_case_is_read(entry):
    # a profile's keys mean nothing without its kind: the case check names the key and the
    # kinds, before any model is built (and rail_profile, called directly, says the same)
    message = (
        r"^excitation\.rail\[0\]\.kind is missing: give kind = one of "
        r"'harmonic', 'iso3095', 'file'$"
    )
    with pytest.raises(CaseError, match=message):
        resolve_case({"excitation": {"rail": [entry]}})
    with pytest.raises(CaseError, match=message):
        rail_profile([entry], RING_M)


def test_an_entry_s_kind_is_checked_when_the_case_is_read():
    with pytest.raises(
        CaseError,
        match=r"^excitation\.rail\[1\]\.kind = 'sine': expected one of "
        r"'harmonic', 'iso3095', 'file'$",
    ):
        resolve_case({"excitation": {"rail": [{"kind": "iso3095"}, {"kind": "sine"}]}})
    with pytest.raises(
        CaseError,
        match=r"^excitation\.wheel\[0\]\.kind = 'dent': expected one of "
        r"'flat', 'harmonic', 'file'$",
    ):
        resolve_case({"excitation": {"wheel": [{"kind": "dent"}]}})
    # a wheel entry keeps its documented default: without a kind it is a flat
    case = resolve_case({"excitation": {"wheel": [{"depth_m": 1e-4}]}})
    _, wheel = profiles_from_case(case)
    assert wheel.samples_m.min() < 0.0


def test_the_case_check_and_the_profiles_know_the_same_kinds():
    from railcyc.case.schema import ENTRY_KINDS
    from railcyc.model.excitation import rail, wheel

    assert ENTRY_KINDS[("excitation", "rail")][0] == tuple(rail._RAIL_KEYS)
    assert ENTRY_KINDS[("excitation", "wheel")][0] == tuple(wheel._WHEEL_KEYS)
