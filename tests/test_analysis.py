import math
from concurrent.futures import ThreadPoolExecutor

import numpy as np
import pytest

from gearsun import (
    Backlash,
    BifurcationDiagram,
    InputError,
    ModelParams,
    PoincareSection,
    Spectrogram,
    Spectrum,
    bifurcation,
    correlation_dimension,
    npsi,
    poincare_section,
    simulate,
    spectrogram,
    spectrum,
)
from gearsun.analysis.corrdim import relative_error
from gearsun.analysis.poincare import separation_time, time_histories
from gearsun.analysis.spectra import amplitude_spectrum, cwt_spectrogram

PAPER = ModelParams.paper()
DZ = Backlash.deadzone()


@pytest.fixture(scope="module")
def diagram():
    return bifurcation(DZ, omega=[0.5, 0.7, 1.05], progress=False, workers=1)


def test_periodic_and_chaotic_diagram(diagram):
    # omega = 0.5: 1T periodic, one distinct maximum; 0.7: 2T; 1.05: chaotic
    assert diagram.npsi[0] == 1 and npsi(diagram.maxima[0]) == 1
    assert diagram.npsi[1] == 2 and diagram.stroboscopic_period(1) == 2
    assert diagram.npsi[2] > 50 and npsi(diagram.maxima[2]) > 50
    assert diagram.stroboscopic_period(0) == 1 and diagram.stroboscopic_period(2) == 0
    assert diagram.maxima[0].size >= 100 and diagram.poincare[0].shape == (100, 2)


def test_extrema_are_true_roots_of_velocity(diagram):
    # located by the solver: integrate to each extremum time and check x' and x'' there
    p = PAPER.replace(omega=1.05)
    traj = simulate(p, DZ, periods=20, transient=300, samples_per_period=0, kinks=False)
    assert np.all(np.abs(traj.extrema_v) <= 1e-9)
    maxima = traj.extrema_x[traj.extrema_is_max]
    np.testing.assert_array_equal(maxima, diagram.maxima[2][: maxima.size])


def test_executors_give_identical_diagrams(diagram):
    with ThreadPoolExecutor(2) as pool:
        other = bifurcation(DZ, omega=[0.5, 0.7, 1.05], executor=pool, progress=False, chunk_size=1)
    for a, b in zip(diagram.maxima + diagram.minima, other.maxima + other.minima, strict=True):
        np.testing.assert_array_equal(a, b)
    np.testing.assert_array_equal(diagram.npsi, other.npsi)


def test_other_parameters_and_store(tmp_path):
    sweep = {
        "parameter": "a1",
        "values": [60.0, 685.0],
        "base": PAPER.replace(omega=0.5),
        "progress": False,
        "workers": 1,
        "transient": 100,
        "record": 20,
        "store": tmp_path / "s",
    }
    d = bifurcation(Backlash.log(60.0), **sweep)
    assert d.values.tolist() == [60.0, 685.0] and d.parameter == "a1"
    again = bifurcation(Backlash.log(60.0), **sweep)  # read back from the store
    np.testing.assert_array_equal(d.maxima[1], again.maxima[1])
    f = bifurcation(
        DZ, parameter="f_e", values=[0.05, 0.1], progress=False, workers=1, transient=100, record=20
    )
    assert f.npsi.shape == (2,)
    with pytest.raises(InputError, match="a1"):
        bifurcation(DZ, parameter="a1", values=[1.0], progress=False)
    with pytest.raises(InputError, match="omega"):
        bifurcation(DZ, omega=[-1.0], progress=False)
    with pytest.raises(InputError, match="parameter"):
        bifurcation(DZ, parameter="mu", values=[0.1], progress=False)
    # any parameter of eq. (5): a damping sweep equals the runs it is made of
    hs = bifurcation(
        DZ,
        parameter="h",
        values=[0.05, 0.12],
        base=PAPER.replace(omega=0.5),
        progress=False,
        workers=1,
        transient=100,
        record=20,
    )
    for h, mx in zip(hs.values, hs.maxima, strict=True):
        tr = simulate(
            PAPER.replace(omega=0.5).replace(h=h),
            DZ,
            periods=20,
            transient=100,
            samples_per_period=0,
            rtol=1e-9,
            atol=1e-11,
            kinks=False,
        )
        np.testing.assert_allclose(mx, tr.extrema_x[tr.extrema_is_max], rtol=0, atol=0)
    with pytest.raises(InputError, match="record"):
        bifurcation(DZ, omega=[0.5], record=0, progress=False)


def test_diagram_roundtrip_and_plot(diagram, tmp_path):
    back = BifurcationDiagram.load(diagram.save(tmp_path / "b.npz"))
    for a, b in zip(diagram.maxima, back.maxima, strict=True):
        np.testing.assert_array_equal(a, b)
    np.testing.assert_array_equal(back.npsi, diagram.npsi)
    diagram.plot(tmp_path / "b.png")
    assert (tmp_path / "b.png").stat().st_size > 10000


def test_npsi_counts_distinct_values():
    assert npsi(np.array([])) == 0
    assert npsi(np.array([0.3] * 10)) == 1
    assert npsi(np.array([0.3, 0.6] * 10 + [0.3 + 1e-7])) == 2
    assert npsi(np.linspace(0, 1, 50)) == 50


def test_fft_of_known_cosine():
    dt = 0.01
    t = np.arange(20000) * dt
    omega = 1.3
    f = 0.8 * omega  # 0.8 in units of omega, placed on a bin
    n_cycles = round(f / (2 * math.pi) * t.size * dt)
    f = n_cycles * 2 * math.pi / (t.size * dt)
    x = 0.7 * np.cos(f * t + 0.4) + 2.0
    freq, amp = amplitude_spectrum(x, dt, omega)
    k = np.argmax(amp)
    assert freq[k] == pytest.approx(f / omega, rel=1e-9)
    assert amp[k] == pytest.approx(0.7, rel=1e-3)


def test_model_spectrum_peaks_at_forcing_and_roundtrip(tmp_path):
    s = spectrum(PAPER.replace(omega=0.5), DZ, window=100)
    assert s.peaks(1)[0][0] == pytest.approx(1.0, abs=0.01)
    back = Spectrum.load(s.save(tmp_path / "s.npz"))
    np.testing.assert_array_equal(back.amplitude, s.amplitude)
    with pytest.raises(InputError, match="window"):
        spectrum(PAPER, DZ, window=1)
    with pytest.raises(InputError, match="window_fn"):
        spectrum(PAPER, DZ, window=10, window_fn="nosuch")


def test_cwt_follows_a_chirp():
    dt = 0.05
    t = np.arange(8192) * dt
    f0, k = 0.2, 0.004  # cycles per unit time, and its rate
    x = np.cos(2 * math.pi * (f0 * t + 0.5 * k * t**2))
    omega = 2 * math.pi  # units of omega = cycles per unit time
    freqs = np.geomspace(0.1, 2.0, 200)
    power = cwt_spectrogram(x, dt, omega, freqs)
    inner = slice(1000, 7000)
    ridge = freqs[np.argmax(power[:, inner], axis=0)]
    inst = f0 + k * t[inner]
    assert np.max(np.abs(ridge - inst) / inst) < 0.05


def test_model_spectrogram(tmp_path):
    sg = spectrogram(PAPER.replace(omega=0.5), DZ, window=40, n=512)
    assert sg.power.shape == (160, 512)
    lo, hi = sg.active_band()
    assert lo <= 1.0 <= hi  # the forced response at the mesh frequency is active
    back = Spectrogram.load(sg.save(tmp_path / "w.npz"))
    np.testing.assert_array_equal(back.power, sg.power)
    sg.plot(tmp_path / "w.png")
    assert (tmp_path / "w.png").stat().st_size > 10000
    with pytest.raises(InputError, match="wavelet"):
        spectrogram(PAPER, DZ, window=10, n=256, wavelet="db4")
    with pytest.raises(InputError, match="f_min"):
        spectrogram(PAPER, DZ, window=10, n=256, f_min=5.0, f_max=1.0)


def test_correlation_dimension_known_sets():
    rng = np.random.default_rng(7)
    t = rng.uniform(0, 2 * np.pi, 6000)
    circle = correlation_dimension(np.c_[np.cos(t), np.sin(t)])
    assert circle.value == pytest.approx(1.0, abs=0.05)
    square = correlation_dimension(rng.uniform(0, 1, (6000, 2)))
    assert square.value == pytest.approx(2.0, abs=0.05)
    x, y = 0.1, 0.1
    pts = []
    for i in range(21000):
        x, y = 1 - 1.4 * x * x + y, 0.3 * x
        if i >= 1000:
            pts.append((x, y))
    henon = correlation_dimension(np.array(pts))
    assert henon.value == pytest.approx(1.215, abs=0.05)
    assert henon.fit_range[0] < henon.fit_range[1]
    assert relative_error(henon, henon) == 0.0
    with pytest.raises(InputError, match="points"):
        correlation_dimension(np.zeros((10, 2)))
    with pytest.raises(InputError, match="NaN"):
        correlation_dimension(np.full((100, 2), np.nan))


def test_poincare_section_of_chaos_and_plots(tmp_path):
    from gearsun import plots

    sec = poincare_section(PAPER, DZ, n_points=2000)
    dim = sec.correlation_dimension()
    assert 1.0 < dim.value < 1.6
    back = PoincareSection.load(sec.save(tmp_path / "p.npz"))
    np.testing.assert_array_equal(back.points, sec.points)
    plots.poincare_figure([sec], tmp_path / "p.png", [dim])
    dim.plot(path=tmp_path / "c.png")
    assert (tmp_path / "p.png").exists() and (tmp_path / "c.png").exists()


def test_time_histories_separate_in_chaos_not_in_periodic_motion(tmp_path):
    from gearsun import plots

    models = [DZ, Backlash.log(685.0)]
    chaotic = time_histories(PAPER.replace(omega=1.05), models, periods=200, transient=0)
    periodic = time_histories(PAPER.replace(omega=0.5), models, periods=200, transient=0)
    assert separation_time(*chaotic, tol=0.05) < math.inf
    assert separation_time(*periodic, tol=0.05) == math.inf
    plots.time_history_figure(chaotic[:1] + chaotic[1:], tmp_path / "h.png")
    assert (tmp_path / "h.png").exists()


def test_compare_sections_relative_error():
    from gearsun import compare_sections

    out = compare_sections(PAPER, [Backlash.log(6980.0)], n_points=3000)
    ref, row = out["reference"], out["models"][0]
    assert ref["model"] == "deadzone" and row["model"] == "log(a1=6980)"
    assert row["relative_error"] == pytest.approx(
        abs(row["dimension"].value - ref["dimension"].value) / ref["dimension"].value
    )
    assert row["relative_error"] < 0.1
