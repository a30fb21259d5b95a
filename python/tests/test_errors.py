"""Every exception type, from a bad file and from a refused fit, with the CLI's message."""

import numpy as np
import pytest

import plumb
from conftest import EXAMPLE


def test_bad_file_is_input_error_with_the_cli_line(cli, tmp_path):
    bad = tmp_path / "bad.csv"
    bad.write_text("t,ax,ay,az\n0,1,2,3\n0.01,1,2.2.2,3\n")
    with pytest.raises(plumb.InputError) as e:
        plumb.read_log(bad)
    assert isinstance(e.value, ValueError)
    assert "bad.csv:3" in str(e.value) and "'ay'" in str(e.value)
    r = cli("inspect", bad, check=False)
    assert r.returncode == 2 and str(e.value) in r.stderr


def test_missing_file_and_bad_options_are_input_errors(tmp_path):
    with pytest.raises(plumb.InputError):
        plumb.read_log(tmp_path / "absent.csv")
    with pytest.raises(plumb.InputError, match="acc_units"):
        plumb.read_log(EXAMPLE, acc_units="furlongs")
    with pytest.raises(plumb.InputError, match="acc_model"):
        plumb.calibrate(EXAMPLE, acc_model="cubic")
    with pytest.raises(plumb.InputError):
        plumb.calibrate(EXAMPLE, window=-1.0)
    with pytest.raises(TypeError):
        plumb.calibrate(EXAMPLE, no_such_option=1)


def test_bad_arrays_are_input_errors():
    with pytest.raises(plumb.InputError, match=r"\(N, 3\)"):
        plumb.Log(t=np.arange(3.0), acc=np.zeros((3, 2)))
    with pytest.raises(plumb.InputError, match="samples"):
        plumb.Log(t=np.arange(3.0), acc=np.zeros((4, 3)))
    with pytest.raises(plumb.InputError, match="increase"):
        plumb.Log(t=np.array([0.0, 1.0, 1.0]), acc=np.zeros((3, 3)))
    with pytest.raises(plumb.InputError) as e:
        plumb.Log(acc=np.zeros((3, 3)))
    assert "rate" in e.value.remedy
    assert len(plumb.Log(acc=np.zeros((5, 3)), rate=100).t) == 5


def test_refused_fit_is_unsupported_fit_with_the_cli_line(cli, tmp_path):
    # Only the still start of the example: no poses to fit.
    lines = open(EXAMPLE).read().splitlines()[:2500]
    short = tmp_path / "still_only.csv"
    short.write_text("\n".join(lines) + "\n")
    with pytest.raises(plumb.UnsupportedFit) as e:
        plumb.calibrate(plumb.read_log(short))
    assert not isinstance(e.value, ValueError)
    r = cli("calibrate", short, check=False)
    assert r.returncode == 3 and str(e.value) in r.stderr
    with pytest.raises(plumb.UnsupportedFit):
        plumb.plan(poses=5, accel_noise=150e-6)
