"""Sea-state records: hindcast or measured time series of (Hs, Tp[, direction]) at a site,
as installers plan on them -- weather windows, waiting and campaign length from the record
itself, and by calendar month.

* :class:`SeaRecord` -- times (UTC, ``datetime64[s]``), Hs (m), Tp (s) and, where given, the
  peak direction (deg, coming from), at a constant step (3 h for NORA10).
* :func:`read_record` -- a documented CSV (``time,hs_m,tp_s[,dir_deg][,wind_m_s]``, ISO times,
  ``#`` comment lines) or the NORA10 text format (``NORA10 DATA`` header, columns ``YEAR M D
  H ... HS TP TM DIRP ...``), either plain or gzip-compressed; every problem (a gap, a
  duplicate or non-monotonic time, a wrong step, NaN, a negative or zero value, a bad
  number) is one ``ValueError`` naming the file, the row and the field.
* :func:`nora10_record` -- the package's North Sea record: an extract (time, Hs, Tp, peak
  direction) of the NORA10 3-hourly test record of metocean-stats, 1958-1979 (MIT licence;
  its notice ships beside it, ``gyro_env/data/nora10_test_record.LICENSE.txt``).
* :func:`record_series` -- the record as the operability study's 3-hourly sequence (the
  scatter table's Hs and Tp bins), so that its campaigns run on the record; and
  :func:`fitted_persistence_h`, the e-folding time of the record's normal-score Hs, to set
  and check the synthetic series' persistence against it.
* :func:`monthly` -- a statistic per calendar month (the seasons).
* :func:`relative_headings`, :func:`heading_distribution` -- the record's wave directions
  relative to a vessel: on a fixed heading, or weathervaning as a DP vessel does (its bow
  kept into the waves' direction of the last hours, so that the waves meet it within a few
  tens of degrees of head seas); the distribution of the relative heading is what the 3-D
  and floating studies draw their headings from.
"""

from __future__ import annotations

import csv
import functools
import gzip
import io
import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

__all__ = ["SeaRecord", "read_record", "nora10_record", "record_series",
           "fitted_persistence_h", "monthly", "relative_headings", "heading_distribution",
           "MAX_RECORD_STATES", "RECORDS"]

#: the most states a record may hold (200 years at 3 h; about 20 MB of arrays)
MAX_RECORD_STATES = 600_000
_MAX_BYTES = 64 << 20
_DATA = Path(__file__).resolve().parents[1] / "data"


@dataclass(frozen=True)
class SeaRecord:
    """A sea-state time series at one site, checked (see :func:`read_record`)."""

    name: str
    time: np.ndarray                    # datetime64[s], UTC, increasing at ``step_h``
    hs_m: np.ndarray
    tp_s: np.ndarray
    dir_deg: np.ndarray | None = None   # peak direction, coming from (deg)
    step_h: float = 3.0
    source: str = ""
    notes: tuple = field(default=())

    @property
    def years(self) -> float:
        return self.hs_m.size * self.step_h / (24.0 * 365.25)

    @property
    def month(self) -> np.ndarray:
        """Calendar month (1-12) of each state."""
        return self.time.astype("datetime64[M]").astype(int) % 12 + 1

    def describe(self) -> str:
        t0, t1 = (str(x)[:13] for x in (self.time[0], self.time[-1]))
        return (f"{self.name}: {self.hs_m.size} states every {self.step_h:g} h, {t0} to {t1} "
                f"({self.years:.1f} years), mean Hs {self.hs_m.mean():.2f} m")


def _fail(label: str, row: int | None, what: str):
    at = f" row {row}" if row is not None else ""
    raise ValueError(f"sea-state record {label}{at}: {what}")


def _text(path: Path, label: str, data: bytes | None) -> str:
    from gyro_env._util.files import read_bytes
    raw = read_bytes(path, "sea-state record", max_bytes=_MAX_BYTES) if data is None else data
    if raw[:2] == b"\x1f\x8b":
        try:
            with gzip.GzipFile(fileobj=io.BytesIO(raw)) as g:
                raw = g.read(_MAX_BYTES + 1)
        except (OSError, EOFError) as exc:
            _fail(label, None, f"not a readable gzip file ({exc})")
        if len(raw) > _MAX_BYTES:
            _fail(label, None, f"larger than {_MAX_BYTES >> 20} MB uncompressed")
    try:
        return raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        _fail(label, None, f"not UTF-8 text (byte {exc.start})")


def _number(label, row, name, text, *, positive=True):
    try:
        v = float(text)
    except ValueError:
        from gyro_env._util.files import show
        _fail(label, row, f"{name} = {show(text)} is not a number")
    if not math.isfinite(v):
        _fail(label, row, f"{name} is {text.strip()} (a number is needed)")
    if positive and v <= 0.0:
        _fail(label, row, f"{name} = {v:g} must be positive")
    return v


def _csv_rows(text: str, label: str):
    """``(row, time text, hs, tp, dir or None)`` from the documented CSV."""
    reader = csv.reader(io.StringIO(text, newline=""))
    header = None
    for k, row in enumerate(reader, start=1):
        if not row or not "".join(row).strip() or row[0].lstrip().startswith("#"):
            continue
        if header is None:
            header = [c.strip().lower() for c in row]
            missing = [c for c in ("time", "hs_m", "tp_s") if c not in header]
            if missing:
                _fail(label, k, f"the header must name time, hs_m, tp_s (and optionally "
                                f"dir_deg, wind_m_s); missing {missing}")
            ix = {c: header.index(c) for c in header}
            continue
        if len(row) != len(header):
            _fail(label, k, f"{len(row)} fields, the header has {len(header)}")
        hs = _number(label, k, "hs_m", row[ix["hs_m"]])
        tp = _number(label, k, "tp_s", row[ix["tp_s"]])
        d = None
        if "dir_deg" in ix:
            d = _number(label, k, "dir_deg", row[ix["dir_deg"]], positive=False)
            if not 0.0 <= d <= 360.0:
                _fail(label, k, f"dir_deg = {d:g} must be within [0, 360]")
        yield k, row[ix["time"]].strip(), hs, tp, d
    if header is None:
        _fail(label, None, "no header line (time,hs_m,tp_s[,dir_deg])")


def _nora10_rows(text: str, label: str):
    """``(row, time text, hs, tp, dir)`` from NORA10 text: the total sea's HS, TP and DIRP
    (the first of the repeated HS / TP / DIRP columns)."""
    header = None
    for k, line in enumerate(text.splitlines(), start=1):
        f = line.split()
        if not f:
            continue
        if header is None:
            if f[:4] == ["YEAR", "M", "D", "H"]:
                header = f
                try:
                    ihs, itp, idir = header.index("HS"), header.index("TP"), header.index("DIRP")
                except ValueError:
                    _fail(label, k, "the NORA10 header has no HS, TP and DIRP columns")
            continue
        if len(f) != len(header):
            _fail(label, k, f"{len(f)} fields, the header has {len(header)}")
        try:
            y, mo, d, h = (int(x) for x in f[:4])
            when = f"{y:04d}-{mo:02d}-{d:02d}T{h:02d}"
        except ValueError:
            _fail(label, k, "the date (YEAR M D H) is not four integers")
        hs = _number(label, k, "HS", f[ihs])
        tp = _number(label, k, "TP", f[itp])
        di = _number(label, k, "DIRP", f[idir], positive=False)
        if not 0.0 <= di <= 360.0:
            _fail(label, k, f"DIRP = {di:g} must be within [0, 360] (a missing-value code?)")
        yield k, when, hs, tp, di
    if header is None:
        _fail(label, None, "no NORA10 header line (YEAR M D H ... HS TP ... DIRP)")


def read_record(path: str | Path, *, name: str | None = None, data: bytes | None = None,
                step_h: float | None = None) -> SeaRecord:
    """A sea-state record from a file (see the module docstring for the formats); ``step_h``
    the step the record must have (None: the step of its first two states, which every
    other step must equal). ``ValueError`` naming the file, the row and the field."""
    path = Path(path)
    label = path.name
    text = _text(path, label, data)
    nora = text.lstrip().upper().startswith("NORA10")
    rows = _nora10_rows(text, label) if nora else _csv_rows(text, label)
    n_rows, times, hs, tp, dirs = [], [], [], [], []
    for k, t, h, p, d in rows:
        if len(hs) >= MAX_RECORD_STATES:
            _fail(label, k, f"more than {MAX_RECORD_STATES} states (200 years at 3 h)")
        n_rows.append(k)
        times.append(t)
        hs.append(h)
        tp.append(p)
        dirs.append(d)
    if len(hs) < 8:
        _fail(label, None, f"{len(hs)} states: a record needs at least 8")
    try:
        tt = np.array(times, dtype="datetime64[s]")
    except ValueError:
        bad = next(i for i, t in enumerate(times) if not _is_time(t))
        from gyro_env._util.files import show
        _fail(label, n_rows[bad], f"time = {show(times[bad])} is not an ISO time "
                                  "(YYYY-MM-DDTHH[:MM])")
    dt = np.diff(tt).astype(np.int64)                     # seconds
    if step_h is not None:
        from gyro_env.params import check_number
        check_number("step_h", step_h, high=24.0 * 366, finite=True)
    step = int(round(3600 * step_h)) if step_h is not None else int(dt[0])
    for kind, bad in (("is not after the previous time (duplicate or out of order)",
                       dt <= 0),
                      (f"is not {step / 3600:g} h after the previous time (a gap or a wrong "
                       "step)", dt != step)):
        if bad.any():
            j = int(np.flatnonzero(bad)[0]) + 1
            _fail(label, n_rows[j], f"time {str(tt[j])[:16]} {kind}")
    have_dir = all(d is not None for d in dirs)
    return SeaRecord(name or path.stem.split(".")[0], tt, np.array(hs), np.array(tp),
                     np.array(dirs, float) if have_dir else None, step / 3600.0,
                     source=f"{path.name} ({'NORA10 text' if nora else 'CSV'})")


def _is_time(text: str) -> bool:
    try:
        np.datetime64(text, "s")
        return True
    except ValueError:
        return False


@functools.lru_cache(maxsize=None)
def nora10_record() -> SeaRecord:
    """The package's North Sea record (the NORA10 test record of metocean-stats, 1958-1979,
    3-hourly: 64 280 states; see the module docstring for its provenance and licence)."""
    f = _DATA / "nora10_test_record.csv.gz"
    rec = read_record(f, name="nora10")
    return SeaRecord(rec.name, rec.time, rec.hs_m, rec.tp_s, rec.dir_deg, rec.step_h,
                     source="NORA10 3-hourly hindcast, the test record of metocean-stats "
                            "1.2.0 (MIT licence), 1958-1979")


#: the shipped records by name
RECORDS = {"nora10": nora10_record}


def record_series(record: SeaRecord, scatter):
    """The record as the operability study's 3-hourly sequence on ``scatter``'s bins (a
    :class:`gyro_env.sea.climate.SyntheticSeries`; Hs continuous, its bin and the Tp column by
    the table's bin edges -- states beyond the table's last bins fall in them), so that
    :func:`gyro_env.agents.studies.operability.campaign` runs on the record. ``persistence_h`` is
    NaN: the record has its own."""
    from gyro_env.sea.climate import SyntheticSeries
    if abs(record.step_h - 3.0) > 1e-9:
        raise ValueError(f"the operability study's states are 3-hourly; {record.name} is "
                         f"every {record.step_h:g} h")
    # the table's inner bin edges: a state beyond the outer ones falls in the outer bin
    hb = np.searchsorted(scatter.hs_edges[1:-1], record.hs_m, side="right")
    tb = np.searchsorted(scatter.tp_edges[1:-1], record.tp_s, side="right")
    return SyntheticSeries(record.hs_m.astype(float), hb, tb, math.nan)


def fitted_persistence_h(record: SeaRecord, max_lag_h: float = 240.0) -> float:
    """The e-folding time (h) of the autocorrelation of the record's normal-score Hs (the
    quantity the synthetic series' AR(1) sets): the lag at which the sample
    autocorrelation first falls below ``1/e``, interpolated linearly between states."""
    from scipy.special import ndtri
    from scipy.stats import rankdata
    z = ndtri((rankdata(record.hs_m) - 0.5) / record.hs_m.size)
    z = z - z.mean()
    var = float(z @ z)
    for lag in range(1, int(max_lag_h / record.step_h) + 1):
        r = float(z[:-lag] @ z[lag:]) / var
        if r < math.exp(-1.0):
            prev = float(z[:-(lag - 1)] @ z[lag - 1:]) / var if lag > 1 else 1.0
            frac = (prev - math.exp(-1.0)) / (prev - r)
            return (lag - 1 + frac) * record.step_h
    return math.inf


def monthly(record: SeaRecord, values: np.ndarray) -> np.ndarray:
    """The mean of ``values`` (one per state) per calendar month: (12,), January first."""
    values = np.asarray(values, float)
    m = record.month
    return np.array([values[m == k].mean() if np.any(m == k) else math.nan
                     for k in range(1, 13)])


def _wrap(deg):
    """Angles to (-180, 180]."""
    return -((-np.asarray(deg, float) + 180.0) % 360.0 - 180.0)


def relative_headings(record: SeaRecord, vessel_heading_deg: float | str = "weathervane",
                      *, lag_h: float = 6.0) -> np.ndarray:
    """The waves' direction relative to the vessel's bow for each state (deg, 0: head seas,
    +-180: following seas; directions are where the waves come *from*, both in the same
    compass frame). ``vessel_heading_deg`` a compass heading held throughout, or
    ``"weathervane"``: the bow turned into the mean wave direction (vector mean) of the last
    ``lag_h`` hours before the state, as a DP vessel keeps it -- the relative heading is then
    how far the sea has turned since."""
    if record.dir_deg is None:
        raise ValueError(f"{record.name}: the record has no wave directions (dir_deg)")
    from gyro_env.params import check_number
    check_number("lag_h", lag_h, high=24.0 * 30, finite=True)
    d = np.radians(record.dir_deg)
    if vessel_heading_deg == "weathervane":
        k = max(1, int(round(lag_h / record.step_h)))
        c, s = np.cos(d), np.sin(d)
        cc = np.concatenate([[0.0], np.cumsum(c)])
        cs = np.concatenate([[0.0], np.cumsum(s)])
        i = np.arange(d.size)
        lo = np.maximum(i - k, 0)
        hi = np.maximum(i, 1)                       # the first state: its own direction
        mean = np.arctan2(cs[hi] - cs[lo], cc[hi] - cc[lo])
        heading = np.where(i == 0, d, mean)
        return _wrap(np.degrees(d - heading))
    from gyro_env.params import check_number
    h = check_number("vessel_heading_deg", vessel_heading_deg, low=-360.0, high=360.0,
                     strict=False, finite=True)
    return _wrap(record.dir_deg - h)


def heading_distribution(record: SeaRecord, vessel_heading_deg: float | str = "weathervane",
                         *, bin_deg: float = 15.0, lag_h: float = 6.0) -> dict:
    """The distribution of the relative heading (:func:`relative_headings`) in bins of
    ``bin_deg`` centred on 0 (head seas), with the share within +-15, +-30 and +-45 deg of
    head seas -- the heading range the 3-D env's ``heading_range_deg`` should cover."""
    from gyro_env.params import check_number
    check_number("bin_deg", bin_deg, high=180.0, finite=True)
    n = 360.0 / bin_deg
    if abs(n - round(n)) > 1e-9:
        raise ValueError(f"bin_deg must divide 360; got {bin_deg!r}")
    n = int(round(n))
    rel = relative_headings(record, vessel_heading_deg, lag_h=lag_h)
    shifted = (rel + 180.0 + bin_deg / 2.0) % 360.0 - bin_deg / 2.0    # bins centred on k*bin
    counts, _ = np.histogram(shifted, bins=n, range=(-bin_deg / 2.0, 360.0 - bin_deg / 2.0))
    centres = np.arange(n) * bin_deg - 180.0
    return {"vessel": vessel_heading_deg, "bin_deg": bin_deg,
            "centres_deg": centres.tolist(), "probability": (counts / rel.size).tolist(),
            "within_15_deg": float(np.mean(np.abs(rel) <= 15.0)),
            "within_30_deg": float(np.mean(np.abs(rel) <= 30.0)),
            "within_45_deg": float(np.mean(np.abs(rel) <= 45.0))}
