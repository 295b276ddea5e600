"""Beyond the paper's zero initial conditions: the attractors a gear can
settle on, their basins, hysteresis sweeps and maps of multistability."""
