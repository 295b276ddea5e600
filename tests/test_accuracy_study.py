"""The accuracy study to a referee's standard: the paper's a1 criterion read
as the paper reads it, chance-corrected agreement of the maps with intervals
from a spatial block bootstrap."""

import numpy as np
import pytest

from gearsun.study.optimize_a1 import (
    A1Fit,
    fit_omega1,
    paper_eq12,
    paper_eq12_a1_below,
    paper_eq12_distance,
)

# -- the paper's a1 criterion -------------------------------------------------------


def test_the_absolute_criterion_gives_the_papers_own_numbers():
    # "1 %" and "0.1 %" as 0.01 and 0.001 in omega below the asymptote 0.467
    assert paper_eq12_a1_below(0.01) == pytest.approx(684.4, abs=0.05)
    assert paper_eq12_a1_below(0.001) == pytest.approx(6979, abs=0.5)
    assert paper_eq12_distance(685.0) == pytest.approx(0.01, abs=1e-5)
    assert paper_eq12_distance(6980.0) == pytest.approx(0.001, abs=1e-6)
    a = np.geomspace(30, 400, 12)
    fit = fit_omega1(a, paper_eq12(a))
    assert fit.a1_below(0.01)[0] == pytest.approx(paper_eq12_a1_below(0.01), rel=1e-6)
    assert fit.a1_below(0.001)[0] == pytest.approx(paper_eq12_a1_below(0.001), rel=1e-6)
    # the relative reading is the other number: 99 r / q
    assert fit.a1_below(0.01, absolute=False)[0] == pytest.approx(99 * 5.451 / 0.364, rel=1e-6)


def test_the_criterions_error_propagates_the_full_covariance():
    rng = np.random.default_rng(7)
    a = np.geomspace(30, 400, 14)
    fit = fit_omega1(a, paper_eq12(a) + rng.normal(0, 0.004, a.size))
    cov = np.asarray(fit.covariance)
    assert abs(cov[0, 1]) > 0.3 * np.sqrt(cov[0, 0] * cov[1, 1])  # asymptote and half are correlated
    draws = rng.multivariate_normal([fit.asymptote, fit.half], cov, 200_000)
    for d, absolute in ((0.01, True), (0.001, True), (0.01, False)):
        err = fit.a1_below(d, absolute=absolute)[1]
        sampled = draws[:, 1] * ((draws[:, 0] - d) / d if absolute else (1 - d) / d)
        assert err == pytest.approx(sampled.std(), rel=0.03)  # first order, small errors
    # without the covariance the diagonal is used, which the correlation makes wrong here
    diag = A1Fit(fit.a1, fit.omega1, fit.asymptote, fit.asymptote_err, fit.half, fit.half_err)
    assert abs(diag.a1_below(0.01)[1] - fit.a1_below(0.01)[1]) > 0.05 * fit.a1_below(0.01)[1]


def test_both_criteria_in_the_fits_json():
    a = np.geomspace(30, 400, 12)
    d = fit_omega1(a, paper_eq12(a)).to_dict()
    assert d["a1_1pct"] == pytest.approx(684.42, abs=0.01) and d["a1_01pct"] == pytest.approx(6979, abs=0.5)
    assert d["a1_1pct_relative"] == pytest.approx(1482.5, rel=1e-3)
    assert {"a1_1pct_err", "a1_01pct_err", "a1_1pct_relative_err", "covariance"} <= set(d)
