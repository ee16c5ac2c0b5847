"""One run API for both models (gyro_env.runs.whole): it must give exactly what each model's
own entry point gives, the same sea for the same seed, one vocabulary of series names, and
clear errors for what a model cannot do."""

import numpy as np
import pytest

from gyro_env import make_plant
from gyro_env.control.linear import ring_pd_gains
from gyro_env.physics.plant3d import make_plant3d
from gyro_env.runs import simulation, simulation3d
from gyro_env.runs.simulation import LoopController
from gyro_env.runs.whole import SERIES, Sea, run, run_batch

DURATION = 60.0


@pytest.fixture(scope="module")
def plants():
    return make_plant(submergence_m=15.0), make_plant3d(submergence_m=15.0)


@pytest.fixture(scope="module")
def both(plants):
    p2, p3 = plants
    sea = Sea(hs=2.0, tp=6.5, seed=7)
    return run_batch([p2, p3, p2], [sea, sea, sea], controllers=["pd", "pd", None],
                     duration_s=DURATION)


def test_a_2d_run_is_the_models_own_run(plants, both):
    """Breaks if the API re-implements a run (a different PD tuning, default or seed use)."""
    p2, _ = plants
    own = simulation.run(p2, hs=2.0, tp=6.5, seed=7, duration_s=DURATION,
                         controller=LoopController.thesis_pd(p2.params, 15.0))
    for name in own.series:
        np.testing.assert_array_equal(both[0][name], own[name])
    free = simulation.run(p2, hs=2.0, tp=6.5, seed=7, duration_s=DURATION)
    np.testing.assert_array_equal(both[2]["wire_angle_deg"], free["wire_angle_deg"])


def test_a_3d_run_is_the_models_own_run(plants, both):
    _, p3 = plants
    own = simulation3d.run3d(p3, simulation3d.Sea3D(hs=2.0, tp=6.5, seed=7), duration_s=DURATION,
                             pd_gains=ring_pd_gains(p3))
    for name in own.series:
        np.testing.assert_array_equal(both[1].series[name], own.series[name])


def test_the_same_seed_is_the_same_sea_in_both_models(both):
    """The long-crested 3-D sea at heading 0 is the 2-D sea: the elevation at the pile agrees
    at the 3-D run's control steps (a directions stream mixed into the train breaks it)."""
    r2, r3 = both[0], both[1]
    k = int(round(r3.dt / r2.dt))
    e2, e3 = r2["surface_elevation_m"][::k], r3["surface_elevation_m"]
    n = min(e2.size, e3.size)
    assert n > 500
    np.testing.assert_allclose(e3[:n], e2[:n], atol=1e-9)


def test_one_vocabulary_of_series(both):
    """Every shared name reads the same quantity in both results (the 3-D run's own names
    too); a 3-D alias pointing at the wrong series would show as a mismatch in size or sign."""
    r2, r3 = both[0], both[1]
    for shared, own in SERIES.items():
        assert r2[shared] is r2.series[shared]
        assert r3[shared] is r3.series[own]
        assert r3.mpm(shared, 10.0) == r3.mpm(own, 10.0)
    # the same physical quantity, the same order of size (tension: the pile's weight)
    assert r3.mpm("wire_tension_kN", 10.0) == pytest.approx(r2.mpm("wire_tension_kN", 10.0), rel=0.05)


def test_what_a_model_cannot_do_is_refused_in_one_line(plants):
    p2, p3 = plants
    with pytest.raises(ValueError, match="2-D pile sees a long-crested sea"):
        run(p2, Sea(hs=2.0, tp=6.5, spreading_s=8.0), duration_s=10.0)
    with pytest.raises(TypeError, match="controller for the 2-D pile"):
        run(p2, Sea(hs=2.0, tp=6.5), controller=(1.0, 2.0), duration_s=10.0)
    with pytest.raises(TypeError, match="controller for the 3-D pile"):
        run(p3, Sea(hs=2.0, tp=6.5), controller=LoopController(), duration_s=10.0)
    for gains in (5.0, (1.0, 2.0, 3.0), (float("nan"), 1.0), {"kp": 1.0}):
        with pytest.raises(ValueError, match="pd_gains: finite"):
            run(p3, Sea(hs=2.0, tp=6.5), controller=gains, duration_s=10.0)
    with pytest.raises(TypeError, match="must be a Plant"):
        run(object(), Sea(hs=2.0, tp=6.5), duration_s=10.0)
    with pytest.raises(TypeError, match="seas must be"):
        run(p2, (2.0, 6.5), duration_s=10.0)
    with pytest.raises(ValueError, match="one sea and one controller per plant"):
        run_batch([p2, p2], [Sea(hs=2.0, tp=6.5)])
    with pytest.raises(ValueError, match="hs"):
        Sea(hs=-1.0, tp=6.5)
    with pytest.raises(ValueError):
        Sea(hs=2.0, tp=6.5, spectrum="no-such-spectrum")
