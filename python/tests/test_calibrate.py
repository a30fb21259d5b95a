"""plumb.calibrate from read_log and from numpy arrays against `plumb calibrate`, the
calibration file, apply against `plumb apply`, and the notebook display."""

import json

import numpy as np
import pytest

import plumb
from conftest import EXAMPLE, assert_close


@pytest.fixture(scope="module")
def cli_run(cli, tmp_path_factory):
    d = tmp_path_factory.mktemp("cli")
    yaml = d / "calib.yaml"
    summary = cli("calibrate", EXAMPLE, "-q", "-o", yaml).stdout
    js = json.loads(cli("calibrate", EXAMPLE, "-q", "--json").stdout)
    corrected = d / "corrected.csv"
    cli("apply", yaml, EXAMPLE, "-o", corrected)
    return {"yaml": yaml, "summary": summary, "json": js, "corrected": corrected, "dir": d}


@pytest.fixture(scope="module")
def from_file():
    return plumb.calibrate(plumb.read_log(EXAMPLE), quiet=True)


def test_read_log_gives_the_cli_blocks_to_1e12(cli_run, from_file):
    assert_close(from_file.calibration.to_dict(), cli_run["json"]["calibration"], 1e-12)


def test_arrays_give_the_cli_blocks_to_1e12(cli_run):
    data = np.loadtxt(EXAMPLE, delimiter=",", skiprows=1)
    # Column slices (strided), counts as int16 and Fortran order: converted only as needed.
    acc = data[:, 1:4].astype(np.int16)
    gyro = np.asfortranarray(data[:, 4:7])
    log = plumb.Log(t=data[:, 0], acc=acc, gyro=gyro, source=EXAMPLE)
    assert log.acc.dtype == np.float64 and log.acc.shape == (len(data), 3)
    assert np.array_equal(log.gyro, data[:, 4:7]) and not log.acc.flags.writeable
    res = plumb.calibrate(log)
    assert_close(res.calibration.to_dict(), cli_run["json"]["calibration"], 1e-12)


def test_summary_is_the_cli_text(cli_run, from_file):
    assert from_file.summary == cli_run["summary"]


def test_save_writes_the_cli_file_and_loads_back(cli_run, from_file, tmp_path):
    path = tmp_path / "py.yaml"
    from_file.calibration.save(path)
    assert path.read_text() == cli_run["yaml"].read_text()
    # The CLI's file read back gives the numbers of the same fit made here (to the 1e-12 the
    # two runs agree to; the file itself is lossless, see the next test).
    loaded = plumb.load_calibration(cli_run["yaml"])
    assert_close(loaded.to_dict(), from_file.calibration.to_dict(), 1e-12, atol=1e-15)


def test_blocks_are_arrays(from_file):
    cal = from_file.calibration
    a = cal.accelerometer
    assert a.matrix.shape == (3, 3) and a.bias.shape == (3,)
    np.testing.assert_allclose(a.matrix, np.tril(a.matrix))  # T*S: lower triangular
    assert set(a.sigma) >= {"bias", "scale", "nonorthogonality"}
    assert cal.gyroscope.matrix.shape == (3, 3) and cal.magnetometer is None
    json.dumps(cal.to_dict())  # plain Python types


def test_apply_matches_plumb_apply(cli_run):
    log = plumb.read_log(EXAMPLE)
    out = plumb.load_calibration(cli_run["yaml"]).apply(log)  # the file `plumb apply` took
    cli_out = np.loadtxt(cli_run["corrected"], delimiter=",", skiprows=1)
    # The CLI writes 9 significant digits (values of order 1 g and 1 rad/s).
    np.testing.assert_allclose(out.acc, cli_out[:, 1:4], rtol=1e-8, atol=1e-9)
    np.testing.assert_allclose(out.gyro, cli_out[:, 4:7], rtol=1e-8, atol=1e-9)
    assert np.array_equal(out.t, log.t)
    assert out.acc_units == "g" and out.gyro_units == "rad/s"


def test_options_and_help(from_file):
    doc = plumb.calibrate.__doc__
    assert "acc_model = 'linear'" in doc and "window = 1.0" in doc and "[s]" in doc
    assert "gyro_model = 'auto'" in doc and "gyro_bias = 'auto'" in doc
    res = plumb.calibrate(plumb.read_log(EXAMPLE), output_units="m/s^2", gyro_output_units="deg/s")
    assert res.calibration.accelerometer.output_units == "m/s^2"
    np.testing.assert_allclose(res.calibration.accelerometer.scale,
                               from_file.calibration.accelerometer.scale * 9.80665, rtol=1e-6)


def test_notebook_display(from_file):
    assert "accelerometer" in from_file.calibration._repr_html_()
    html = from_file._repr_html_()
    assert html.startswith("<iframe") and "&lt;svg" in html


def _numbers(v):
    """Every number of a block, flattened in order (lists, dicts and arrays walked)."""
    if isinstance(v, dict):
        return [x for k in sorted(v) for x in _numbers(v[k])]
    if isinstance(v, (list, tuple, np.ndarray)):
        return [x for item in v for x in _numbers(item)]
    return [v] if isinstance(v, float) else []


def test_save_then_load_is_the_same_numbers(from_file, tmp_path):
    # Every number written reads back to the same double: the calibration file is lossless.
    cal = from_file.calibration
    path = tmp_path / "c.yaml"
    cal.save(path)
    back = plumb.load_calibration(path)
    for name in ("accelerometer", "gyroscope"):
        a, b = getattr(cal, name).to_dict(), getattr(back, name).to_dict()
        assert _numbers(a) and _numbers(a) == _numbers(b), name
