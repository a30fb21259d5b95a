"""The result's tables against the YAML and the CLI: res.accel.poses (one row per pose of
fit.poses, RMS of residual_after = rmse_after), the gyroscope's motions and both model
choices (the numbers `--json` and `--motions` print), res.diagnostics, cached blocks."""

import json
import re

import numpy as np
import pytest

import plumb
from conftest import EXAMPLE


@pytest.fixture(scope="module")
def cli_run(cli, tmp_path_factory):
    d = tmp_path_factory.mktemp("cli")
    yaml = d / "calib.yaml"
    args = ("calibrate", EXAMPLE, "--acc-model", "auto")
    cli(*args, "-q", "-o", yaml)
    js = json.loads(cli(*args, "-q", "--json").stdout)
    text = cli(*args, "--motions", "--poses").stdout
    return {"yaml": yaml.read_text(), "json": js, "text": text}


@pytest.fixture(scope="module")
def res():
    return plumb.calibrate(EXAMPLE, acc_model="auto")


def yaml_fit(text, block):
    """The `fit: {...}` line of a block of the calibration file, as a dict of strings."""
    part = text.split(f"{block}:", 1)[1]
    line = re.search(r"\n  fit: \{(.*)\}", part).group(1)
    return dict(kv.split(": ", 1) for kv in line.split(", "))


def test_poses_one_row_per_pose_and_rms_is_rmse_after(cli_run, res):
    poses = res.accel.poses
    fit = yaml_fit(cli_run["yaml"], "accelerometer")
    assert len(poses) == int(fit["poses"])
    rms = float(np.sqrt(np.mean(poses["residual_after"] ** 2)))
    assert rms == float(fit["rmse_after"])  # the file's numbers read back to the same double
    full = cli_run["json"]["calibration"]["accelerometer"]["fit"]
    assert rms == pytest.approx(full["rmse_after"], rel=1e-12)
    assert float(np.sqrt(np.mean(poses["residual_before"] ** 2))) == pytest.approx(
        full["rmse_before"], rel=1e-12)
    assert poses["mean"].shape == (len(poses), 3) and np.all(poses["std"] > 0)
    assert np.all(poses["t_end_s"] > poses["t_begin_s"]) and np.all(poses["samples"] > 0)
    assert poses["used"].all()
    held = poses["residual_held_out"][np.isfinite(poses["residual_held_out"])]
    assert float(np.sqrt(np.mean(held ** 2))) == pytest.approx(full["rmse_held_out"], rel=1e-12)


def test_poses_are_the_rows_the_cli_prints(cli_run, res):
    rows = re.findall(r"^\s+(\d+)\s+([\d.]+)-([\d.]+)\s+(\d+)\s+(-?[\d.]+)\s+(-?[\d.]+)$",
                      cli_run["text"], re.M)
    poses = res.accel.poses
    assert len(rows) == len(poses)
    for row, p in zip(rows, poses):
        assert int(row[3]) == p["samples"]
        assert float(row[5]) == pytest.approx(p["residual_after"], abs=1e-6)


def choice_rows(table):
    return [{"model": r["model"], "parameters": int(r["parameters"]),
             "rmse_fit": None if np.isnan(r["rmse_fit"]) else float(r["rmse_fit"]),
             "rmse_held_out": None if np.isnan(r["rmse_held_out"]) else float(r["rmse_held_out"]),
             "t": None if np.isnan(r["t_vs_simplest"]) else float(r["t_vs_simplest"]),
             "failure": r["failure"] or None, "chosen": bool(r["chosen"])} for r in table]


def test_model_choices_are_the_cli_json(cli_run, res):
    for table, key, t_key in ((res.accel.model_choice, "accel_model_choice", "t_vs_linear"),
                              (res.gyro.model_choice, "gyro_model_choice", "t_vs_simplest")):
        ours = choice_rows(table)
        theirs = cli_run["json"][key]
        assert len(ours) == len(theirs)
        for a, b in zip(ours, theirs):
            assert a["model"] == b["model"] and a["parameters"] == b["parameters"]
            assert a["chosen"] == b["chosen"] and a["failure"] == b["failure"]
            for x, y in ((a["rmse_fit"], b["rmse_fit"]), (a["rmse_held_out"], b["rmse_held_out"]),
                         (a["t"], b[t_key])):
                assert (x is None and y is None) or x == pytest.approx(y, rel=1e-12)
    assert res.accel.model_choice["chosen"].sum() == 1


def test_motions_are_the_rows_the_cli_prints(cli_run, res):
    rows = re.findall(r"^\s+(\d+)->(\d+)\s+([\d.]+)-([\d.]+)\s+([\d.]+)\s+([\d.]+)\s+([\d.]+)",
                      cli_run["text"], re.M)
    m = res.gyro.motions
    assert len(rows) == len(m) and len(m) > 0
    for row, r in zip(rows, m):
        assert int(row[0]) == r["from_pose"] + 1 and int(row[1]) == r["to_pose"] + 1
        assert float(row[4]) == pytest.approx(r["angle_deg"], abs=0.05)
        assert float(row[5]) == pytest.approx(r["residual_before_deg"], abs=5e-4)
        assert float(row[6]) == pytest.approx(r["residual_after_deg"], abs=5e-4)
    used = m[m["used"]]
    rms = float(np.sqrt(np.mean(used["residual_after_deg"] ** 2)))
    fit = cli_run["json"]["calibration"]["gyroscope"]["fit"]
    assert rms == pytest.approx(fit["residual_after_deg"], rel=1e-12)
    assert res.gyro.motions_used == len(used) == fit["motions"]
    chosen = res.gyro.model_choice[res.gyro.model_choice["chosen"]][0]
    held = used["residual_held_out_deg"]
    assert np.all(np.isfinite(held))
    assert float(np.sqrt(np.mean(held ** 2))) == pytest.approx(chosen["rmse_held_out"], rel=1e-9)


def test_diagnostics_carry_codes_in_the_order_of_the_run(res):
    d = res.diagnostics
    assert d, "the example's run notes its units"
    codes = {"units_detected", "units_not_stated", "still_start", "threshold_chosen",
             "model_given", "data_choice", "tumble_model", "saturation", "missing_direction",
             "weak_pose_set", "weakly_determined", "no_convergence", "motion_left_out",
             "gyro_bias", "model_choice", "alignment", "field_disturbed", "coverage", "other"}
    for x in d:
        assert x.code in codes and x.severity in ("note", "warning")
        assert x.sensor in ("log", "accelerometer", "gyroscope", "magnetometer")
        assert isinstance(x.message, str) and isinstance(x.values, dict)
    # The example is in raw counts: the first thing the run says is the units it found, with
    # the |a| that told them, as the CLI's note prints it.
    first = d[0]
    assert (first.code, first.severity, first.sensor) == ("units_detected", "note",
                                                         "accelerometer")
    assert first.message.startswith("accelerometer units: counts")
    assert f"{first.values['norm']:.6g}" in first.message
    assert any(x.code == "data_choice" for x in d)


def test_blocks_are_made_once_and_names_agree(res):
    cal = res.calibration
    assert res.calibration is cal and cal.accelerometer is cal.accelerometer
    assert cal.gyroscope.matrix.shape == (3, 3)
    assert plumb.UnsupportedFit is plumb.DataError
    same = plumb.calibrate(EXAMPLE, accel_model="auto", accel_data="auto")  # the other names
    assert same.accel.rmse_after == res.accel.rmse_after
    log = plumb.read_log(EXAMPLE, rate_hz=None, accel_units="counts")
    assert log.acc_units == log.accel_units == "counts" and log.accel is not None
    assert np.array_equal(log.accel, log.acc)
    assert "seed9" in plumb.calibrate.__doc__ and "accel_model" in plumb.calibrate.__doc__
