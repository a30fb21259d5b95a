"""plumb.Store: sessions added from plumb.calibrate, read back as arrays, their repeatability
and drift, and the calibration for a time; the same store the CLI writes."""

import os

import numpy as np
import pytest

import plumb


def simulated(cli, tmp_path, seed, name):
    path = tmp_path / name
    cli("simulate", "-q", "-o", path, "--poses", 12, "--still-start", 10, "--hold", 3,
        "--move", 2, "--seed", seed)
    return path


def test_store_adds_reads_and_judges_sessions(cli, tmp_path):
    store = plumb.Store(tmp_path / "cal.db")
    ids = []
    for k in range(3):
        log = simulated(cli, tmp_path, 30 + k, f"rec{k}.csv")
        os.utime(log, (1.7e9 + 86400 * k, 1.7e9 + 86400 * k))
        ids.append(store.add(plumb.calibrate(log), device="imu-7"))
    assert ids == [1, 2, 3]
    assert store.devices() == ["imu-7"]
    s = store.sessions("imu-7")
    assert list(s["id"]) == ids
    np.testing.assert_array_equal(s["recorded_unix_s"], [1.7e9 + 86400 * k for k in range(3)])
    bias = s["parameters"]["accel.bias"]
    assert bias["names"] == ["b_x", "b_y", "b_z"]
    assert bias["value"].shape == (3, 3) and bias["covariance"].shape == (3, 3, 3)
    np.testing.assert_allclose(bias["sigma"] ** 2, np.diagonal(bias["covariance"], axis1=1, axis2=2))
    groups = {g["group"]: g for g in store.repeatability("imu-7")}
    assert groups["accel.bias"]["dof"] == 6 and groups["gyro.matrix"]["dof"] == 18
    assert all(0 <= g["p_value"] <= 1 for g in groups.values())
    assert len({d["session"] for d in store.drift("imu-7")}) == 2
    found = store.for_time("imu-7", 1.7e9 + 86400 + 1)
    assert found["session"] == 2
    assert isinstance(found["calibration"], plumb.Calibration)
    assert store.for_time("imu-7", 1.0) is None
    assert store.integrity_check() == "ok"
    # The CLI reads what Python wrote.
    out = cli("history", tmp_path / "cal.db").stdout
    assert "device imu-7: 3 sessions" in out


def test_bad_stores_are_input_errors(tmp_path):
    text = tmp_path / "notes.db"
    text.write_text("not a database\n")
    with pytest.raises(plumb.InputError, match="not a plumb calibration store"):
        plumb.Store(text)
    with pytest.raises(plumb.InputError, match="no such calibration store"):
        plumb.Store(tmp_path / "absent.db", read_only=True)
    store = plumb.Store(tmp_path / "cal.db")
    with pytest.raises(plumb.InputError, match="holds no sessions"):
        store.repeatability("imu-7")
