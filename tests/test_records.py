"""Sea-state records as sites: the reader's checks, the shipped NORA10 extract, weather
windows and campaigns on the record by start month, and the persistence fitted to it.

The bugs each test would catch: a gap or a duplicate time accepted (windows spanning a
missing day; a campaign counted twice); the NORA10 reader taking the wind sea's or the
swell's HS/TP columns instead of the total sea's (they repeat in the header); a
persistence estimate off by a state (the lag counted from 0 or 1); months mislabelled
(January as month 0); record campaigns starting at random rather than at every state."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from gyro_env import cli
from gyro_env.sea.records import fitted_persistence_h, monthly, nora10_record, read_record, record_series


def _csv(tmp_path, rows, header="time,hs_m,tp_s,dir_deg") -> Path:
    f = tmp_path / "rec.csv"
    f.write_text("# a test record\n" + header + "\n" + "\n".join(rows) + "\n")
    return f


def _rows(n=10, start="2000-01-01T00", step_h=3, hs=1.0):
    t0 = np.datetime64(start, "s")
    return [f"{str(t0 + np.timedelta64(int(3600 * step_h * k), 's'))[:13]},{hs},{7.0},{180}"
            for k in range(n)]


@pytest.mark.parametrize("edit, msg", [
    (lambda r: r[:4] + r[5:], r"row 7: time 2000-01-01T15:00 is not 3 h after"),   # a gap
    (lambda r: r[:5] + [r[4]] + r[5:], r"row 8: time .* is not after the previous"),
    (lambda r: r[:3] + [r[4], r[3]] + r[5:], r"is not after the previous time"),
    (lambda r: r[:2] + [r[2].replace(",1.0,", ",nan,")] + r[3:], r"row 5: hs_m is nan"),
    (lambda r: r[:2] + [r[2].replace(",1.0,", ",-1,")] + r[3:], r"hs_m = -1 must be positive"),
    (lambda r: r[:2] + [r[2].replace(",7.0,", ",x,")] + r[3:], r"tp_s = 'x' is not a number"),
    (lambda r: r[:2] + [r[2].replace(",180", ",400")] + r[3:], r"dir_deg = 400 must be"),
    (lambda r: r[:2] + ["2000-13-45T00,1,7,1"] + r[3:], r"is not an ISO time"),
    (lambda r: r[:2] + ["2000-01-01T06,1,7"] + r[3:], r"row 5: 3 fields, the header has 4"),
    (lambda r: r[:3], r"3 states: a record needs at least 8"),
])
def test_bad_records_are_refused_naming_the_row_and_field(tmp_path, edit, msg):
    f = _csv(tmp_path, edit(_rows()))
    with pytest.raises(ValueError, match=msg):
        read_record(f)


def test_a_wrong_step_and_a_missing_column_are_refused(tmp_path):
    with pytest.raises(ValueError, match="is not 3 h after"):
        read_record(_csv(tmp_path, _rows(step_h=1)), step_h=3.0)
    with pytest.raises(ValueError, match=r"missing \['tp_s'\]"):
        read_record(_csv(tmp_path, [r.rsplit(",", 2)[0] for r in _rows()], header="time,hs_m"))


def test_the_shipped_nora10_record():
    r = nora10_record()
    assert r.hs_m.size == 64280 and r.step_h == 3.0
    assert str(r.time[0])[:13] == "1958-01-01T00" and str(r.time[-1])[:13] == "1979-12-31T21"
    # the first row of the source file: total sea HS 1.9, TP 9.2, DIRP 317 (the wind sea's
    # are 0.3 / 3.2 / 2, the swell's 1.9 / 9.2 / 317)
    assert (r.hs_m[0], r.tp_s[0], r.dir_deg[0]) == (1.9, 9.2, 317.0)
    assert r.hs_m[1] == 1.8 and r.dir_deg[1] == 2.0
    assert r.month[0] == 1 and r.month[-1] == 12
    winter, summer = monthly(r, r.hs_m)[[0, 6]]
    assert winter > 2.0 * summer                          # a North Sea record has seasons
    assert (Path(__file__).resolve().parents[1] / "gyro_env" / "data" /
            "nora10_test_record.LICENSE.txt").read_text().startswith("MIT License")


def test_the_nora10_text_format_reads_the_total_sea(tmp_path):
    head = [" NORA10 DATA", " LATITUDE: XXX, LONGITUDE:   XXX", "  WIND  TOTAL SEA  WIND SEA",
            "YEAR  M  D  H   W10   HS   TP DIRP   HS   TP DIRP"]
    body = [f"2001  2  {1 + k // 8:d} {3 * (k % 8):2d}  5.0  {1.0 + 0.1 * k:.1f}  8.0 200.  "
            f"0.2  3.0  10." for k in range(16)]
    f = tmp_path / "nora.txt"
    f.write_text("\n".join(head + body) + "\n")
    r = read_record(f)
    np.testing.assert_allclose(r.hs_m, 1.0 + 0.1 * np.arange(16))
    assert np.all(r.tp_s == 8.0) and np.all(r.dir_deg == 200.0) and r.step_h == 3.0


def test_the_fitted_persistence_recovers_an_ar1s_time_scale():
    # an AR(1) with e-folding time 60 h at 3 h steps, as the synthetic series makes it
    rng = np.random.default_rng(0)
    rho = math.exp(-3.0 / 60.0)
    z = np.zeros(200_000)
    e = rng.standard_normal(z.size)
    for k in range(1, z.size):
        z[k] = rho * z[k - 1] + math.sqrt(1 - rho * rho) * e[k]
    from gyro_env.sea.records import SeaRecord
    t = np.datetime64("2000-01-01T00", "s") + np.arange(z.size) * np.timedelta64(3, "h")
    rec = SeaRecord("ar1", t, np.exp(0.3 * z), np.full(z.size, 7.0))
    assert fitted_persistence_h(rec) == pytest.approx(60.0, rel=0.05)
    assert fitted_persistence_h(nora10_record()) == pytest.approx(86.1, abs=0.1)


def test_campaigns_on_a_record_start_at_every_state_and_see_the_seasons():
    from gyro_env.agents.studies.operability import record_campaign
    from gyro_env.sea.climate import site
    sc = site("north-sea")
    r = nora10_record()
    lim = np.full(len(sc.tp_s), 2.0)
    out = record_campaign(r, sc, lim, 12.0, 20)
    assert out["starts"] == r.hs_m.size // 2 and out["unfinished"] == 0
    by = out["by_month"]
    ok = r.hs_m <= 2.0
    for m in (1, 7):
        assert by["workable_share"][m - 1] == pytest.approx(ok[r.month == m].mean())
    days = by["campaign_days_by_start_month"]
    assert days[5] < days[10]                 # June's starts finish before November's
    s = record_series(r, sc)
    assert s.hs_m.size == r.hs_m.size and math.isnan(s.persistence_h)


def test_the_operability_command_takes_a_record(tmp_path, capsys):
    res = Path(__file__).resolve().parents[1] / "docs" / "results" / "operability" / "results.json"
    out = tmp_path / "o"
    assert cli.main(["operability", "--from-results", str(res), "--record", "nora10",
                     "--out", str(out)]) == 0
    text = (out / "report.md").read_text()
    assert "## On the record" in text and (out / "seasons.png").is_file()
    bad = tmp_path / "bad.csv"
    bad.write_text("time,hs_m,tp_s\n2000-01-01T00,1,7\n2000-01-01T00,1,7\n")
    rc = cli.main(["operability", "--from-results", str(res), "--record", str(bad),
                   "--out", str(tmp_path / "o2")])
    err = capsys.readouterr().err
    assert rc == 2 and "bad.csv" in err and len(err.strip().splitlines()) == 1


def _turning_record(directions):
    from gyro_env.sea.records import SeaRecord
    n = len(directions)
    t = np.datetime64("2000-01-01T00", "s") + np.arange(n) * np.timedelta64(3, "h")
    return SeaRecord("turn", t, np.ones(n), np.full(n, 7.0), np.asarray(directions, float))


def test_relative_headings_fixed_and_weathervaning():
    from gyro_env.sea.records import heading_distribution, relative_headings
    steady = _turning_record([250.0] * 20)
    assert np.allclose(relative_headings(steady, "weathervane"), 0.0)
    assert np.allclose(relative_headings(steady, 200.0), 50.0)
    assert np.allclose(relative_headings(steady, 90.0), 160.0)
    assert np.allclose(relative_headings(steady, 40.0), -150.0)        # wrapped to (-180, 180]
    # the sea turns by 90 deg at state 10: a weathervaning vessel meets it 90 deg off, then
    # turns with it (mean direction of the last 6 h = 2 states)
    turn = _turning_record([0.0] * 10 + [90.0] * 10)
    rel = relative_headings(turn, "weathervane", lag_h=6.0)
    assert rel[9] == pytest.approx(0.0) and rel[10] == pytest.approx(90.0)
    assert rel[11] == pytest.approx(45.0) and rel[12] == pytest.approx(0.0, abs=1e-9)
    h = heading_distribution(steady, 200.0, bin_deg=10.0)
    assert sum(h["probability"]) == pytest.approx(1.0)
    assert h["probability"][h["centres_deg"].index(50.0)] == pytest.approx(1.0)
    nora = heading_distribution(nora10_record())
    assert nora["within_30_deg"] > 0.8 > heading_distribution(nora10_record(), 0.0)["within_30_deg"]


def test_bad_directions_steps_and_starts_are_refused(tmp_path):
    head = [" NORA10 DATA", "x", "x", "YEAR  M  D  H   HS   TP DIRP"]
    body = [f"2001  2  {1 + k // 8:d} {3 * (k % 8):2d}  1.0  8.0 {(-999 if k == 3 else 200)}."
            for k in range(16)]
    f = tmp_path / "nora.txt"
    f.write_text("\n".join(head + body) + "\n")
    with pytest.raises(ValueError, match=r"row 8: DIRP = -999 must be within \[0, 360\]"):
        read_record(f)
    with pytest.raises(ValueError, match="step_h"):
        read_record(_csv(tmp_path, _rows()), step_h=float("nan"))
    from gyro_env.agents.studies.operability import campaign
    from gyro_env.sea.climate import site
    s = record_series(nora10_record(), site("north-sea"))
    lim = np.full(len(site("north-sea").tp_s), 2.0)
    for bad in ([-2], [], [s.hs_m.size], [1.5]):
        with pytest.raises(ValueError, match="start_states"):
            campaign(s, lim, 12.0, 5, start_states=np.array(bad))
    from gyro_env.sea.records import heading_distribution
    with pytest.raises(ValueError, match="bin_deg must divide 360"):
        heading_distribution(nora10_record(), bin_deg=7.0)
