"""Morison loads: strip integration against closed forms, drag direction, diffraction."""

import math

import numpy as np
import pytest

from gyro_env import SystemParams, scenario
from gyro_env.sea import waves
from gyro_env.physics.hydro import HydroConfig, morison_loads, strips


def _closed_form_inertia_amplitude(p, d_sub, wave):
    k, w, a, h = wave.k[0], wave.omega[0], wave.amplitude[0], wave.depth
    integral = (math.sinh(k * h) - math.sinh(k * (h - d_sub))) / (k * math.sinh(k * h))
    return p.water_density * 2.0 * math.pi * p.pile_diameter_m ** 2 / 4 * a * w ** 2 * integral


@pytest.mark.parametrize("period", [5.0, 8.0])
def test_strip_integrated_inertia_force_matches_closed_form(period):
    p = SystemParams()
    scn = scenario(p, submergence_m=15.0)
    st = strips(scn, HydroConfig(drag_coefficient=0.0))
    wave = waves.regular_wave(0.2, period, depth=p.water_depth_m)
    _, u, a = wave.tables(0.0, period / 400, 400, st.depth_m)
    fx = np.array([morison_loads(0.0, 0.0, 0.0, scn.cg_from_top_m, u[i], a[i], st.s_m,
                                 st.inertia_coef, st.drag_coef)[0] for i in range(400)])
    assert np.abs(fx).max() == pytest.approx(_closed_form_inertia_amplitude(p, 15.0, wave), rel=0.01)


def test_strip_count_convergence():
    p = SystemParams()
    scn = scenario(p, submergence_m=30.0)
    wave = waves.regular_wave(0.2, 5.0, depth=p.water_depth_m)
    exact = _closed_form_inertia_amplitude(p, 30.0, wave)
    errs = []
    for n in (3, 5, 12):
        st = strips(scn, HydroConfig(n_strips=n, drag_coefficient=0.0))
        _, u, a = wave.tables(0.0, 5.0 / 400, 400, st.depth_m)
        fx = max(abs(morison_loads(0, 0, 0, scn.cg_from_top_m, u[i], a[i], st.s_m,
                                   st.inertia_coef, st.drag_coef)[0]) for i in range(400))
        errs.append(abs(fx / exact - 1))
    assert errs[2] < 1e-6 < 1e-3 < errs[0]
    assert errs[0] > errs[1] > errs[2]


def test_drag_opposes_relative_velocity():
    scn = scenario(SystemParams(), submergence_m=15.0)
    st = strips(scn, HydroConfig(inertia_coefficient=0.0))
    zero = np.zeros(st.s_m.size)
    for v in (-0.5, 0.3):
        qx, qt = morison_loads(v, 0.0, 0.0, scn.cg_from_top_m, zero, zero, st.s_m,
                               st.inertia_coef, st.drag_coef)
        assert np.sign(qx) == -np.sign(v)
        assert qx == pytest.approx(-np.sign(v) * v * v * st.drag_coef.sum())
    qx, _ = morison_loads(0.0, 0.0, 0.0, scn.cg_from_top_m, zero + 0.4, zero, st.s_m,
                          st.inertia_coef, st.drag_coef)
    assert qx > 0                                          # water moving +x pushes +x


def test_moment_lever_is_below_the_reference_point():
    scn = scenario(SystemParams(), submergence_m=15.0)
    st = strips(scn)
    one = np.ones(st.s_m.size)
    qx, qt = morison_loads(0, 0, 0, scn.cg_from_top_m, 0 * one, one, st.s_m, st.inertia_coef,
                           st.drag_coef)
    lever = qt / qx
    assert lever == pytest.approx(scn.params.pile_length_m - 7.5 - scn.cg_from_top_m, rel=1e-9)


def test_maccamy_fuchs_reduces_short_wave_inertia_and_vanishes_for_long_waves():
    p = SystemParams()
    st = strips(scenario(p, submergence_m=15.0))
    for period, lo, hi in ((5.0, 0.6, 0.97), (30.0, 0.999, 1.01)):
        wave = waves.regular_wave(0.2, period, depth=p.water_depth_m)
        a0 = wave.tables(0, period / 200, 200, st.depth_m)[2]
        a1 = wave.tables(0, period / 200, 200, st.depth_m, diffraction_radius=4.0)[2]
        ratio = np.abs(a1).max() / np.abs(a0).max()
        assert lo < ratio < hi


def test_no_strips_in_air():
    st = strips(scenario(SystemParams(water=False), wire_length_m=75.0))
    assert st.s_m.size == 0


def test_bad_hydro_config():
    with pytest.raises(ValueError, match="drag_coefficient"):
        HydroConfig(drag_coefficient=-1.0)
    with pytest.raises(ValueError, match="n_strips"):
        HydroConfig(n_strips=0)
