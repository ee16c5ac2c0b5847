"""The gimbal's end stops hold on both sides, for every stop angle, in both models.

The projection after each RK4 step puts a gimbal that passed a stop at ``pi/2 + stop``
exactly; ``phi - pi/2`` then rounds a few 1e-16 to either side of ``stop``. With an exact
comparison the acceleration was left free inside the next step on the side where it rounds
below (the upper stop at 50, 55 and 60 deg; 30 deg on both): the stop leaked."""

import math

import numpy as np
import pytest

from gyro_env.physics.dynamics import HALF_PI, CMGConfig, equilibrium_state, make_plant, rhs
from gyro_env.physics.model3d import (equilibrium_state3d, rhs3d)
from gyro_env.physics.plant3d import (CONFIGURATIONS, make_plant3d)
from gyro_env.control.linear import ring_pd_gains
from gyro_env.runs.simulation3d import Sea3D, run3d

STOPS_DEG = [30, 35, 40, 45, 50, 55, 60, 65, 70, 75, 80, 85, 90]


@pytest.mark.parametrize("model", ["nonlinear", "linear"])
@pytest.mark.parametrize("stop_deg", STOPS_DEG)
def test_the_2d_gimbal_is_held_at_both_stops(stop_deg, model):
    plant = make_plant(cmg=CMGConfig(model=model, mode="active", end_stop_deg=stop_deg),
                       submergence_m=15.0)
    stop = math.radians(stop_deg)
    out = np.empty(8)
    for side in (1.0, -1.0):
        s = equilibrium_state(plant)
        s[3] = HALF_PI + side * stop                  # as project_limits leaves it
        s[7] = 0.0
        s[6] = -side * 0.01                           # the pile's rate pushes it outwards too
        rhs(s, plant.vector, 0.0, 0.0, 0.0, side * 1e6, out)
        assert out[7] == 0.0, (side, out[7])
        rhs(s, plant.vector, 0.0, 0.0, 0.0, -side * 1e6, out)
        assert out[7] * side < 0.0                    # and free to leave the stop


@pytest.mark.parametrize("configuration", list(CONFIGURATIONS))
@pytest.mark.parametrize("stop_deg", STOPS_DEG)
def test_the_3d_gimbals_are_held_at_both_stops(stop_deg, configuration):
    plant = make_plant3d(configuration=configuration, mode="active", end_stop_deg=stop_deg)
    stop = math.radians(stop_deg)
    n = plant.nq
    nc = n - 6
    out = np.empty(2 * n)
    for side in (1.0, -1.0):
        s = equilibrium_state3d(plant)
        s[6:n] = HALF_PI + side * stop
        s[n + 6:] = 0.0
        rhs3d(s, plant.vector, np.zeros(6), np.full(nc, side * 1e6), out)
        assert np.all(out[n + 6:] == 0.0), (side, out[n + 6:])


def test_heading_0_and_180_are_one_run_rotated():
    """Long-crested waves from ahead and from behind, the thesis ring under its PD: the
    same run turned by 180 deg (in-plane wire angle negated, yaw equal). The gimbal hits its
    stops here; with a leaking stop the two split after the first hit."""
    plant = make_plant3d(configuration="single")
    gains = ring_pd_gains(plant)
    runs = [run3d(plant, Sea3D(2.5, 8.0, heading_deg=h, spreading_s=None, seed=3),
                  duration_s=900.0, pd_gains=gains) for h in (0.0, 180.0)]
    a, b = (r.series for r in runs)
    g = np.asarray(a["gimbal1_deg"])
    hit = np.max(np.abs(g - 90.0)) if g.mean() > 45.0 else np.max(np.abs(g))
    assert hit >= 59.999, f"the gimbal never reached its stop ({hit:.2f} deg): no test"
    for key, sign in (("wire_inplane_deg", -1.0), ("yaw_deg", 1.0)):
        x, y = np.asarray(a[key]), sign * np.asarray(b[key])
        scale = np.ptp(x)
        assert np.max(np.abs(x - y)) <= 1e-9 * scale, (key, np.max(np.abs(x - y)) / scale)
