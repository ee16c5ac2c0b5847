"""Sites from published tables: the North Atlantic (IACS Rec. 34 = DNV-RP-C205 Table C-2,
Hs x Tz) converted to Hs x Tp by the spectrum's moments.

The bugs each test would catch: a constant Tp/Tz ratio (the JONSWAP's depends on gamma, and
the DNV gamma on Tp / sqrt(Hs)); a moment integral that misses the tail; probability lost or
moved between Hs rows in the re-binning; the shipped table edited or mis-read (its cells no
longer summing to the published totals)."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from gyro_env.sea.climate import north_atlantic, scatter_from_tz, site
from gyro_env.sea.waves import dnv_gamma, jonswap, tp_from_tz, tp_over_tz

DATA = Path(__file__).resolve().parents[1] / "gyro_env" / "data" / \
    "north_atlantic_scatter_iacs_rec34.csv"


def test_pierson_moskowitz_period_ratio_equals_its_closed_form():
    # S = A w^-5 exp(-1.25 (wp/w)^4): m_n = (A/4) B^((n-4)/4) Gamma((4-n)/4), B = 1.25 wp^4,
    # so Tp / Tz = (1.25 pi)^(1/4)
    assert tp_over_tz(1.0) == pytest.approx((1.25 * math.pi) ** 0.25, rel=1e-9)
    assert tp_over_tz(3.3) == pytest.approx(1.2863, abs=1e-4)       # the textbook 1.286
    assert tp_over_tz(5.0) < tp_over_tz(3.3) < tp_over_tz(1.0)


@pytest.mark.parametrize("hs, tz", [(0.5, 3.5), (2.5, 7.5), (5.5, 9.5), (12.5, 13.5)])
def test_the_converted_peak_period_has_the_given_zero_crossing_period(hs, tz):
    tp = tp_from_tz(hs, tz)
    w = np.linspace(1e-3, 400.0, 800_001)              # the m2 tail falls as w^-3
    s = jonswap(w, hs, tp, dnv_gamma(hs, tp))
    m0, m2 = np.trapezoid(s, w), np.trapezoid(w * w * s, w)
    assert 2 * math.pi * math.sqrt(m0 / m2) == pytest.approx(tz, rel=2e-5)
    assert 1.24 < tp / tz < 1.41


def test_the_north_atlantic_keeps_the_tables_probabilities():
    sc = site("north-atlantic")
    assert sc is north_atlantic() and sc.name == "north-atlantic"
    rows = [line.split(",") for line in DATA.read_text().splitlines()
            if line and not line.startswith("#")][1:]
    body = [r for r in rows if r[0] != "col_sum_published"]
    cells = np.array([[float(c) for c in r[1:-1]] for r in body])
    np.testing.assert_allclose(sc.p.sum(axis=1), cells.sum(axis=1) / cells.sum(), atol=1e-12)
    assert sc.p.sum() == pytest.approx(1.0, abs=1e-12)
    mean_hs = float(sc.p.sum(axis=1) @ np.array(sc.hs_m))
    assert mean_hs == pytest.approx(3.4067, abs=1e-3)                # a rough ocean
    assert "IACS Rec. 34" in sc.source
    # the re-binning keeps each row's mean Tp
    tz = [float(c) for c in [line for line in DATA.read_text().splitlines()
                             if line.startswith("Hs_m")][0].split(",")[1:-1]]
    for i, h in enumerate(sc.hs_m):
        tp = np.array([tp_from_tz(h, t) for t in tz])
        if cells[i].sum() > 0:
            want = float(cells[i] @ tp / cells[i].sum())
            got = float(sc.p[i] @ np.array(sc.tp_s) / sc.p[i].sum())
            assert got == pytest.approx(want, rel=1e-9)


def test_a_table_of_the_wrong_shape_is_refused():
    with pytest.raises(ValueError, match="cells must be"):
        scatter_from_tz("x", [1.0, 2.0], [5.0, 6.0, 7.0], [[0.5, 0.5], [0.0, 0.0]])


def test_the_dnv_joint_model_agrees_with_the_table_it_was_fitted_to():
    # DNV-RP-C205's North Atlantic joint model (Hs Weibull, ln Tz | Hs normal) binned like
    # the IACS table: the same climate. A variance read as a standard deviation (or the
    # reverse), or Tz taken for Tp, moves the mean Tp by 10-30 %, and a wrong Weibull
    # location the low rows by more than the tolerance here.
    from gyro_env.sea.climate import NORTH_ATLANTIC_JOINT
    table, joint = site("north-atlantic"), site("north-atlantic-joint")
    assert joint.name == "north-atlantic-joint" and "Table C-4" in joint.source
    assert joint.mean_hs() == pytest.approx(table.mean_hs(), rel=0.005)
    mean_tp = lambda s: float(np.array(s.p).sum(axis=0) @ np.array(s.tp_s))   # noqa: E731
    assert mean_tp(joint) == pytest.approx(mean_tp(table), rel=0.005)
    hb, pb = np.array(joint.hs_m), np.array(joint.p).sum(axis=1)
    rows = np.array([pb[(hb > h - 0.5) & (hb <= h + 0.5)].sum() for h in table.hs_m])
    np.testing.assert_allclose(rows[:11], np.array(table.p).sum(axis=1)[:11], atol=0.01)
    # the conditional is of ln Tz: its median at Hs 3 m, converted, is the model's
    tz_med = math.exp(0.70 + 1.27 * 3.0 ** 0.131)
    assert NORTH_ATLANTIC_JOINT.tp_cdf(tp_from_tz(3.0, tz_med), 3.0) == pytest.approx(0.5, abs=1e-4)


def test_tp_over_tz_is_fast_and_exact():
    import time
    t0 = time.perf_counter()
    for g in np.linspace(1.0, 5.0, 200):
        tp_over_tz(float(g) + 1e-9)
    assert time.perf_counter() - t0 < 1.0                  # the site tables convert cells
    # against adaptive quadrature of the same shape
    from scipy import integrate
    from gyro_env.sea.spectra import _shape
    f = lambda x, n: x ** n * _shape(np.array([x]), 1.0, 2.5)[0]     # noqa: E731
    m0 = integrate.quad(f, 0.0, np.inf, args=(0,), limit=400, points=None, epsrel=1e-13)[0]
    m2 = integrate.quad(f, 0.0, np.inf, args=(2,), limit=400, epsrel=1e-13)[0]
    assert tp_over_tz(2.5) == pytest.approx(math.sqrt(m2 / m0), rel=1e-9)
