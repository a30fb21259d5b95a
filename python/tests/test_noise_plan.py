"""plumb.noise against `plumb noise`'s imu.yaml on a simulated still log; plumb.plan against
`plumb plan`."""

import re

import numpy as np
import pytest

import plumb


def kalibr_keys(text):
    keys = {}
    for line in text.splitlines():
        m = re.match(r"^(\w+): (\S+)", line)
        if m:
            v = m.group(2)
            keys[m.group(1)] = v if m.group(1) == "rostopic" else float(v)
    return keys


@pytest.fixture(scope="module")
def still(cli, tmp_path_factory):
    d = tmp_path_factory.mktemp("still")
    log = d / "still.csv"
    cli("simulate-still", "-o", log, "--hours", "0.05", "--seed", "7")
    cli("noise", log, "-o", d / "imu.yaml", "-q")
    return log, kalibr_keys((d / "imu.yaml").read_text())


def check_kalibr(k, ref):
    assert set(k) == set(ref)
    for key, v in ref.items():
        if key == "rostopic":
            assert k[key] == v
        else:  # imu.yaml holds 7 significant digits
            assert k[key] == pytest.approx(v, rel=1e-6), key


def test_noise_of_a_file_and_of_arrays_is_the_cli_imu_yaml(still):
    path, ref = still
    check_kalibr(plumb.noise(path).kalibr, ref)
    log = plumb.read_log(path)
    check_kalibr(plumb.noise(log).kalibr, ref)
    arrays = plumb.Log(t=log.t.copy(), acc=log.acc.astype(np.float64), gyro=log.gyro,
                       acc_units="m/s^2", gyro_units="rad/s")
    n = plumb.noise(arrays)
    check_kalibr(n.kalibr, ref)
    g = n.allan["gyro"]
    assert g.adev.shape == (len(g.tau), 3) and g.lo.shape == g.hi.shape == g.adev.shape
    assert np.all(np.diff(g.tau) > 0) and np.all(g.lo <= g.adev) and np.all(g.adev <= g.hi)
    assert kalibr_keys(n.kalibr_yaml)["gyroscope_noise_density"] == ref["gyroscope_noise_density"]


def test_plan_matches_the_cli(cli):
    p = plumb.plan(poses=24, hold_s=3, rate_hz=100, accel_noise=150e-6, units="g")
    out = cli("plan", "--poses", 24, "--hold", 3, "--rate", 100, "--accel-noise", 150e-6).stdout
    rows = dict(re.findall(r"^(b_\w|s_\w|t_\w\w)\s+(\S+)", out, re.M))
    assert rows
    for name, v in rows.items():
        scale = 1.0 if name.startswith("b_") else 1e6 if name.startswith("s_") else 1e3
        assert p.sigma[name] * scale == pytest.approx(float(v), rel=1e-3), name
    assert "rate_hz = 100.0" in plumb.plan.__doc__
