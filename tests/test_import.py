"""Trial CSV import: column matching, units, validation messages, derived channels, real logs."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest
from helpers import DATA  # noqa: E402

from uuvgen.errors import InputError, UsageError
from uuvgen.io.artefact import read_trajectory, write_trajectory
from uuvgen.io.trial_csv import read_trial_csv
from uuvgen.nav.earth import radii

D = math.pi / 180

HEADER = "t_s,lat_deg,lon_deg,depth_m,roll_deg,pitch_deg,heading_deg"


def write_csv(tmp_path: Path, text: str, name: str = "trial.csv") -> Path:
    p = tmp_path / name
    p.write_text(text.strip() + "\n")
    return p


def simple_rows(n: int = 5, extra: str = "") -> str:
    rows = [f"{i:.1f},30.0,120.0,10.0,0.5,1.0,{(90 + i) % 360:.1f}{extra}" for i in range(n)]
    return "\n".join(rows)


# ---------------------------------------------------------------------------- matching


def test_columns_any_order_units_and_ignored(tmp_path):
    text = ("Heading_RAD,depth_m,pitch_deg,t_s,note,lon_deg,lat_deg,roll_deg,p_rps,q_dps,r_dps\n"
            "1.0,5,2,0,a,120,30,1,0.01,1,2\n"
            "1.1,5,2,1,b,120,30,1,0.01,1,2\n"
            "1.2,5,2,2,c,120,30,1,0.01,1,2\n")
    traj, rep = read_trial_csv(write_csv(tmp_path, text))
    nav = traj.nav
    np.testing.assert_allclose(nav.att[:, 2], [1.0, 1.1, 1.2])
    np.testing.assert_allclose(nav.att[:, 1], 2 * D)
    np.testing.assert_allclose(nav.lat, 30 * D)
    np.testing.assert_allclose(nav.rate_b[0], [0.01, 1 * D, 2 * D])
    assert rep.columns["heading"] == "Heading_RAD"
    assert rep.ignored == {"note": "not a uuvgen quantity"}
    assert traj.imu is None and traj.commands is None


def test_heading_stored_in_0_2pi(tmp_path):
    text = HEADER + "\n0,30,120,10,0,0,360\n1,30,120,10,0,0,-10\n2,30,120,10,0,0,370\n"
    traj, _ = read_trial_csv(write_csv(tmp_path, text))
    np.testing.assert_allclose(np.degrees(traj.nav.att[:, 2]), [0.0, 350.0, 10.0], atol=1e-9)
    assert np.all((traj.nav.att[:, 2] >= 0) & (traj.nav.att[:, 2] < 2 * np.pi))


def test_map_reads_another_column(tmp_path):
    text = (HEADER + ",vn_lmc_mps,ve_lmc_mps,vn_mps\n"
            + "\n".join(f"{i},30,120,10,0,0,90,1.5,-0.5,9" for i in range(4)))
    traj, rep = read_trial_csv(write_csv(tmp_path, text),
                               column_map={"vn_mps": "vn_lmc_mps", "ve": "ve_lmc_mps"})
    np.testing.assert_allclose(traj.nav.vel_n[:, :2], [[1.5, -0.5]] * 4)
    assert rep.columns["vn"] == "vn_lmc_mps"
    assert "superseded" in rep.ignored["vn_mps"]


def test_map_unit_from_target_when_column_has_none(tmp_path):
    text = "t_s,lat_deg,lon_deg,depth_m,roll_deg,pitch_deg,hdg\n0,30,120,1,0,0,45\n1,30,120,1,0,0,46\n"
    traj, _ = read_trial_csv(write_csv(tmp_path, text), column_map={"heading_deg": "hdg"})
    np.testing.assert_allclose(traj.nav.att[:, 2], [45 * D, 46 * D])
    with pytest.raises(UsageError, match="cannot tell the unit"):
        read_trial_csv(write_csv(tmp_path, text), column_map={"heading": "hdg"})
    with pytest.raises(UsageError, match="no column 'nope'"):
        read_trial_csv(write_csv(tmp_path, text), column_map={"heading_deg": "nope"})


def test_two_columns_for_one_quantity_is_an_error(tmp_path):
    text = HEADER + ",yaw_deg\n0,30,120,1,0,0,45,45\n1,30,120,1,0,0,46,46\n"
    with pytest.raises(InputError, match="heading_deg and yaw_deg both give heading"):
        read_trial_csv(write_csv(tmp_path, text))


# ---------------------------------------------------------------------------- validation


def test_missing_required_column(tmp_path):
    text = "t_s,lat_deg,lon_deg,depth_m,roll_deg,heading_deg\n0,30,120,1,0,45\n"
    with pytest.raises(InputError, match=r"trial.csv: missing required column pitch_deg"):
        read_trial_csv(write_csv(tmp_path, text))


def test_text_in_number_column_names_row_and_column(tmp_path):
    rows = simple_rows(5).splitlines()
    rows[2] = rows[2].rsplit(",", 1)[0] + ",abc"
    p = write_csv(tmp_path, HEADER + "\n" + "\n".join(rows))
    with pytest.raises(InputError) as exc:
        read_trial_csv(p)
    assert str(exc.value) == (f"{p}: row 4, column heading_deg: expected a number, got 'abc'")
    traj, rep = read_trial_csv(p, drop_invalid=True)
    assert len(traj.nav.t) == 4 and rep.rows_dropped == 1
    assert rep.dropped == {"heading_deg: not a number": 1}


def test_time_going_backwards(tmp_path):
    text = HEADER + "\n" + "\n".join([
        "0,30,120,1,0,0,45", "1,30,120,1,0,0,45", "3,30,120,1,0,0,45",
        "2,30,120,1,0,0,45", "4,30,120,1,0,0,45"])
    p = write_csv(tmp_path, text)
    with pytest.raises(InputError, match=r"row 5, column t_s: time goes backwards \(2 s after 3 s"):
        read_trial_csv(p)
    traj, rep = read_trial_csv(p, drop_invalid=True)
    np.testing.assert_array_equal(traj.nav.t, [0, 1, 3, 4])
    assert rep.dropped == {"t_s: time does not increase": 1}


def test_missing_and_out_of_range_values(tmp_path):
    text = HEADER + "\n" + "\n".join([
        "0,30,120,1,0,0,45", "1,,120,1,0,0,45", "2,30,120,1,0,95,45",
        "3,30,120,-30,0,0,45", "4,30,190,1,0,0,45", "5,30,120,1,0,0,45"])
    p = write_csv(tmp_path, text)
    with pytest.raises(InputError, match=r"row 3, column lat_deg: missing value \(empty\)"):
        read_trial_csv(p)
    traj, rep = read_trial_csv(p, drop_invalid=True)
    np.testing.assert_array_equal(traj.nav.t, [0, 5])
    assert rep.dropped == {"lat_deg: missing value": 1,
                           "lon_deg: outside [-180, 180] deg": 1,
                           "depth_m: outside [-20, 11000] m": 1,
                           "pitch_deg: outside [-90, 90] deg": 1}
    with pytest.raises(InputError, match=r"row 4, column pitch_deg: 95 is outside \[-90, 90\] deg"):
        read_trial_csv(write_csv(tmp_path, HEADER + "\n0,30,120,1,0,0,45\n1,30,120,1,0,0,45\n"
                                 "2,30,120,1,0,95,45\n"))


def test_range_override_and_optional_glitches(tmp_path):
    text = HEADER + ",u_mps\n" + "\n".join(
        [f"{i},30,120,1,0,{p},45,{u}" for i, (p, u) in
         enumerate([(0, 1.0), (50, 1.0), (0, 80.0), (0, 1.0)])])
    p = write_csv(tmp_path, text)
    traj, rep = read_trial_csv(p)                      # 50 deg pitch is valid; 80 m/s is a glitch
    assert rep.glitches == {"u_mps": 1} and len(traj.nav.t) == 4
    assert traj.nav.vel_b[2, 0] == 80.0                # kept, not altered
    with pytest.raises(InputError, match="50 is outside"):
        read_trial_csv(p, ranges={"pitch_deg": (-45, 45)})
    traj, rep = read_trial_csv(p, ranges={"pitch_deg": (-45, 45)}, drop_invalid=True)
    assert rep.rows_kept == 3


def test_empty_optional_values_are_filled(tmp_path):
    text = HEADER + ",rudder_deg,speed_est_mps\n" + "\n".join(
        ["0,30,120,1,0,0,45,1,", "1,30,120,1,0,0,45,,", "2,30,120,1,0,0,45,3,"])
    traj, rep = read_trial_csv(write_csv(tmp_path, text))
    np.testing.assert_allclose(traj.commands.rudder, np.radians([1, 2, 3]))
    assert rep.filled == {"rudder_deg": 1}
    assert "speed_est_mps" in rep.ignored


def test_bad_options(tmp_path):
    p = write_csv(tmp_path, HEADER + "\n" + simple_rows())
    with pytest.raises(UsageError, match="has a depth column"):
        read_trial_csv(p, depth=0.0)
    with pytest.raises(UsageError, match="stern-sign"):
        read_trial_csv(p, stern_sign=2)
    with pytest.raises(UsageError, match="not a known quantity"):
        read_trial_csv(p, ranges={"bogus_deg": (0, 1)})


def test_ragged_rows(tmp_path):
    text = HEADER + "\n" + simple_rows(3) + "\n9,30,120"
    p = write_csv(tmp_path, text)
    with pytest.raises(InputError, match="row 5: 3 fields, the header has 7"):
        read_trial_csv(p)
    _, rep = read_trial_csv(p, drop_invalid=True)
    assert rep.rows_kept == 3 and rep.dropped == {"wrong number of fields": 1}


# ---------------------------------------------------------------------------- derived channels


def test_assumed_depth(tmp_path):
    text = "t_s,lat_deg,lon_deg,roll_deg,pitch_deg,heading_deg,vn_mps,ve_mps\n" + "\n".join(
        f"{i},30,120,0,0,90,0,2" for i in range(4))
    p = write_csv(tmp_path, text)
    with pytest.raises(InputError, match="--depth 0m"):
        read_trial_csv(p)
    traj, rep = read_trial_csv(p, depth=0.0)
    assert np.all(traj.nav.depth == 0.0)
    assert rep.assumed and "depth = 0 m" in rep.assumed[0]
    assert json.loads(traj.attrs["assumed"]) == rep.assumed
    np.testing.assert_allclose(traj.nav.vel_n[:, 2], 0.0)
    np.testing.assert_allclose(traj.nav.vel_b, [[2, 0, 0]] * 4, atol=1e-12)   # heading 90: u = ve


def test_velocity_derived_from_position(tmp_path):
    # a straight run north-east at known NED velocity, unevenly sampled
    t = np.cumsum(np.r_[0, np.random.default_rng(0).uniform(0.5, 1.5, 60)])
    vn, ve, vd = 1.2, -0.7, 0.05
    lat0, lon0 = 30 * D, 120 * D
    r_m, r_n = radii(lat0)
    depth = 10 + vd * t
    h = -depth.mean()                                  # radii of the height (depth < 4 m apart)
    lat = lat0 + vn * t / (r_m + h)
    fine = np.linspace(0, t[-1], 200_001)              # lon: integrate ve / ((R_N + h) cos lat)
    lat_f = lat0 + vn * fine / (r_m + h)
    dlon = ve / ((radii(lat_f)[1] + h) * np.cos(lat_f))
    lon = lon0 + np.interp(t, fine, np.r_[0, np.cumsum(0.5 * (dlon[1:] + dlon[:-1]) * np.diff(fine))])
    hdg = math.degrees(math.atan2(ve, vn)) % 360
    rows = [",".join(repr(float(x)) for x in (a, np.degrees(b), np.degrees(c), d, 0, 0, hdg))
            for a, b, c, d in zip(t, lat, lon, depth, strict=True)]
    traj, rep = read_trial_csv(write_csv(tmp_path, HEADER + "\n" + "\n".join(rows)))
    assert any("from lat/lon/depth" in d for d in rep.derived)
    np.testing.assert_allclose(traj.nav.vel_n, [[vn, ve, vd]] * len(t), atol=1e-6)
    speed = math.sqrt(vn**2 + ve**2 + vd**2)
    np.testing.assert_allclose(np.linalg.norm(traj.nav.vel_b, axis=1), speed, atol=1e-6)
    assert rep.sampling["irregular"] is True
    assert json.loads(traj.attrs["sampling"])["irregular"] is True


def test_body_velocity_to_ned(tmp_path):
    text = HEADER + ",u_mps\n" + "\n".join(f"{i},30,120,1,0,0,180,2" for i in range(3))
    traj, rep = read_trial_csv(write_csv(tmp_path, text))
    np.testing.assert_allclose(traj.nav.vel_n, [[-2, 0, 0]] * 3, atol=1e-12)
    assert any("v, w = 0" in a for a in rep.assumed)


def test_commands_deflection_preferred_and_stern_sign(tmp_path):
    text = (HEADER + ",rudder_deg,rudder_cmd_deg,stern_cmd_deg,speed_cmd_mps\n"
            + "\n".join(f"{i},30,120,1,0,0,45,2,3,4,1.5" for i in range(3)))
    traj, rep = read_trial_csv(write_csv(tmp_path, text), stern_sign=-1)
    c = traj.commands
    np.testing.assert_array_equal(c.t, traj.nav.t)
    np.testing.assert_allclose(c.rudder, 2 * D)
    np.testing.assert_allclose(c.stern, -4 * D)
    np.testing.assert_allclose(c.speed, 1.5)
    assert any("deflection rudder_deg used" in s for s in rep.choices)
    assert "rudder_cmd_deg" in rep.ignored and traj.attrs["stern_sign"] == -1


def test_round_trip_through_artefact(tmp_path):
    traj, _ = read_trial_csv(write_csv(tmp_path, HEADER + ",p_dps,q_dps,r_dps\n" + simple_rows(
        4, ",0.1,0.2,0.3")))
    out = write_trajectory(tmp_path / "trial.h5", traj)
    back = read_trajectory(out)
    assert back.imu is None
    np.testing.assert_array_equal(back.nav.att, traj.nav.att)
    assert back.attrs["source_file"] == "trial.csv" and len(back.attrs["source_sha256"]) == 64


# ---------------------------------------------------------------------------- the real logs

REAL = [
    ("remus100_trialG_1hz.csv", {"stern_sign": -1}),
    ("remus100_trialA_1hz.csv", {"stern_sign": -1}),
    ("auv_nature1949_20220712_0_1_10hz.csv", {"depth": 0.0}),
    ("auv_nature1949_20220719_6_1_10hz.csv", {"depth": 0.0}),
    ("auv_nature1949_20230517_0_0_10hz.csv", {"depth": 0.0}),
    ("slocum_comet_2016-174_baltic.csv", {"drop_invalid": True}),
    ("slocum_sentinel_kolumbo_2019_8s.csv", {}),
]


@pytest.fixture(scope="module")
def data_dir() -> Path:
    if not DATA.is_dir():
        pytest.skip(f"the shared trial logs are not present ({DATA})")
    return DATA


@pytest.mark.parametrize(("name", "options"), REAL, ids=[r[0] for r in REAL])
def test_real_logs_import(data_dir, name, options):
    traj, rep = read_trial_csv(data_dir / name, **options)
    nav = traj.nav
    assert len(nav.t) == rep.rows_kept > 100
    assert np.all(np.diff(nav.t) > 0)
    assert np.all((nav.att[:, 2] >= 0) & (nav.att[:, 2] < 2 * np.pi))
    assert nav.vel_n.shape == (len(nav.t), 3) and np.all(np.isfinite(nav.vel_n))
    assert traj.attrs["source_file"] == name


def test_remus_log_matches_its_own_columns(data_dir):
    traj, rep = read_trial_csv(data_dir / "remus100_trialG_1hz.csv", stern_sign=-1)
    raw = np.genfromtxt(data_dir / "remus100_trialG_1hz.csv", delimiter=",", names=True)
    np.testing.assert_allclose(traj.nav.depth, raw["depth_m"])
    np.testing.assert_allclose(traj.commands.stern, -np.radians(raw["stern_deg"]))
    assert "rudder_cmd_deg" in rep.ignored and rep.sampling["irregular"] is False
    assert rep.sampling["median_dt_s"] == pytest.approx(1.0)


def test_comet_needs_drop_invalid_and_maps(data_dir):
    p = data_dir / "slocum_comet_2016-174_baltic.csv"
    with pytest.raises(InputError, match="column lat_deg: missing value"):
        read_trial_csv(p)
    traj, rep = read_trial_csv(p, drop_invalid=True, column_map={
        "vn_mps": "vn_lmc_mps", "ve_mps": "ve_lmc_mps", "rudder_deg": "fin_deg"})
    assert rep.rows_dropped == 323 and rep.sampling["irregular"] is True
    assert rep.columns["vn"] == "vn_lmc_mps" and traj.commands.rudder is not None


def test_sentinel_glitches_counted_and_rejectable(data_dir):
    p = data_dir / "slocum_sentinel_kolumbo_2019_8s.csv"
    _, rep = read_trial_csv(p)
    assert rep.glitches.get("u_mps", 0) >= 1          # the 80 m/s sample at the surfacing
    _, rep = read_trial_csv(p, ranges={"pitch_deg": (-45, 45)}, drop_invalid=True)
    assert rep.dropped == {"pitch_deg: outside [-45, 45] deg": 2}


# ---------------------------------------------------------------------------- time gaps


def _rows_with_times(times) -> str:
    return HEADER + "\n" + "\n".join(f"{t!r},30.0,120.0,10.0,0.5,1.0,90.0" for t in times)


def test_one_glitched_unix_time_stamp_is_refused_naming_row_and_gap(tmp_path):
    times = [float(i) for i in range(300)]
    times[-1] = 1.7e9  # the review's C1: the last row's clock jumps to Unix time
    p = write_csv(tmp_path, _rows_with_times(times))
    with pytest.raises(InputError) as exc:
        read_trial_csv(p)
    msg = str(exc.value)
    assert msg.startswith(f"{p}: row 301, column t_s: time jumps 1.7e+09 s after 298 s at row 300")
    assert "more than the 1000 s accepted (1000 x the median interval 1 s" in msg
    traj, _ = read_trial_csv(p, max_gap=2e9)  # accepted when asked for
    assert traj.nav.t[-1] == 1.7e9


@pytest.mark.parametrize(("dt", "gap", "ok"), [
    (1.0, 999.0, True), (1.0, 1001.0, False),      # 1000 median intervals
    (0.01, 599.0, True), (0.01, 601.0, False),     # at least 10 min in a fast log
    (1.0, 1e6, False),                             # the review's C2
])
def test_default_gap_limit(tmp_path, dt, gap, ok):
    times = [i * dt for i in range(50)] + [49 * dt + gap + i * dt for i in range(50)]
    p = write_csv(tmp_path, _rows_with_times(times))
    if ok:
        traj, rep = read_trial_csv(p)
        assert rep.sampling["max_dt_s"] == pytest.approx(gap)
    else:
        with pytest.raises(InputError, match=r"row 52, column t_s: time jumps .* at row 51, more than"):
            read_trial_csv(p)


def test_max_gap_option(tmp_path):
    times = [0.0, 1.0, 2.0, 12.0, 13.0, 14.0, 30.0]
    p = write_csv(tmp_path, _rows_with_times(times))
    with pytest.raises(InputError, match=r"row 5, column t_s: time jumps 10 s .* than the 5 s "
                                         r"accepted \(max_gap\) \[\+1 more\]"):
        read_trial_csv(p, max_gap=5.0)
    assert read_trial_csv(p, max_gap=16.0)[1].rows_kept == 7
    for bad in (0.0, -1.0, math.inf, math.nan):
        with pytest.raises(UsageError, match="max_gap must be a finite time > 0 s"):
            read_trial_csv(p, max_gap=bad)


def test_time_beyond_1e10_s_is_out_of_range(tmp_path):
    p = write_csv(tmp_path, _rows_with_times([-1e308, 1.0, 2.0]))   # the review's C3
    with pytest.raises(InputError, match=r"row 2, column t_s: -1e\+308 is outside \[-1e\+10, 1e\+10\] s"):
        read_trial_csv(p)
    p = write_csv(tmp_path, _rows_with_times([i * 1e300 for i in range(5)]))  # C5
    with pytest.raises(InputError, match=r"row 3, column t_s: 1e\+300 is outside"):
        read_trial_csv(p)
    p = write_csv(tmp_path, _rows_with_times([0.0, 1.0, 1.7e12, 3.0, 4.0]))  # Unix ms as s
    _, rep = read_trial_csv(p, drop_invalid=True)
    assert rep.rows_kept == 4 and rep.dropped == {"t_s: outside [-1e+10, 1e+10] s": 1}


def test_devices_are_refused_but_a_pipe_is_read(tmp_path):
    import os
    import threading

    with pytest.raises(InputError, match=r"/dev/zero: not a regular file \(a character device\)"):
        read_trial_csv("/dev/zero")
    with pytest.raises(InputError, match="is a directory, expected a CSV file"):
        read_trial_csv(tmp_path)
    text = (_rows_with_times([0.0, 1.0, 2.0]) + "\n").encode()
    r, w = os.pipe()

    def feed():
        with os.fdopen(w, "wb") as f:
            f.write(text)

    threading.Thread(target=feed, daemon=True).start()
    try:  # what `uuvgen import /dev/stdin` reads
        traj, rep = read_trial_csv(f"/dev/fd/{r}")
    finally:
        os.close(r)
    assert rep.rows_kept == 3 and np.allclose(traj.nav.t, [0, 1, 2])


def test_cli_import_gap_one_line_and_max_gap_quantity(tmp_path):
    import subprocess
    import sys

    times = [float(i) for i in range(20)] + [3619.0 + i for i in range(20)]
    p = write_csv(tmp_path, _rows_with_times(times))

    def run(*args):
        return subprocess.run([sys.executable, "-m", "uuvgen", "import", p, "-o",
                               tmp_path / "o.h5", "--force", *args], capture_output=True,
                              text=True)

    r = run("-q")
    assert r.returncode == 2 and len(r.stderr.strip().splitlines()) == 1, r.stderr
    assert "trial.csv: row 22, column t_s: time jumps 3600 s" in r.stderr
    assert not (tmp_path / "o.h5").exists()
    r = run("--max-gap", "2 h", "--json")
    assert r.returncode == 0, r.stderr
    assert json.loads(r.stdout)["sampling"]["max_dt_s"] == 3600.0
    r = run("--max-gap", "-1 min")
    assert r.returncode == 2 and "--max-gap: must be > 0 s" in r.stderr
