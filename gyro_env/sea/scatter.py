"""A site's wave scatter table (:class:`Scatter`): the probability of each (Hs, Tp) cell of
3-hour sea states, its bins' edges and checks (the cells sum to 1 within :data:`SUM_TOL`),
and its CSV reader (:func:`read_scatter_csv`). The sites and joint models that make such
tables are :mod:`gyro_env.sea.climate`."""

from __future__ import annotations

import csv
import functools
import io
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from gyro_env.params import check_numbers


STATE_H = 3.0                    #: one sea state, hours (the scatter tables' unit)
SUM_TOL = 1e-3                   #: probabilities must sum to 1 within this


def _edges(centres: np.ndarray, low: float = 0.0) -> np.ndarray:
    """Bin edges half-way between centres; the outer edges mirror the neighbouring
    half-width (the first one not below ``low``)."""
    c = np.asarray(centres, float)
    if c.size == 1:
        return np.array([max(low, c[0] - 0.5), c[0] + 0.5])
    mid = 0.5 * (c[1:] + c[:-1])
    return np.r_[max(low, c[0] - (mid[0] - c[0])), mid, c[-1] + (c[-1] - mid[-1])]


def _check_axis(name: str, centres) -> tuple:
    vals = check_numbers(name, centres, finite=True)
    if not vals:
        raise ValueError(f"{name}: no bins")
    d = np.diff(vals)
    if np.any(d == 0):
        dup = vals[int(np.flatnonzero(d == 0)[0])]
        raise ValueError(f"{name}: duplicated bin centre {dup:g}")
    if np.any(d < 0):
        i = int(np.flatnonzero(d < 0)[0])
        raise ValueError(f"{name}: bin centres must be increasing; {vals[i + 1]:g} follows "
                         f"{vals[i]:g}")
    return vals


@dataclass(frozen=True)
class Scatter:
    """A scatter table: ``probability[i][j]`` of Hs bin ``i`` (centre ``hs_m[i]``) and Tp bin
    ``j`` (centre ``tp_s[j]``), for one 3-hour sea state. Checked: centres positive,
    increasing, unique; probabilities finite, non-negative, one row per Hs and one column
    per Tp bin, summing to 1 within :data:`SUM_TOL` (then normalized exactly)."""

    name: str
    hs_m: tuple
    tp_s: tuple
    probability: tuple
    source: str = ""

    def __post_init__(self) -> None:
        hs = _check_axis("hs_m", self.hs_m)
        tp = _check_axis("tp_s", self.tp_s)
        if hs[0] < 0 or tp[0] <= 0:
            raise ValueError("scatter: Hs centres must be >= 0 and Tp centres > 0")
        p = np.asarray(self.probability, dtype=object)
        if p.ndim != 2 or p.shape != (len(hs), len(tp)):
            raise ValueError(f"scatter probability must have one row per Hs bin and one column "
                             f"per Tp bin: shape ({len(hs)}, {len(tp)}); got {p.shape}")
        rows = tuple(check_numbers(f"probability[{i}]", list(r), strict=False, finite=True)
                     for i, r in enumerate(self.probability))
        arr = np.array(rows, float)
        total = float(arr.sum())
        if abs(total - 1.0) > SUM_TOL:
            raise ValueError(f"scatter probabilities must sum to 1 (within {SUM_TOL:g}); "
                             f"they sum to {total:.6g}")
        arr = arr / total
        object.__setattr__(self, "hs_m", hs)
        object.__setattr__(self, "tp_s", tp)
        object.__setattr__(self, "probability", tuple(tuple(map(float, r)) for r in arr))

    # ------------------------------------------------------------- arrays and statistics
    @functools.cached_property
    def p(self) -> np.ndarray:
        return np.array(self.probability, float)

    @property
    def hs_edges(self) -> np.ndarray:
        return _edges(self.hs_m, 0.0)

    @property
    def tp_edges(self) -> np.ndarray:
        return _edges(self.tp_s, 1e-6)

    @property
    def hs_marginal(self) -> np.ndarray:
        return self.p.sum(axis=1)

    @property
    def tp_marginal(self) -> np.ndarray:
        return self.p.sum(axis=0)

    def mean_hs(self) -> float:
        """Mean Hs, uniform within bins (= at the bin centres: edges are mid-points)."""
        e = self.hs_edges
        return float(np.sum(self.hs_marginal * 0.5 * (e[1:] + e[:-1])))

    def prob_hs_below(self, h: float) -> float:
        """P(Hs <= h), uniform within each Hs bin."""
        e = self.hs_edges
        frac = np.clip((h - e[:-1]) / (e[1:] - e[:-1]), 0.0, 1.0)
        return float(np.sum(self.hs_marginal * frac))

    def prob_hs_above(self, h: float) -> float:
        return 1.0 - self.prob_hs_below(h)

    def workable_share(self, limit_by_tp: np.ndarray) -> np.ndarray:
        """Per cell, the share of the cell's Hs bin at or below ``limit_by_tp[j]`` (the Hs
        limit at Tp column ``j``), uniform within the bin: an (n_hs, n_tp) array."""
        e = self.hs_edges
        lim = np.asarray(limit_by_tp, float)[None, :]
        return np.clip((lim - e[:-1, None]) / (e[1:, None] - e[:-1, None]), 0.0, 1.0)

    def to_json(self) -> dict:
        return {"name": self.name, "source": self.source, "hs_m": list(self.hs_m),
                "tp_s": list(self.tp_s), "probability": [list(r) for r in self.probability]}


def read_scatter_csv(path: str | Path) -> Scatter:
    """A scatter table from a CSV file (format in the module docstring); ``ValueError``
    naming the file and the problem (missing cells, bad numbers, bins, sums)."""
    from gyro_env._util.files import md_text, read_text
    path = Path(path)
    if not path.exists():
        raise FileNotFoundError(f"scatter table {str(path)!r}: no such file")
    text = read_text(path, "scatter table", max_bytes=1 << 20)
    rows, notes = [], []
    try:
        for k, row in enumerate(csv.reader(io.StringIO(text, newline="")), start=1):
            if not row or not "".join(row).strip():
                continue
            if row[0].lstrip().startswith("#"):
                notes.append(md_text(",".join(row).lstrip("# ").strip(), 200))
                continue
            if len(row) > 200 or any(len(c) > 64 for c in row):
                raise ValueError(f"scatter table {path.name}: row {k} has over-long fields "
                                 "or more than 200 columns")
            rows.append((k, [c.strip() for c in row]))
    except csv.Error as exc:
        raise ValueError(f"scatter table {path.name}: not a CSV table ({exc})") from None
    where = f"scatter table {path.name}"
    if len(rows) < 2:
        raise ValueError(f"{where}: needs a header row and at least one Hs row")
    (hline, head), body = rows[0], rows[1:]
    kind = head[0].replace(" ", "").lower().replace("hs/tp", "hs\\tp")
    total = 1.0
    if kind.startswith("hs\\tpper"):
        try:
            total = float(kind[len("hs\\tpper"):])
        except ValueError:
            raise ValueError(f"{where}, line {hline}: 'hs\\tp per N' needs a number N") from None
    elif kind != "hs\\tp":
        raise ValueError(f"{where}, line {hline}: the first cell must be 'hs\\tp' "
                         f"(probabilities) or 'hs\\tp per N' (counts); got {head[0]!r}")

    def num(text, line, col):
        if text == "":
            raise ValueError(f"{where}, line {line}, column {col}: missing cell")
        try:
            return float(text)
        except ValueError:
            raise ValueError(f"{where}, line {line}, column {col}: not a number: "
                             f"{text!r}") from None

    tp = [num(c, hline, j + 2) for j, c in enumerate(head[1:])]
    hs, cells = [], []
    for line, r in body:
        if len(r) != len(head):
            raise ValueError(f"{where}, line {line}: {len(r) - 1} cells for {len(tp)} Tp "
                             "columns (missing or extra cells)")
        hs.append(num(r[0], line, 1))
        cells.append([num(c, line, j + 2) for j, c in enumerate(r[1:])])
    arr = np.array(cells, float)
    if np.any(arr < 0):
        i, j = np.argwhere(arr < 0)[0]
        raise ValueError(f"{where}: negative probability {arr[i, j]:g} at Hs {hs[i]:g}, "
                         f"Tp {tp[j]:g}")
    if total != 1.0:
        s = float(arr.sum())
        if abs(s - total) > 1e-3 * total:
            raise ValueError(f"{where}: counts sum to {s:g}, not the {total:g} of the header")
        arr = arr / total
    try:
        return Scatter(path.stem, tuple(hs), tuple(tp), tuple(map(tuple, arr)),
                       "; ".join(notes) or f"user table {path}")
    except ValueError as exc:
        raise ValueError(f"{where}: {exc}") from None
