"""Amplitude spectra, wavelet and STFT spectrograms (paper Figs. 5b and 6).

Frequencies are in units of the forcing frequency omega throughout (1.0 is
the mesh frequency, 0.5 its first subharmonic).
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from scipy import signal
from scipy.interpolate import CubicSpline

from gearsun import _validate
from gearsun.errors import InputError
from gearsun.params import Backlash, ModelParams
from gearsun.results import load_npz, save_npz, short_repr
from gearsun.simulate import simulate

#: Fine samples per forcing period used before resampling to the paper's n samples.
_FINE_SAMPLES = 64


def amplitude_spectrum(
    x: np.ndarray, dt: float, omega: float, window: str = "hann"
) -> tuple[np.ndarray, np.ndarray]:
    """One-sided amplitude spectrum of uniformly sampled ``x``.

    The window's coherent gain is divided out, so a cosine of amplitude A
    reads A at its frequency (within the window's scalloping loss when it
    falls between bins). Returns (frequency in units of omega, amplitude).

    Examples
    --------
    >>> dt = 2 * np.pi / 100
    >>> t = np.arange(4000) * dt  # 80 whole cycles of cos(2 t)
    >>> f, a = amplitude_spectrum(0.3 * np.cos(2.0 * t), dt, omega=1.0)
    >>> round(float(f[np.argmax(a)]), 6), round(float(a.max()), 6)
    (2.0, 0.3)
    """
    x = np.asarray(x, dtype=float)
    w = signal.get_window(window, x.size, fftbins=True)
    spec = np.fft.rfft((x - x.mean()) * w)
    amp = 2.0 * np.abs(spec) / w.sum()
    freq = np.fft.rfftfreq(x.size, dt) * 2.0 * math.pi / omega
    return freq, amp


def wavelet_bandwidth(wavelet: str) -> float:
    """Relative standard deviation in frequency of a PyWavelets complex Morlet
    ``cmorB-C`` (its Fourier transform is a Gaussian exp(-pi^2 B (f - C)^2)):
    1 / (pi C sqrt(2 B)); 0.15 for other wavelets.

    Examples
    --------
    >>> round(wavelet_bandwidth("cmor1.5-1.0"), 4)
    0.1838
    """
    if wavelet.startswith("cmor") and "-" in wavelet:
        try:
            b, c = (float(v) for v in wavelet[4:].split("-"))
            return 1.0 / (math.pi * c * math.sqrt(2.0 * b))
        except ValueError:
            pass
    return 0.15


def cwt_spectrogram(
    x: np.ndarray, dt: float, omega: float, freqs: np.ndarray, wavelet: str = "cmor1.5-1.0"
) -> np.ndarray:
    """|CWT|^2 of ``x`` at ``freqs`` (units of omega), shape (len(freqs), len(x)).

    Uses PyWavelets' continuous transform with a Gaussian-family wavelet
    (complex Morlet by default; ``gausN`` / ``cgauN`` work too).
    """
    import pywt

    f_abs = np.asarray(freqs, dtype=float) * omega / (2.0 * math.pi)  # cycles per unit time
    scales = pywt.central_frequency(wavelet) / (f_abs * dt)
    coefs, _ = pywt.cwt(np.asarray(x, dtype=float) - np.mean(x), scales, wavelet, sampling_period=dt)
    return np.abs(coefs) ** 2


def stft_spectrogram(
    x: np.ndarray, dt: float, omega: float, segment: int = 256, hop: int = 16
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """STFT magnitude with a Hann window (scipy.signal.ShortTimeFFT).

    Returns (times, frequencies in units of omega, |S|), |S| of shape (freqs, times).
    """
    win = signal.windows.hann(segment, sym=False)
    sft = signal.ShortTimeFFT(win, hop=hop, fs=1.0 / dt, scale_to="magnitude")
    s = np.abs(sft.stft(np.asarray(x, dtype=float) - np.mean(x)))
    times = sft.t(len(x))
    return times, sft.f * 2.0 * math.pi / omega, s


@dataclass(frozen=True)
class Spectrum:
    """Amplitude spectrum of x over a window of ``window`` forcing periods."""

    __repr__ = short_repr

    params: ModelParams
    backlash: Backlash
    frequency: np.ndarray
    amplitude: np.ndarray
    settings: dict[str, Any] = field(default_factory=dict)

    def peaks(self, n: int = 5) -> list[tuple[float, float]]:
        """The ``n`` largest local maxima as (frequency / omega, amplitude)."""
        n = _validate.count("n (peaks)", n, minimum=1)
        idx, _ = signal.find_peaks(self.amplitude)
        top = idx[np.argsort(self.amplitude[idx])[::-1][:n]]
        return [(float(self.frequency[i]), float(self.amplitude[i])) for i in sorted(top)]

    def save(self, path: str | Path) -> Path:
        """Write to an ``.npz`` file with the parameters that made it."""
        return save_npz(
            path,
            "spectrum",
            {"params": self.params.to_dict(), "backlash": self.backlash.to_dict(), "settings": self.settings},
            {"frequency": self.frequency, "amplitude": self.amplitude},
        )

    def plot(self, path: str | Path | None = None, f_max: float = 3.0, ax: Any = None) -> Any:
        """The amplitude spectrum (Fig. 5b's panel), frequency in units of omega."""
        from gearsun import plots

        return plots.spectrum_figure([self], path, f_max=f_max, ax=ax)

    @classmethod
    def load(cls, path: str | Path) -> Spectrum:
        """Read a file written by :meth:`save`."""
        meta, a = load_npz(path, "spectrum")
        return cls(
            ModelParams(**meta["params"]),
            Backlash.from_dict(meta["backlash"]),
            a["frequency"],
            a["amplitude"],
            meta["settings"],
        )


@dataclass(frozen=True)
class Spectrogram:
    """Wavelet (and STFT) time-frequency maps of x over a window."""

    __repr__ = short_repr

    params: ModelParams
    backlash: Backlash
    t: np.ndarray
    x: np.ndarray
    frequency: np.ndarray
    power: np.ndarray
    stft_t: np.ndarray
    stft_frequency: np.ndarray
    stft_magnitude: np.ndarray
    settings: dict[str, Any] = field(default_factory=dict)

    _ARRAYS = ("t", "x", "frequency", "power", "stft_t", "stft_frequency", "stft_magnitude")

    def active_band(self, fraction: float = 0.1) -> tuple[float, float]:
        """The frequency range (units of omega) whose time-averaged power exceeds
        ``fraction`` of the largest (how the paper describes Fig. 6's activity).

        The power is averaged over time inside the cone of influence
        (:meth:`mean_power`)."""
        mean = self.mean_power()
        on = self.frequency[mean >= fraction * np.nanmax(mean)]
        return float(on.min()), float(on.max())

    def mean_power(self) -> np.ndarray:
        """Time-averaged wavelet power at each frequency, inside the cone of
        influence: only the times more than one period of the frequency away
        from the window's ends, where the wavelet reaches outside the data."""
        T = self.params.period
        mean = np.full(self.frequency.size, np.nan)
        for i, f in enumerate(self.frequency):
            edge = T / f  # one period of this frequency
            inside = (self.t - self.t[0] > edge) & (self.t[-1] - self.t > edge)
            if inside.any():
                mean[i] = self.power[i, inside].mean()
        return mean

    def line_leakage(self, harmonics: int = 4) -> np.ndarray:
        """Time-averaged wavelet power that the response's periodic part alone
        (its components at omega, 2 omega, ..., ``harmonics`` omega, fitted to
        x by least squares) spreads to each frequency: what the forcing lines
        leak into their neighbourhood through the wavelet's bandwidth."""
        w = self.params.omega
        cols = [np.ones_like(self.t)]
        for k in range(1, harmonics + 1):
            cols += [np.cos(k * w * self.t), np.sin(k * w * self.t)]
        basis = np.column_stack(cols)
        coef = np.linalg.lstsq(basis, self.x, rcond=None)[0]
        lines = basis[:, 1:] @ coef[1:]
        dt = float(self.t[1] - self.t[0])
        power = cwt_spectrogram(lines, dt, w, self.frequency, self.settings["wavelet"])
        return dataclasses.replace(self, power=power).mean_power()

    def harmonic_band(
        self, fraction: float = 0.25, leak_factor: float = 2.0, edge_octaves: float = 0.5
    ) -> tuple[float, float]:
        """The band (units of omega) where the response's own harmonics are
        active, as the paper's text reads Fig. 6: of the time-averaged power
        below the forcing line, the frequencies where it exceeds
        ``leak_factor`` times what the forcing lines alone leak there
        (:meth:`line_leakage`, so the lines are left out by their measured
        spread, not by a fixed width that would cap the band), ``edge_octaves``
        at each end of the grid left out; the band runs from the lowest to the
        highest of those whose power is above ``fraction`` of the largest
        (0.25: half the largest amplitude, the power being its square)."""
        f = self.frequency
        mean = self.mean_power()
        leak = self.line_leakage()
        lo_edge, hi_edge = f.min() * 2**edge_octaves, f.max() / 2**edge_octaves
        keep = (mean > leak_factor * leak) & (f >= lo_edge) & (f <= hi_edge) & (f < 1.0) & np.isfinite(mean)
        if not keep.any():
            return (math.nan, math.nan)
        on = keep & (mean >= fraction * np.nanmax(np.where(keep, mean, np.nan)))
        return float(f[on].min()), float(f[on].max())

    def save(self, path: str | Path) -> Path:
        """Write to an ``.npz`` file with the parameters that made it."""
        return save_npz(
            path,
            "spectrogram",
            {"params": self.params.to_dict(), "backlash": self.backlash.to_dict(), "settings": self.settings},
            {k: getattr(self, k) for k in self._ARRAYS},
        )

    @classmethod
    def load(cls, path: str | Path) -> Spectrogram:
        """Read a file written by :meth:`save`."""
        meta, a = load_npz(path, "spectrogram")
        return cls(
            ModelParams(**meta["params"]),
            Backlash.from_dict(meta["backlash"]),
            settings=meta["settings"],
            **a,
        )

    def plot(self, path: str | Path | None = None) -> Any:
        """Wavelet map beside the STFT spectrogram (Fig. 6)."""
        from gearsun import plots

        return plots.spectrogram_figure(self, path)


def _window_samples(
    params: ModelParams, backlash: Backlash, transient: int, window: int, rtol: float, atol: float
) -> tuple[np.ndarray, np.ndarray]:
    traj = simulate(
        params,
        backlash,
        periods=window,
        samples_per_period=_FINE_SAMPLES,
        transient=transient,
        rtol=rtol,
        atol=atol,
        extrema=False,
        kinks=False,
    )
    return traj.t, traj.x


def spectrum(
    params: ModelParams,
    backlash: Backlash,
    window: int = 350,
    transient: int = 200,
    samples_per_period: int = 64,
    window_fn: str = "hann",
    rtol: float = 1e-9,
    atol: float = 1e-11,
) -> Spectrum:
    """Amplitude-frequency spectrum of x over ``window`` forcing periods (paper: 350).

    Examples
    --------
    >>> s = spectrum(ModelParams.paper().replace(omega=0.5), Backlash.deadzone(), window=50)
    >>> round(s.peaks(1)[0][0], 2)  # the forced response at the mesh frequency
    1.0
    """
    window = _validate.count("window", window, minimum=2)
    transient = _validate.count("transient", transient, minimum=0)
    spp = _validate.count("samples_per_period", samples_per_period, minimum=4, maximum=10**4)
    try:
        signal.get_window(window_fn, 8)
    except ValueError as exc:
        raise InputError(f"window_fn: {exc}") from None
    traj = simulate(
        params,
        backlash,
        periods=window,
        samples_per_period=spp,
        transient=transient,
        rtol=rtol,
        atol=atol,
        extrema=False,
        kinks=False,
    )
    x = traj.x[:-1]  # whole periods: the last sample starts the next one
    freq, amp = amplitude_spectrum(x, params.period / spp, params.omega, window_fn)
    settings = {
        "window": window,
        "transient": transient,
        "samples_per_period": spp,
        "window_fn": window_fn,
        "rtol": rtol,
        "atol": atol,
    }
    return Spectrum(params, backlash, freq, amp, settings)


def spectrogram(
    params: ModelParams,
    backlash: Backlash,
    window: int = 400,
    n: int = 2**11,
    transient: int = 200,
    wavelet: str = "cmor1.5-1.0",
    f_min: float = 0.01,
    f_max: float | None = None,
    n_freqs: int = 160,
    rtol: float = 1e-9,
    atol: float = 1e-11,
) -> Spectrogram:
    """Wavelet and STFT spectrograms of x: ``n`` samples (paper: 2^11) over
    ``window`` forcing periods (paper: 400), frequencies in units of omega.

    The solution is integrated at 64 samples per period and resampled to the
    n uniform samples by a cubic spline.
    """
    return spectrogram_windows(
        params, backlash, 1, window, n, transient, wavelet, f_min, f_max, n_freqs, rtol, atol
    )[0]


def spectrogram_windows(
    params: ModelParams,
    backlash: Backlash,
    windows: int,
    window: int = 400,
    n: int = 2**11,
    transient: int = 200,
    wavelet: str = "cmor1.5-1.0",
    f_min: float = 0.01,
    f_max: float | None = None,
    n_freqs: int = 160,
    rtol: float = 1e-9,
    atol: float = 1e-11,
) -> list[Spectrogram]:
    """The spectrograms (as :func:`spectrogram` makes them) of ``windows``
    consecutive windows of ``window`` periods of one run after ``transient``:
    the motion goes on from one window to the next, it is not restarted."""
    windows = _validate.count("windows", windows, minimum=1, maximum=100)
    window = _validate.count("window", window, minimum=2)
    n = _validate.count("n", n, minimum=64, maximum=2**22)
    n_freqs = _validate.count("n_freqs", n_freqs, minimum=2, maximum=4096)
    transient = _validate.count("transient", transient, minimum=0)
    import pywt

    try:
        pywt.ContinuousWavelet(wavelet)
    except ValueError:
        raise InputError(
            f"wavelet must be a continuous PyWavelets wavelet (e.g. cmor1.5-1.0, gaus1, "
            f"cgau2), got {wavelet!r}"
        ) from None
    t_all, x_all = _window_samples(params, backlash, transient, windows * window, rtol, atol)
    per = window * _FINE_SAMPLES
    out = []
    for k in range(windows):
        sl = slice(k * per, (k + 1) * per + 1)
        settings = {"window": window, "transient": transient + k * window, "rtol": rtol, "atol": atol}
        out.append(
            _spectrogram_of(
                params, backlash, t_all[sl], x_all[sl], n, wavelet, f_min, f_max, n_freqs, settings
            )
        )
    return out


def _spectrogram_of(
    params: ModelParams,
    backlash: Backlash,
    t_fine: np.ndarray,
    x_fine: np.ndarray,
    n: int,
    wavelet: str,
    f_min: float,
    f_max: float | None,
    n_freqs: int,
    settings: dict[str, Any],
) -> Spectrogram:
    """The spectrograms of one window of samples (64 a period), resampled to n."""
    t = np.linspace(t_fine[0], t_fine[-1], n, endpoint=False)
    x = CubicSpline(t_fine, x_fine)(t)
    dt = t[1] - t[0]
    nyquist = math.pi / dt / params.omega  # in units of omega
    f_max = nyquist if f_max is None else _validate.real("f_max", f_max, minimum=0.0, strict=True)
    f_min = _validate.real("f_min", f_min, minimum=0.0, strict=True)
    if not f_min < f_max <= nyquist * (1 + 1e-12):
        raise InputError(f"need 0 < f_min < f_max <= {nyquist:.3g} (the Nyquist frequency / omega)")
    freqs = np.geomspace(f_min, f_max, n_freqs)
    power = cwt_spectrogram(x, dt, params.omega, freqs, wavelet)
    segment = min(256, n // 4)
    st_t, st_f, st_s = stft_spectrogram(x, dt, params.omega, segment=segment, hop=max(1, segment // 16))
    settings = {**settings, "n": n, "wavelet": wavelet, "stft_segment": segment}
    return Spectrogram(params, backlash, t, x, freqs, power, st_t + t[0], st_f, st_s, settings)


def harmonic_band_scatter(grams: Sequence[Spectrogram]) -> dict[str, Any]:
    """The band of the harmonics (:meth:`Spectrogram.harmonic_band`) of each of
    ``grams`` (e.g. consecutive windows of one run, :func:`spectrogram_windows`),
    and the mean and standard deviation of each edge: a chaotic motion's
    band is read from a finite-time sample."""
    if len(grams) < 2:
        raise InputError(f"a scatter needs at least two spectrograms, got {len(grams)}")
    bands = [sg.harmonic_band() for sg in grams]
    windows = len(bands)
    lo, hi = np.array(bands).T
    return {
        "bands": [list(b) for b in bands],
        "lower": float(np.nanmean(lo)),
        "lower_std": float(np.nanstd(lo, ddof=1)),
        "upper": float(np.nanmean(hi)),
        "upper_std": float(np.nanstd(hi, ddof=1)),
        "windows": windows,
    }
