"""Site wave climates: scatter tables of (Hs, Tp), DNV-RP-C205's joint model, persistence.

Physics-free statistics of the sea at a site, for operability (:mod:`gyro_env.agents.studies.operability`):

* :class:`Scatter` -- a scatter table: bin centres of Hs (rows) and Tp (columns) and the
  probability of each cell (one 3-hour sea state), checked on construction (sorted, unique,
  finite, non-negative, summing to 1). Bin edges lie half-way between centres (the outer
  edges as far out as the neighbouring half-width); within a cell the probability is taken
  as uniform, so that a limit inside a bin counts the right share of it.
* :class:`HaverModel` -- Haver & Nyhus (1986)'s lognormal-Weibull Hs with a lognormal Tp
  given Hs (the northern North Sea below), discretized the same way.
* :class:`JointModel` -- DNV-RP-C205 §3.6.3's conditional model: a 3-parameter Weibull for
  Hs and a lognormal for Tp given Hs, ``ln Tp ~ N(mu(Hs), sigma(Hs)^2)`` with
  ``mu = a0 + a1 Hs^a2`` and ``sigma^2 = b0 + b1 exp(b2 Hs)`` (scipy.stats ``weibull_min`` and
  ``lognorm``; ``virocon`` implements the same family but is not needed to evaluate it), and
  its discretization into a :class:`Scatter`.
* :func:`site` -- the shipped sites by name (``north-sea``, ``northern-north-sea``) or a user's CSV table
  (:func:`read_scatter_csv`, format below).
* :func:`synthetic_series` -- a 3-hourly (Hs, Tp) sequence whose marginals are the table's and
  whose persistence follows a stated time scale (a Gaussian-copula AR(1)), for weather
  windows.

**North Sea** (``north-sea``): the joint model with Hs Weibull shape 1.2550, location 0.5026 m,
scale 1.9536 m; ``mu = 1.557 + 0.403 Hs^0.408`` and ``sigma^2 = 0.005 + 0.137 exp(-0.454 Hs)``
(``sigma`` the standard deviation of ln Tp). The set as the operability brief quotes it;
its primary (published) source was not found here, but the same six numbers, read the same
way, are the North Sea environment of DNV's open-source ``axtreme`` package (its
``examples/crest_heights_north_sea``: a North Sea location in 110 m of water, Hs sampled as
``scipy.stats.weibull_min(1.2550, loc=0.5026, scale=1.9536)``, ln Tp normal with mean
``1.557 + 0.403 Hs^0.408`` and standard deviation ``sqrt(0.005 + 0.137 exp(-0.454 Hs))``):
a DNV-published model, if not a paper's fit with its data. The functional form is
DNV-RP-C205 §3.6.3's, with one difference that axtreme shares: the standard writes the
*standard deviation* as ``b0 + b1 exp(b2 Hs)`` (so does ``virocon``'s
``predefined.get_DNVGL_Hs_Tz``), this set gives the *variance* in that form. Read as a
standard deviation the same numbers would put 90 % of Tp at Hs 1 m within 6.1-8.3 s, far
narrower than North Sea records show; read as a variance, 4.3-11.7 s. What the set implies
is computed here and tested (``tests/test_operability.py``): mean Hs 2.32 m, P(Hs > 2 m)
0.49, P(Hs <= 1.5 m) 0.35, P(Hs <= 2.5 m) 0.64, median Tp 7.1 s at Hs 1 m and 8.5 s at
Hs 2.5 m. (The industry rule of thumb quoted in the issue -- uncompensated lifts available
40-55 % of the time at Hs <= 1.5 m, 65-80 % at Hs <= 2.5 m -- is a little calmer: this
climate is an all-year one, without seasons.)

**Northern North Sea** (``northern-north-sea``): Haver & Nyhus (1986, "A wave climate
description for long term response calculation", OMAE, Tokyo, pp. 27-34), the form of
Haver (1985): Hs lognormal, ``ln Hs ~ N(0.836, 0.376)`` (the variance), up to ``Hc`` =
3.27 m and Weibull (scale 2.82 m, shape 1.547) above; ``ln Tp | Hs ~ N(1.59 + 0.42 ln(Hs +
2), 0.005 + 0.09 exp(-0.13 Hs^1.34))`` (the variance): the parameters as tabulated by Sagli
(2000, NTNU PhD thesis, pp. 45-47) and used as the defaults of WAFO's ``pdfseastate``
(Brodtkorb et al.). The two pieces of the Hs density join at ``Hc`` (0.1692 against 0.1692
per m: how Haver chose it) and hold all but 3.5e-4 of the probability (normalized here).
Mean Hs 2.68 m, P(Hs <= 1.5 m) 0.24, P(Hs <= 2.5 m) 0.55, median Tp 7.8 s at Hs 1 m and
8.8 s at 2 m: a rougher (Statfjord-type) site than the set above, and a citable one.

**North Atlantic** (DNV-RP-C205's scatter table, Hs against Tz, per 100 000 observations):
not shipped, because its numbers could not be obtained from a source reachable here; typed
from memory it would be a fabrication. Give it (or any table) as a CSV file; the DNV table
is in zero-crossing period Tz: convert its columns to Tp first (JONSWAP gamma 3.3:
Tp = 1.286 Tz; Pierson-Moskowitz: Tp = 1.408 Tz).

**CSV format** (:func:`read_scatter_csv`): comma-separated; lines starting with ``#`` are
comments (say the source there). The first row is the header: its first cell is ``hs\\tp``
(or ``hs/tp``) for probabilities (they must sum to 1 within 1e-3) or ``hs\\tp per N`` for
counts out of ``N`` observations (they must sum to N within 0.1 %), then the Tp bin centres (s). Each
further row: an Hs bin centre (m), then one non-negative number per Tp column; no cell may
be empty. Centres must be increasing and unique. Example::

    # my site, hindcast 1990-2020, 3-hourly
    hs\\tp,5,7,9
    0.5,0.10,0.15,0.05
    1.5,0.05,0.30,0.15
    2.5,0.00,0.10,0.10
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from gyro_env.params import check_int, check_number, check_numbers
from gyro_env.sea.scatter import STATE_H, SUM_TOL, Scatter, read_scatter_csv  # noqa: F401

__all__ = ["Scatter", "JointModel", "HaverModel", "NORTH_SEA", "NORTHERN_NORTH_SEA", "SITES", "site", "read_scatter_csv",
           "synthetic_series", "SyntheticSeries", "DEFAULT_PERSISTENCE_H", "STATE_H"]

#: e-folding time (h) of the normal-score Hs (and Tp) series in :func:`synthetic_series`:
#: an assumed synoptic time scale of one to three days, not a fit to a record (see there)
DEFAULT_PERSISTENCE_H = 48.0

# ---------------------------------------------------------------- the joint model

class _Conditional:
    """A conditional model of a sea state: the marginal of Hs (``hs_dist``: ``pdf``,
    ``cdf``, ``mean``; no mass below ``hs_location``) and ``ln Tp | Hs`` normal with
    ``ln_tp_mean(hs)`` and ``ln_tp_std(hs)``; its discretization into a :class:`Scatter`."""

    def tp_cdf(self, tp, hs):
        """P(Tp <= tp | Hs = hs)."""
        from scipy import stats
        return stats.norm.cdf((np.log(tp) - self.ln_tp_mean(hs)) / self.ln_tp_std(hs))

    def mean_hs(self) -> float:
        return float(self.hs_dist.mean())

    def scatter(self, name: str, *, hs_step: float = 0.25, hs_max: float = 12.0,
                tp_step: float = 0.5, tp_min: float = 1.0, tp_max: float = 25.0,
                sub: int = 20) -> Scatter:
        """The model on a grid of cells (Hs bins from 0 by ``hs_step``, Tp bins from
        ``tp_min`` by ``tp_step``): each cell's probability is integrated, the Hs bin by its
        CDF and Tp given Hs at ``sub`` Gauss-Legendre points across the bin; the tails beyond
        the grid go into its outer cells, so that the table sums to 1."""
        h_edges = np.arange(0.0, hs_max + hs_step / 2, hs_step)
        t_edges = np.arange(tp_min, tp_max + tp_step / 2, tp_step)
        dist = self.hs_dist
        x, w = np.polynomial.legendre.leggauss(sub)
        p = np.zeros((h_edges.size - 1, t_edges.size - 1))
        for i in range(p.shape[0]):
            lo, hi = h_edges[i], h_edges[i + 1]
            if i == p.shape[0] - 1:
                hi_p = 1.0
            else:
                hi_p = dist.cdf(hi)
            mass = hi_p - dist.cdf(lo)
            if mass <= 0:
                continue
            lo_eff = max(lo, self.hs_location)
            if hi <= lo_eff:
                continue
            hh = 0.5 * (hi - lo_eff) * x + 0.5 * (hi + lo_eff)
            ww = dist.pdf(hh) * w
            ww = ww / ww.sum() if ww.sum() > 0 else np.full(sub, 1.0 / sub)
            cdf = self.tp_cdf(t_edges[None, :], hh[:, None])       # (sub, n_edges)
            cdf[:, 0] = 0.0
            cdf[:, -1] = 1.0
            p[i] = mass * (ww[:, None] * np.diff(cdf, axis=1)).sum(axis=0)
        hs_c = 0.5 * (h_edges[1:] + h_edges[:-1])
        tp_c = 0.5 * (t_edges[1:] + t_edges[:-1])
        return Scatter(name, tuple(hs_c), tuple(tp_c), tuple(map(tuple, p / p.sum())),
                       self.source)


@dataclass(frozen=True)
class JointModel(_Conditional):
    """DNV-RP-C205 §3.6.3: ``Hs ~ Weibull(shape, location, scale)`` (3-parameter) and
    ``ln Tp | Hs ~ N(a0 + a1 Hs^a2, b0 + b1 exp(b2 Hs))`` (the variance of ln Tp)."""

    hs_shape: float
    hs_location: float
    hs_scale: float
    mu: tuple            # (a0, a1, a2)
    var: tuple           # (b0, b1, b2)
    source: str = ""

    def __post_init__(self) -> None:
        check_number("hs_shape", self.hs_shape, finite=True)
        check_number("hs_location", self.hs_location, strict=False, finite=True)
        check_number("hs_scale", self.hs_scale, finite=True)
        check_numbers("mu", self.mu, length=3, low=-math.inf, finite=True)
        check_numbers("var", self.var, length=3, low=-math.inf, finite=True)

    @property
    def hs_dist(self):
        from scipy import stats
        return stats.weibull_min(self.hs_shape, loc=self.hs_location, scale=self.hs_scale)

    def ln_tp_mean(self, hs):
        a0, a1, a2 = self.mu
        return a0 + a1 * np.asarray(hs, float) ** a2

    def ln_tp_std(self, hs):
        b0, b1, b2 = self.var
        return np.sqrt(b0 + b1 * np.exp(b2 * np.asarray(hs, float)))


class _LognormalWeibull:
    """Haver's (1985) marginal of Hs: lognormal up to ``hc``, Weibull above, the density
    switching at ``hc`` (the two pieces hold all but ~3e-4 of the probability for the
    northern North Sea: normalized here)."""

    def __init__(self, mu, var, hc, scale, shape):
        from scipy import stats
        self.ln = stats.lognorm(math.sqrt(var), scale=math.exp(mu))
        self.w = stats.weibull_min(shape, scale=scale)
        self.hc = float(hc)
        self.z = float(self.ln.cdf(hc) + self.w.sf(hc))

    def pdf(self, h):
        h = np.asarray(h, float)
        return np.where(h <= self.hc, self.ln.pdf(h), self.w.pdf(h)) / self.z

    def cdf(self, h):
        h = np.asarray(h, float)
        below = self.ln.cdf(np.minimum(h, self.hc))
        above = np.where(h > self.hc, self.w.cdf(h) - self.w.cdf(self.hc), 0.0)
        return (below + above) / self.z

    def mean(self) -> float:
        from scipy import integrate
        a = integrate.quad(lambda x: x * self.ln.pdf(x), 0.0, self.hc)[0]
        b = integrate.quad(lambda x: x * self.w.pdf(x), self.hc, math.inf)[0]
        return (a + b) / self.z


@dataclass(frozen=True)
class HaverModel(_Conditional):
    """Haver & Nyhus (1986)'s long-term wave climate: ``Hs`` lognormal (``ln Hs ~ N(m1,
    v1)``, ``v1`` the variance) up to ``hc`` and Weibull (scale ``c1``, shape ``c2``) above;
    ``ln Tp | Hs ~ N(a1 + a2 ln(Hs + a3), b1 + b2 exp(-b3 Hs^b4))`` (the variance)."""

    c1: float
    c2: float
    hc: float
    m1: float
    v1: float
    a: tuple             # (a1, a2, a3)
    b: tuple             # (b1, b2, b3, b4)
    source: str = ""
    hs_location = 0.0    # no mass below (not a field: the lognormal starts at 0)

    def __post_init__(self) -> None:
        for name in ("c1", "c2", "hc", "v1"):
            check_number(name, getattr(self, name), finite=True)
        check_number("m1", self.m1, low=-math.inf, finite=True)
        check_numbers("a", self.a, length=3, low=-math.inf, finite=True)
        check_numbers("b", self.b, length=4, low=-math.inf, finite=True)

    @functools.cached_property
    def hs_dist(self):
        return _LognormalWeibull(self.m1, self.v1, self.hc, self.c1, self.c2)

    def ln_tp_mean(self, hs):
        a1, a2, a3 = self.a
        return a1 + a2 * np.log(np.asarray(hs, float) + a3)

    def ln_tp_std(self, hs):
        b1, b2, b3, b4 = self.b
        return np.sqrt(b1 + b2 * np.exp(-b3 * np.asarray(hs, float) ** b4))


@functools.lru_cache(maxsize=1)
def _tp_over_tz_table():
    """``Tp / Tz`` against the JONSWAP gamma on [1, 5] (the DNV rule's range), for
    interpolation: the ratio is smooth in gamma, and 81 points give it to ~1e-7."""
    from gyro_env.sea.spectra import tp_over_tz
    g = np.linspace(1.0, 5.0, 81)
    return g, np.array([tp_over_tz(float(x)) for x in g])


def _tz_of_tp(hs, tp):
    """The zero-crossing period of the DNV JONSWAP sea with ``hs`` and peak period ``tp``
    (arrays, broadcast): ``Tz = Tp / ratio(gamma(Hs, Tp))``."""
    from gyro_env.sea.spectra import dnv_gamma
    hs, tp = np.broadcast_arrays(np.asarray(hs, float), np.asarray(tp, float))
    gamma = np.vectorize(dnv_gamma, otypes=[float])(hs, tp)     # the one DNV rule
    g, ratio = _tp_over_tz_table()
    return tp / np.interp(gamma, g, ratio)


@dataclass(frozen=True)
class TzJointModel(JointModel):
    """DNV-RP-C205's joint model of ship-type operations in (Hs, Tz) (Appendix C, Tables C-4
    and C-5): ``Hs ~ Weibull(shape, location, scale)`` and ``ln Tz | Hs ~ N(a0 + a1 Hs^a2,
    sd = b0 + b1 exp(b2 Hs))`` (here ``var`` holds the *standard deviation*'s parameters, as
    the tables give them). Tp from Tz by the JONSWAP moments with the DNV gamma (monotone, so
    ``P(Tp <= t | Hs) = P(Tz <= Tz(t) | Hs)``)."""

    def ln_tp_std(self, hs):                # the conditional's sd is of ln Tz
        b0, b1, b2 = self.var
        return b0 + b1 * np.exp(b2 * np.asarray(hs, float))

    def tp_cdf(self, tp, hs):
        from scipy import stats
        tz = _tz_of_tp(hs, tp)
        return stats.norm.cdf((np.log(tz) - self.ln_tp_mean(hs)) / self.ln_tp_std(hs))


NORTH_ATLANTIC_JOINT = TzJointModel(
    hs_shape=1.484, hs_location=0.661, hs_scale=3.041,
    mu=(0.70, 1.27, 0.131), var=(0.1334, 0.0264, -0.1906),
    source="DNV-RP-C205 Appendix C, Table C-4: the North Atlantic joint model in (Hs, Tz) "
           "for ship-type operations (3-parameter Weibull Hs, lognormal Tz | Hs), read from "
           "a rendering of the table; Tz -> Tp by the JONSWAP moments with the DNV gamma")

NORTH_SEA = JointModel(
    hs_shape=1.2550, hs_location=0.5026, hs_scale=1.9536,
    mu=(1.557, 0.403, 0.408), var=(0.005, 0.137, -0.454),
    source="DNV-RP-C205 §3.6.3 joint model form (3-parameter Weibull Hs, lognormal Tp | Hs) "
           "with a North Sea parameter set, the same as the North Sea environment of DNV's "
           "open-source axtreme (examples/crest_heights_north_sea; sigma^2 = 0.005 + 0.137 "
           "exp(-0.454 Hs)); its primary published source not found here")

NORTHERN_NORTH_SEA = HaverModel(
    c1=2.82, c2=1.547, hc=3.27, m1=0.836, v1=0.376,
    a=(1.59, 0.42, 2.0), b=(0.005, 0.09, 0.13, 1.34),
    source="Haver & Nyhus (1986), 'A wave climate description for long term response "
           "calculation', Proc. OMAE 1986, Tokyo, pp. 27-34: the northern North Sea's "
           "lognormal-Weibull Hs and lognormal Tp | Hs, parameters as tabulated by Sagli "
           "(2000, NTNU PhD thesis, pp. 45-47) and as the defaults of WAFO's pdfseastate")

def scatter_from_tz(name: str, hs_m, tz_s, cells, *, source: str = "",
                    tp_step: float = 1.0) -> "Scatter":
    """A scatter table in Hs x Tp from one in Hs x Tz (zero-crossing period, as DNV-RP-C205
    and IACS Rec. 34 give theirs): each cell's Tp is its JONSWAP sea's under the DNV
    peak-enhancement rule (:func:`gyro_env.sea.waves.tp_from_tz`: from the spectral moments,
    ``Tp / Tz`` 1.25-1.41 as gamma falls from 5 to 1, not a constant), and its probability
    is shared between the two Tp centres ``tp_step`` apart around it in proportion to its
    distance from each (which keeps each row's probability and mean Tp)."""
    from gyro_env.sea.waves import tp_from_tz
    hs = np.asarray(hs_m, float)
    tz = np.asarray(tz_s, float)
    p = np.asarray(cells, float)
    if p.shape != (hs.size, tz.size):
        raise ValueError(f"scatter {name}: cells must be ({hs.size}, {tz.size}); got {p.shape}")
    tp = np.array([[tp_from_tz(h, t) for t in tz] for h in hs])
    step = check_number("tp_step", tp_step, finite=True)
    lo = math.floor(tp.min() / step) * step
    grid = lo + step * np.arange(int(math.ceil((tp.max() - lo) / step)) + 1)
    out = np.zeros((hs.size, grid.size))
    for i in range(hs.size):
        x = (tp[i] - lo) / step
        j = np.minimum(np.floor(x).astype(int), grid.size - 2)
        f = x - j
        np.add.at(out[i], j, p[i] * (1.0 - f))
        np.add.at(out[i], j + 1, p[i] * f)
    keep = out.sum(axis=0) > 0
    first, last = np.flatnonzero(keep)[[0, -1]]
    return Scatter(name, tuple(hs), tuple(grid[first:last + 1]),
                   tuple(map(tuple, out[:, first:last + 1] / out.sum())), source)


@functools.lru_cache(maxsize=None)
def north_atlantic() -> "Scatter":
    """The North Atlantic (IACS Rec. 34 = DNV-RP-C205 Table C-2: Hs x Tz per 100 000
    observations; the package's copy with its provenance: ``gyro_env/data/
    north_atlantic_scatter_iacs_rec34.csv``) in Hs x Tp (:func:`scatter_from_tz`)."""
    from gyro_env._util.files import read_text
    f = Path(__file__).resolve().parents[1] / "data" / "north_atlantic_scatter_iacs_rec34.csv"
    text = read_text(f, "the North Atlantic table")
    notes, rows = [], []
    for line in text.splitlines():
        if line.startswith("#"):
            notes.append(line.lstrip("# ").strip())
        elif line.strip():
            rows.append(line.split(","))
    head, body = rows[0], [r for r in rows[1:] if r[0] != "col_sum_published"]
    col_sums = next(r for r in rows if r[0] == "col_sum_published")
    tz = [float(c) for c in head[1:-1]]                  # the last column: published sums
    hs = [float(r[0]) for r in body]
    cells = np.array([[float(c) for c in r[1:-1]] for r in body])
    row_pub = np.array([float(r[-1]) for r in body])
    col_pub = np.array([float(c) for c in col_sums[1:len(tz) + 1]])
    if abs(cells.sum() - 1e5) > 1.0 or np.max(np.abs(cells.sum(axis=1) - row_pub)) > 0.5 \
            or np.max(np.abs(cells.sum(axis=0) - col_pub)) > 0.5:
        raise ValueError(f"{f}: its cells do not sum to the published totals")
    return scatter_from_tz("north-atlantic", hs, tz, cells / 1e5,
                           source="IACS Rec. 34 / DNV-RP-C205 Table C-2 (North Atlantic), "
                                  "Hs x Tz converted to Tp by the JONSWAP moments with the "
                                  "DNV gamma; " + " ".join(notes[:3]))


SITES = {"north-sea": NORTH_SEA, "northern-north-sea": NORTHERN_NORTH_SEA,
         "north-atlantic-joint": NORTH_ATLANTIC_JOINT}
#: sites read from tables in the package, by name
TABLE_SITES = {"north-atlantic": north_atlantic}


def site(name_or_path: str) -> Scatter:
    """A site's scatter table: a shipped site by name (``north-sea``) or a CSV file
    (:func:`read_scatter_csv`). ``ValueError`` naming the problem otherwise."""
    key = str(name_or_path)
    if key in SITES:
        return SITES[key].scatter(key)
    if key in TABLE_SITES:
        return TABLE_SITES[key]()
    path = Path(key)
    if path.suffix.lower() == ".csv" or path.exists():
        return read_scatter_csv(path)
    raise ValueError(f"unknown site {key!r}: choose {sorted(SITES) + sorted(TABLE_SITES)} or "
                     "a CSV scatter table (FILE.csv)")



# ---------------------------------------------------------------- persistence

@dataclass(frozen=True)
class SyntheticSeries:
    """A 3-hourly sea-state sequence: Hs (m, continuous within its bin), the Hs bin and the Tp
    bin (column index) of each state."""

    hs_m: np.ndarray
    hs_bin: np.ndarray
    tp_bin: np.ndarray
    persistence_h: float


def _ar1(rng, n: int, rho: float) -> np.ndarray:
    """A stationary Gaussian AR(1) of unit variance and lag-1 correlation ``rho``."""
    from scipy.signal import lfilter
    e = rng.standard_normal(n)
    e[0] /= math.sqrt(1.0 - rho * rho)            # start in the stationary distribution
    return lfilter([math.sqrt(1.0 - rho * rho)], [1.0, -rho], e)


def synthetic_series(scatter: Scatter, n_states: int, *, persistence_h: float =
                     DEFAULT_PERSISTENCE_H, seed: int = 0) -> SyntheticSeries:
    """A synthetic 3-hourly (Hs, Tp) sequence with the table's joint distribution and a
    stated persistence -- the persistence model of the weather windows.

    The model (a Gaussian copula: a transformed Gaussian process, the simplest of the
    sea-state time-series models surveyed by Monbet, Ailliot & Prevosto, Probabilistic
    Engineering Mechanics 22, 2007): ``z_t`` is a stationary AR(1),
    ``corr(z_t, z_{t+k}) = exp(-3k / persistence_h)``, and ``Hs_t = F^-1(Phi(z_t))`` with
    ``F`` the table's Hs marginal (uniform within bins), so every Hs has exactly the table's
    marginal; Tp's column is drawn from the table's Tp distribution *given the Hs bin* by a
    second, independent AR(1) of the same time scale (Tp persists too), so the joint
    distribution is the table's as well. Why this model: it reproduces the marginal and the
    joint table by construction (tested), its one parameter is a time scale that can be
    checked against a site's record, and calm spells then last as long as the weather
    systems that make them; an independent-state model (``persistence_h -> 0``) would make
    long windows far rarer than they are. The default e-folding time, 48 h, is an assumed
    synoptic time scale (weather systems pass in one to three days); no published North Sea
    value could be found and checked here, so it is not a fit to a record: the report gives
    the campaign at 24 h and 96 h beside it. What is tested: the normal scores' lag-k
    correlation is ``exp(-3k / persistence_h)`` (the autocorrelation of Hs itself is a little
    lower: the transform is not linear)."""
    check_number("persistence_h", persistence_h, finite=True)
    n = check_int("n_states", n_states, low=2)
    rng = np.random.default_rng(seed)
    rho = math.exp(-STATE_H / persistence_h)
    from scipy.special import ndtr
    u_h = ndtr(_ar1(rng, n, rho))
    u_t = ndtr(_ar1(rng, n, rho))
    # Hs: inverse of the piecewise-linear marginal CDF
    e = scatter.hs_edges
    cdf = np.r_[0.0, np.cumsum(scatter.hs_marginal)]
    cdf[-1] = 1.0
    hs = np.interp(u_h, cdf, e)
    b = np.clip(np.searchsorted(e, hs, side="right") - 1, 0, len(scatter.hs_m) - 1)
    # Tp column given the Hs bin
    p = scatter.p
    rows = p / np.where(p.sum(axis=1, keepdims=True) > 0, p.sum(axis=1, keepdims=True), 1.0)
    ccdf = np.cumsum(rows, axis=1)
    tp = (u_t[:, None] > ccdf[b]).sum(axis=1)
    tp = np.minimum(tp, p.shape[1] - 1)
    return SyntheticSeries(hs, b, tp, float(persistence_h))
