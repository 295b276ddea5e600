import dataclasses
import math

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from gearsun import GearPair, InputError, ModelParams, Stiffness
from gearsun.excitation import TransmissionError


def test_paper_dimensionless():
    p = GearPair.paper().dimensionless()
    assert p.h == pytest.approx(0.089843, abs=1e-4)
    assert p.alpha == pytest.approx(0.065010, abs=1e-4)
    assert p.f_av == pytest.approx(0.024985, abs=1e-4)
    assert p.f_e == pytest.approx(0.1, abs=1e-12)
    assert p.omega == 1.05
    assert ModelParams.paper() == p


def test_formulas_of_section_2_1():
    g = GearPair.paper()
    R1, R2 = 0.035, 0.2125
    m_red = g.J1 * g.J2 / (g.J2 * R1**2 + g.J1 * R2**2)
    assert g.m_red == pytest.approx(m_red)
    assert g.L_Z == pytest.approx(1e-4)
    assert g.M_N == pytest.approx(7500 / (2 * math.pi * 1450 / 60))
    assert g.omega0 == pytest.approx(math.sqrt(5.03e8 / m_red))


def test_replace_and_validation():
    p = ModelParams.paper()
    assert p.replace(omega=0.5).omega == 0.5
    with pytest.raises(InputError, match="omega"):
        p.replace(omega=0.0)
    with pytest.raises(InputError, match="h"):
        p.replace(h=-1.0)
    with pytest.raises(InputError, match="f_e"):
        p.replace(f_e=float("nan"))
    with pytest.raises(InputError, match="unknown"):
        p.replace(gamma=1.0)


_BASES = [
    ModelParams.paper(),
    ModelParams.paper().replace(stiffness=Stiffness.rectangular(1.6, 1.4)),
    ModelParams.paper().replace(error=TransmissionError.harmonics([(0.1, 0.0), (0.02, 0.5)])),
]
_NUMBERS = (
    st.floats(allow_nan=True, allow_infinity=True)
    | st.sampled_from([0.0, -1e-9, 1e-3, 0.5, 1.05, 2.0, 50.0, -0.1])
    | st.integers(-3, 3)
    | st.sampled_from([True, "1.0", None])
)


@settings(max_examples=400, deadline=None)
@given(
    base=st.sampled_from(_BASES),
    changes=st.dictionaries(st.sampled_from(["h", "alpha", "f_av", "f_e", "omega"]), _NUMBERS, max_size=3),
)
def test_replacing_numbers_equals_building_the_model_anew(base, changes):
    # replace() of numbers alone copies the validated model and checks only
    # the new numbers: it must give what the full constructor gives, or the
    # same error
    try:
        want = dataclasses.replace(base, **changes)
    except InputError as exc:
        with pytest.raises(InputError) as got:
            base.replace(**changes)
        assert str(got.value) == str(exc)
        return
    got = base.replace(**changes)
    assert got == want and type(got.omega) is float
    assert [type(getattr(got, n)) for n in ("h", "alpha", "f_av", "f_e", "omega")] == [float] * 5


def test_toml(tmp_path):
    f = tmp_path / "gear.toml"
    f.write_text("[gear]\nmodule = 0.004\nz1 = 20\n")
    g = GearPair.from_toml(f)
    assert g.module == 0.004 and g.z1 == 20 and g.z2 == 85
    f.write_text("modul = 0.004\n")
    with pytest.raises(InputError, match="modul"):
        GearPair.from_toml(f)
    f.write_text("module = \n")
    with pytest.raises(InputError, match="TOML"):
        GearPair.from_toml(f)
    with pytest.raises(InputError, match="cannot read"):
        GearPair.from_toml(tmp_path / "missing.toml")
    f.write_text("J1 = -1.0\n")
    with pytest.raises(InputError, match="J1"):
        GearPair.from_toml(f)
