"""Linear model against the thesis (table 3.2, §3.6, PD tuning) and against the simulator."""

import dataclasses

import numpy as np
import pytest

from gyro_env import SystemParams
from gyro_env.control.linear import (linear_model, linear_model_of, natural_frequencies, numerical_jacobian,
    tune_pd, bode)

from conftest import plant_at


@pytest.mark.parametrize("kg,periods", [(0.0, (22.0, 5.82)), (10e6, (7.00, 1.31))])
def test_table_3_2_in_air(kg, periods):
    p = SystemParams(water=False, cmg=False, gripper_stiffness=kg)
    f = natural_frequencies(p, wire_length_m=75.0)
    assert len(f) == 3                                   # two pendulum modes and heave
    assert 1.0 / f[0] == pytest.approx(periods[0], rel=0.01)
    assert 1.0 / f[1] == pytest.approx(periods[1], rel=0.01)


THESIS = SystemParams(gravity_lever="reference_point")     # the thesis' MATLAB model


def test_modes_at_15m_locked_and_spinning():
    locked = natural_frequencies(THESIS, submergence_m=15.0, mode="locked")
    spin = natural_frequencies(THESIS, submergence_m=15.0)
    assert locked[0] == pytest.approx(0.13, abs=0.005)
    assert spin[0] == pytest.approx(0.21, abs=0.01)
    assert locked[1] == pytest.approx(0.32, abs=0.02)
    assert spin[1] == pytest.approx(0.32, abs=0.025)
    assert spin[0] > locked[0]                            # the spinning CMG stiffens mode 1


def test_frequencies_fall_as_the_pile_is_lowered():
    # thesis §3.3.2: the first frequency falls, markedly after about 10 m of submergence
    f1 = [natural_frequencies(submergence_m=d, mode="locked")[0] for d in (10, 15, 20, 25, 30)]
    assert all(a > b for a, b in zip(f1, f1[1:]))
    assert f1[-1] < 0.65 * f1[1]


def test_spin_rate_raises_first_mode():
    f = [natural_frequencies(dataclasses.replace(SystemParams(), spin_rpm=r))[0]
         for r in (500, 1000, 2000, 4000)]
    assert all(a < b for a, b in zip(f, f[1:]))


def test_physical_gravity_lever_lowers_the_wet_first_mode_as_orcaflex_did():
    """The weight at the steel's centre of gravity (the default) instead of the reference
    point: the locked first mode 6 / 12 / 14 % lower at 5 / 15 / 30 m (thesis §3.3.2: OrcaFlex
    up to 12 % below its MATLAB model); in air both levers are the same point."""
    import dataclasses
    for sub, drop in ((5.0, 0.062), (15.0, 0.115), (30.0, 0.141)):
        ref = natural_frequencies(THESIS, submergence_m=sub, mode="locked")[0]
        phys = natural_frequencies(SystemParams(), submergence_m=sub, mode="locked")[0]
        assert 1 - phys / ref == pytest.approx(drop, abs=0.003)
    air = dict(water=False, cmg=False)
    np.testing.assert_allclose(
        natural_frequencies(dataclasses.replace(SystemParams(), **air), wire_length_m=75.0),
        natural_frequencies(dataclasses.replace(THESIS, **air), wire_length_m=75.0), rtol=1e-12)
    assert SystemParams().gravity_lever == "steel_cg"
    with pytest.raises(ValueError, match="gravity_lever must be one of"):
        SystemParams(gravity_lever="cg")


def test_pd_tuning_reproduces_thesis():
    r = tune_pd(THESIS, submergence_m=15.0, crossover_hz=0.3)
    assert r["plant_gain_db"] == pytest.approx(-87.8, abs=1.0)
    assert r["kp"] == pytest.approx(8.18e3, rel=0.10)
    assert r["kd"] == pytest.approx(1.30e4, rel=0.10)
    assert r["ki"] == 0.0
    assert r["phase_margin_deg"] == pytest.approx(39.8, abs=3.0)
    assert r["kd"] == pytest.approx(r["kp"] / (2 * np.pi * 0.3 / 3))


def test_pd_tuning_rejects_bad_input():
    with pytest.raises(ValueError, match="crossover_hz"):
        tune_pd(crossover_hz=-1.0)
    with pytest.raises(ValueError, match="spinning CMG"):
        tune_pd(SystemParams(cmg=False))


@pytest.mark.parametrize("model", ["nonlinear", "linear"])
@pytest.mark.parametrize("sub", [1.0, 15.0, 30.0])   # not 0: buoyancy has a kink there
def test_analytic_linearization_matches_finite_differences(model, sub):
    plant = plant_at(sub, model=model, mode="active")
    sys = linear_model_of(plant)
    a_num, b_num = numerical_jacobian(plant)
    scale = np.abs(sys.A).max(axis=1, keepdims=True)
    mask = np.abs(sys.A) > 1e-8 * scale                  # the entries that matter
    rel = np.abs(a_num - sys.A)[mask] / np.abs(sys.A)[mask]
    assert rel.max() < 1e-4
    assert np.all(np.abs(a_num - sys.A)[~mask] < 1e-6 * np.broadcast_to(scale, sys.A.shape)[~mask])
    np.testing.assert_allclose(b_num, sys.B, rtol=1e-6, atol=1e-15)


def test_linear_model_names_and_shape():
    sys = linear_model(submergence_m=15.0)
    assert sys.nstates == 8 and sys.ninputs == 4 and sys.noutputs == 8
    assert sys.input_labels == ["F_x", "F_z", "M_theta", "M_phi"]
    assert sys.state_labels[2] == "theta"


def test_bode_gain_of_gimbal_channel():
    sys = linear_model(submergence_m=15.0)
    mag, phase = bode(sys, "M_phi", "phi", np.array([0.3]))
    assert mag[0] == pytest.approx(tune_pd()["plant_gain_db"], abs=1e-6)
