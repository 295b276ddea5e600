"""Fig. 8's dimensions on the worker pool against the same calls in this process."""

from __future__ import annotations

import numpy as np

from gearsun.analysis.corrdim import compare_dimensions
from gearsun.analysis.poincare import poincare_section, sliced_wasserstein
from gearsun.params import Backlash, ModelParams
from gearsun.study.dimensions import fig8_dimensions, section_dimension
from gearsun.study.uncertainty import compare_values, kaplan_yorke_scatter

DEADZONE, LOG685 = Backlash.deadzone(), Backlash.log(685.0)
TOL = {"rtol": 1e-8, "atol": 1e-10}


def test_fig8_dimensions_on_two_workers_equal_the_calls_in_one_process():
    base, w = ModelParams.paper(), 1.4
    p = base.replace(omega=w)
    # the reference's section already computed (as Fig. 5 leaves it), the model's not
    sections = {(w, DEADZONE): section_dimension(p, DEADZONE, 600)}
    got = fig8_dimensions(
        base, (w,), DEADZONE, (LOG685,), sections, n_points=600, many_points=2000, tolerances=TOL, workers=2
    )[w]

    sec, dim, conv = section_dimension(p, LOG685, 600)
    assert np.array_equal(sections[w, LOG685][0].points, sec.points)  # the missing section added
    kept = sections[w, LOG685][1]
    assert (kept.value, kept.uncertainty, kept.fit_range) == (dim.value, dim.uncertainty, dim.fit_range)
    assert np.array_equal(kept.counts, dim.counts)
    ref_conv = sections[w, DEADZONE][2]
    assert got[DEADZONE.name] == ref_conv
    assert got[LOG685.name] == conv
    assert got["vs_685"] == compare_values(
        conv["value"], conv["uncertainty"], ref_conv["value"], ref_conv["uncertainty"]
    )
    ref_points = sections[w, DEADZONE][0].points
    again = poincare_section(p, DEADZONE, n_points=600, x0=1e-4).points
    assert got["sliced_wasserstein"] == {
        "685": sliced_wasserstein(ref_points, sec.points),
        "deadzone_again": sliced_wasserstein(ref_points, again),
    }
    assert got["kaplan_yorke"] == {m.name: kaplan_yorke_scatter(p, m, **TOL) for m in (DEADZONE, LOG685)}
    many = {m.name: poincare_section(p, m, n_points=2000).points for m in (DEADZONE, LOG685)}
    assert got["common_range"] == compare_dimensions(many, DEADZONE.name)
    assert list(got) == [
        DEADZONE.name,
        LOG685.name,
        "vs_685",
        "sliced_wasserstein",
        "kaplan_yorke",
        "common_range",
    ]
