import math

import pytest

from gearsun import GearPair, InputError, ModelParams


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
