"""Thesis numbers of the derived quantities (thesis tables 3.1-3.5) and input validation."""

import dataclasses
import math

import pytest

from gyro_env import SystemParams, scenario


def test_pile_and_cmg_numbers_match_thesis():
    p = SystemParams(water=False, cmg=False)
    assert p.pile_mass_kg == pytest.approx(9.40e5, rel=5e-3)
    assert p.pile_inertia_kgm2 == pytest.approx(5.09e8, rel=5e-3)
    s = scenario(p, wire_length_m=75.0)
    assert s.static_stretch_m == pytest.approx(0.25, abs=0.005)
    assert s.z_eq == pytest.approx(-115.25, abs=0.01)
    assert s.cg_from_top_m == pytest.approx(40.0)
    assert SystemParams().cmg_max_moment_Nm == pytest.approx(1157.8e3, rel=1e-4)


def test_hydrodynamic_masses_at_15m():
    s = scenario(SystemParams(), submergence_m=15.0)
    assert s.m_x == pytest.approx(2.5e6, rel=0.02)          # thesis 3.142 text
    assert s.submergence_m == 15.0
    # consistency: submergence <-> wire length round trip, buoyancy-corrected stretch
    s2 = scenario(SystemParams(), wire_length_m=s.wire_length_m)
    assert s2.submergence_m == pytest.approx(15.0, abs=1e-9)
    p = s.params
    weight = (p.pile_mass_kg + p.cmg_mass_kg) * p.gravity
    assert p.wire_stiffness * s.static_stretch_m + s.buoyancy_N == pytest.approx(weight)
    assert s.static_stretch_m < weight / p.wire_stiffness       # buoyancy relieves the wire


def test_masses_grow_and_cg_moves_down_with_submergence():
    subs = [0.0, 5.0, 15.0, 30.0]
    sc = [scenario(SystemParams(), submergence_m=d) for d in subs]
    assert all(a.m_x < b.m_x for a, b in zip(sc, sc[1:]))
    # the water mass sits low on the pile: the reference point lies below the dry one
    assert all(s.cg_from_top_m > sc[0].cg_from_top_m + 5.0 for s in sc[1:])
    # ... and at the centroid of the horizontal masses
    for s in sc[1:]:
        l_w = s.params.pile_length_m - s.submergence_m / 2
        m = s.params.pile_mass_kg * 40.0 + (s.trapped_mass_kg + s.added_mass_kg) * l_w
        assert s.cg_from_top_m == pytest.approx(m / s.m_x)
    assert sc[0].added_mass_kg == 0.0 and sc[0].m_x == sc[0].m_z
    assert all(s.m_z == sc[0].m_z for s in sc)


def test_thesis_cases_expressible():
    for water in (False, True):
        for kg in (0.0, 10e6):
            p = dataclasses.replace(SystemParams(), water=water, cmg=water, gripper_stiffness=kg)
            if water:
                for d in (0.0, 15.0, 30.0):
                    scenario(p, submergence_m=d)
            else:
                scenario(p, wire_length_m=75.0)


@pytest.mark.parametrize("field,value,match", [
    ("pile_length_m", -1.0, "pile_length_m"),
    ("pile_diameter_m", float("nan"), "pile_diameter_m"),
    ("pile_wall_m", 4.0, "pile_wall_m"),
    ("pile_wall_m", 5.0, "pile_wall_m"),
    ("wire_stiffness", 0.0, "wire_stiffness"),
    ("gripper_stiffness", -1.0, "gripper_stiffness"),
    ("cmg_inner_radius_m", 1.5, "cmg_inner_radius_m"),
    ("spin_rpm", -10.0, "spin_rpm"),
    ("nutation_rate_limit", 0.0, "nutation_rate_limit"),
    ("water", 1, "water"),
])
def test_bad_parameters_raise_naming_the_parameter(field, value, match):
    with pytest.raises(ValueError, match=match) as e:
        dataclasses.replace(SystemParams(), **{field: value})
    assert "must" in str(e.value)


@pytest.mark.parametrize("kw,match", [
    ({"submergence_m": -1.0}, r"submergence_m must be a number in \[0, 40\]"),
    ({"submergence_m": 41.0}, r"\[0, 40\].*max_submergence_m"),    # the sea bed, 40 m
    ({"submergence_m": 81.0}, "submergence_m"),
    ({"submergence_m": math.nan}, "submergence_m"),
    ({"wire_length_m": 10.0}, "wire_length_m"),
    ({"wire_length_m": 150.0}, "wire_length_m"),
    ({"wire_length_m": -3.0}, "wire_length_m"),
])
def test_bad_scenarios_raise(kw, match):
    with pytest.raises(ValueError, match=match):
        scenario(SystemParams(), **kw)


def test_max_submergence_is_the_least_of_length_water_depth_and_gripper():
    from gyro_env.params import GRIPPER_CLEARANCE_M, max_submergence_m
    p = SystemParams()
    assert max_submergence_m(p) == 40.0                           # the water depth
    deep = dataclasses.replace(p, water_depth_m=200.0)
    top = p.gripper_depth_below_tip_m - GRIPPER_CLEARANCE_M + p.pile_length_m - p.crane_height_m
    assert max_submergence_m(deep) == pytest.approx(top) == pytest.approx(69.5)
    scenario(deep, submergence_m=69.4)                            # just inside: fine
    with pytest.raises(ValueError, match="max_submergence_m"):
        scenario(deep, submergence_m=69.6)
    with pytest.raises(ValueError, match="no depth to lower"):
        dataclasses.replace(p, pile_length_m=9.0)                 # top at the gripper at once


def test_submergence_in_air_is_an_error():
    with pytest.raises(ValueError, match="submergence_m"):
        scenario(SystemParams(water=False), submergence_m=10.0)
