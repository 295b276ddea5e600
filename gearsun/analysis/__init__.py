"""Steady-state analyses built on the solver: bifurcation and NPSI diagrams,
spectra, wavelet and STFT spectrograms, Poincaré sections and their
correlation dimension."""
