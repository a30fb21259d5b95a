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
    # The file holds 10 significant digits of the parameters, fewer of the fit's figures.
    loaded = plumb.load_calibration(cli_run["yaml"])
    assert_close(loaded.to_dict(), from_file.calibration.to_dict(), 1e-5, atol=1e-15)
    for key in ("bias", "scale", "nonorthogonality", "matrix"):
        np.testing.assert_allclose(getattr(loaded.accelerometer, key),
                                   getattr(from_file.calibration.accelerometer, key), rtol=1e-9)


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
