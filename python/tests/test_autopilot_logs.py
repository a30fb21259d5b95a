"""read_log on the autopilots' logs: a simulated DataFlash .bin (plumb simulate -o x.bin) and
the real ArduPilot fixture, read as the CLI reads them."""

import json

import numpy as np
import pytest

import plumb
from conftest import SOURCE_DIR, assert_close

REAL_BIN = SOURCE_DIR / "tests" / "data" / "dataflash" / "backend_log_80k.bin"


def test_a_simulated_dataflash_log_calibrates_as_the_cli_calibrates_it(cli, tmp_path):
    path = tmp_path / "protocol.bin"
    cli("simulate", "-q", "-o", path, "--seed", 5, "--units", "physical")
    log = plumb.read_log(path)
    assert len(log) > 0
    assert any(d.startswith("IMU: ") for d in log.decisions), log.decisions
    ours = plumb.calibrate(log, quiet=True).calibration.to_dict()
    theirs = json.loads(cli("calibrate", path, "-q", "--json").stdout)["calibration"]
    assert_close(ours, theirs, 1e-12)


def test_the_real_arducopter_log_is_read_by_instance(cli):
    imu0 = plumb.read_log(REAL_BIN, topic="IMU:0")
    imu1 = plumb.read_log(REAL_BIN, topic="IMU:1")
    assert len(imu0) > 0 and len(imu1) > 0
    assert not np.array_equal(imu0.accel, imu1.accel)
    with pytest.raises(plumb.InputError, match="IMU:7"):
        plumb.read_log(REAL_BIN, topic="IMU:7")
