"""Hydrodynamic loads on the submerged pile: Morison strip integration (``docs/model.md``, Equations).

Per unit length at a strip of the submerged pile (horizontal, the waves' direction)::

    dF = rho C_M (pi D^2 / 4) du_f/dt  +  1/2 rho C_D D |u_f - v| (u_f - v)

* Inertia on the fluid acceleration only, ``C_M = 1 + C_a = 2``: the body-acceleration part
  ``-rho C_a (pi D^2/4) dv/dt`` is the added mass already in the mass matrix (``m_x``, ``I``)
  and is not counted twice. (The trapped water moves with the pile: it is in the mass matrix
  and takes no Froude-Krylov load of its own beyond the outer cylinder's.)
* Drag on the velocity of the water relative to the moving strip ``v = xdot + l cos(theta)
  thetadot`` (``l`` the strip's distance below the reference point). ``C_D = 1.0`` by default:
  DNV-RP-C205 (§6.7) gives 0.65 (smooth) to 1.05 (rough) for a circular cylinder at
  post-critical Reynolds numbers (here ``Re ~ 1e7``); at the pile's small Keulegan-Carpenter
  numbers (``KC = u T / D < 1``) drag is a small part of the load, and 1.0 errs on the side
  of hydrodynamic damping being overestimated rather than missed.
* Buoyancy is part of the potential (:mod:`gyro_env.physics.dynamics`), not of these loads.
* Generalized forces by virtual work from the point of application on the pile axis:
  ``Q_x = sum dF ds``, ``Q_z = 0``, ``Q_theta = sum dF l cos(theta) ds``.
* Incident kinematics at the undisplaced pile axis (``x = 0``) and at the strips' rest depths,
  the usual first-order choice: it lets the kinematics be tabulated in advance (the hot
  loop then reads a table instead of summing 200 components per strip and stage). The
  submerged part lies 0-30 m below the gripper, near the node of the pendulum mode, and
  moves far less than the pile top: at 1 deg tilt about 0.3 m horizontally, a phase error
  ``k dx`` of 0.05 rad at Tp = 5 s. The pile's own motion enters the drag exactly.
* Strips: Gauss-Legendre nodes over the submerged length (12 by default: the inertia load
  of a regular wave at Tp = 5 s over 30 m is then within 1e-6 of the closed form, where 16
  equal midpoint strips are 0.4 % off; ``tests/test_hydro.py``).
* Optional MacCamy-Fuchs diffraction correction of the inertia term (the pile is 8 m wide:
  ``D/L ~ 0.2`` at Tp = 5 s, where plain Morison overestimates the load); off by default so
  that the thesis comparison stays like for like. Applied per component in the tables
  (:meth:`gyro_env.sea.waves.WaveTrain.tables`).
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np
from gyro_env._util.jit import njit

from gyro_env.params import Scenario, check_bool, check_fields, check_int, check_number

__all__ = ["HydroConfig", "Strips", "strips", "morison_loads", "equivalent_drag",
           "drag_damping", "DEFAULT_STRIPS", "DEFAULT_CD", "DEFAULT_CM"]

DEFAULT_STRIPS = 12
DEFAULT_CD = 1.0
DEFAULT_CM = 2.0


@dataclass(frozen=True)
class HydroConfig:
    """Load-model settings: ``drag_coefficient`` (C_D, in [0, 10]), ``inertia_coefficient``
    (C_M = 1 + C_a, in [0, 10]), ``n_strips`` (1-1000), ``diffraction`` (MacCamy-Fuchs on
    the inertia term). Validated on construction."""

    drag_coefficient: float = DEFAULT_CD
    inertia_coefficient: float = DEFAULT_CM
    n_strips: int = DEFAULT_STRIPS
    diffraction: bool = False

    def __post_init__(self) -> None:
        check_fields(self, _HYDRO_CHECKS)


_COEFFICIENT = functools.partial(check_number, strict=False, high=10.0,
                                 what=" (DNV-RP-C205: C_D 0.65-1.05, C_M 2 for a cylinder)")
_HYDRO_CHECKS = {"drag_coefficient": _COEFFICIENT, "inertia_coefficient": _COEFFICIENT,
                 "n_strips": functools.partial(check_int, low=1, high=1001),
                 "diffraction": check_bool}


@dataclass(frozen=True)
class Strips:
    """Strip geometry for one scenario.

    ``depth_m`` (negative, below MWL) and ``s_m`` (distance from the pile top) of each strip
    (Gauss node); ``inertia_coef`` = ``rho C_M pi D^2/4 ds`` (kg) and ``drag_coef`` =
    ``1/2 rho C_D D ds`` (kg/m) per strip, ``ds`` its quadrature weight (m).
    """

    depth_m: np.ndarray
    s_m: np.ndarray
    inertia_coef: np.ndarray
    drag_coef: np.ndarray


@functools.lru_cache(maxsize=64)
def _gauss_legendre(n: int) -> tuple[np.ndarray, np.ndarray]:
    x, w = np.polynomial.legendre.leggauss(n)
    x.flags.writeable = False
    w.flags.writeable = False
    return x, w


def strips(scn: Scenario, cfg: HydroConfig = HydroConfig()) -> Strips:
    """Gauss-Legendre strips over the submerged length of a scenario (none in air or at 0 m)."""
    p = scn.params
    sub = scn.submergence_m if p.water else 0.0
    if sub <= 0.0:
        e = np.zeros(0)
        return Strips(e, e, e, e)
    x, wts = _gauss_legendre(cfg.n_strips)
    depth = -0.5 * sub * (1.0 + x[::-1])                  # z below MWL, top strip first
    ds = 0.5 * sub * wts[::-1]
    s = p.pile_length_m - sub - depth                     # from the pile top
    d = p.pile_diameter_m
    rho = p.water_density
    ci = rho * cfg.inertia_coefficient * math.pi * d * d / 4.0 * ds
    cd = 0.5 * rho * cfg.drag_coefficient * d * ds
    return Strips(depth, s, ci, cd)


@njit(cache=True)
def morison_loads(xd, th, thd, lcg, u, a, s_m, ci, cd):
    """Generalized Morison loads ``(Q_x, Q_theta)`` for one row of kinematics.

    ``u``, ``a``: fluid velocity and acceleration at the strips; ``s_m``: strips' distance
    from the pile top; ``lcg``: the reference point's; ``ci``, ``cd``: per-strip coefficients.
    """
    ct = math.cos(th)
    qx = 0.0
    qt = 0.0
    for j in range(s_m.shape[0]):
        lever = (s_m[j] - lcg) * ct
        ur = u[j] - (xd + lever * thd)
        f = ci[j] * a[j] + cd[j] * abs(ur) * ur
        qx += f
        qt += f * lever
    return qx, qt


def equivalent_drag(drag_coef: np.ndarray, velocity_std: np.ndarray) -> np.ndarray:
    """Borgman's statistical linearization of the drag per strip: ``c |u| u ~ c sqrt(8/pi)
    sigma_u u`` for a Gaussian velocity of standard deviation ``sigma_u`` (kg/s)."""
    return np.asarray(drag_coef) * math.sqrt(8.0 / math.pi) * np.asarray(velocity_std)


def drag_damping(drag_lin: np.ndarray, lever_m: np.ndarray) -> np.ndarray:
    """The linearized drag as a damping matrix on ``(xdot, thetadot)`` (2x2): strip ``j``
    at lever ``l_j`` below the reference point moves at ``xdot + l_j thetadot``."""
    c, l = np.asarray(drag_lin), np.asarray(lever_m)
    return np.array([[c.sum(), (c * l).sum()], [(c * l).sum(), (c * l * l).sum()]])
