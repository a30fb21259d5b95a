"""plumb: calibrate an IMU's accelerometer, gyroscope and magnetometer without a turntable.

The C++ library underneath, with numpy arrays in and out::

    import numpy as np, plumb
    log = plumb.read_log("session.csv")           # the CLI's reading options as keywords
    log.t, log.acc, log.gyro, log.mag, log.temp   # (N,) / (N, 3) float64, None if absent
    res = plumb.calibrate(log, acc_model="auto")  # the CLI's calibrate options as keywords
    print(res.summary)                            # the text `plumb calibrate` prints
    cal = res.calibration
    cal.accelerometer.matrix, cal.accelerometer.bias, cal.accelerometer.sigma
    out = cal.apply(log)                          # a corrected plumb.Log
    cal.save("calib.yaml"); cal = plumb.load_calibration("calib.yaml")
    noise = plumb.noise(log)                      # .kalibr, .allan["gyro"].tau / .adev
    plumb.plan(poses=24, hold_s=3, rate_hz=100, accel_noise=150e-6, units="g")

    res.accel.poses, res.gyro.motions             # the fit's tables (numpy structured arrays)
    res.accel.model_choice, res.diagnostics       # the candidates; every note and warning

Errors are plumb.InputError (a ValueError: bad input, with the library's one-line message
naming the file, line and field) and plumb.DataError, also called plumb.UnsupportedFit (the
data cannot support the fit: the CLI's exit code 3). This package is thin: every computation
is the library's; the keyword options are the library's option registry's.
"""

import html as _html
import inspect as _inspect

from . import _plumb
from ._plumb import (
    AccelResult,
    Calibration,
    CalibrationResult,
    DataError,
    Diagnostic,
    GyroResult,
    InputError,
    Log,
    NoiseAnalysis,
    Replay,
    SensorBlock,
    Store,
    UnsupportedFit,
    __version__,
    load_calibration,
    replay,
)

__all__ = [
    "AccelResult",
    "Calibration",
    "CalibrationResult",
    "DataError",
    "Diagnostic",
    "GyroResult",
    "InputError",
    "Log",
    "NoiseAnalysis",
    "Replay",
    "SensorBlock",
    "Store",
    "UnsupportedFit",
    "__version__",
    "calibrate",
    "load_calibration",
    "noise",
    "plan",
    "read_log",
    "replay",
]


def _keyword_doc(summary, options, required=()):
    """A docstring listing `options` (the option registry's, or plan's): name, default,
    description with units, choices and other names, read from the library at import, so no
    default is written twice."""
    lines = [summary, "", "Keyword options (default, description with units):", ""]
    for o in options:
        shown = "required" if o["name"] in required else repr(o["default"])
        lines.append(f"    {o['name']} = {shown}")
        lines.append(f"        {o['doc']}")
        if o.get("aliases"):
            lines.append("        also accepted: " + ", ".join(
                f"{a!r} for {c!r}" for a, c in o["aliases"].items()))
        if o.get("other_names"):
            lines.append("        also spelt: " + ", ".join(o["other_names"]))
    return "\n".join(lines)


def _signature(options, first=(), required=()):
    params = [_inspect.Parameter(n, _inspect.Parameter.POSITIONAL_OR_KEYWORD,
                                 default=d) for n, d in first]
    for o in options:
        params.append(_inspect.Parameter(
            o["name"], _inspect.Parameter.KEYWORD_ONLY,
            default=_inspect.Parameter.empty if o["name"] in required else o["default"]))
    return _inspect.Signature(params)


_NO_DEFAULT = _inspect.Parameter.empty


def calibrate(log, **options):
    return _plumb.calibrate(log, **options)


def noise(log, **options):
    return _plumb.noise(log, **options)


def plan(**options):
    return _plumb.plan(**options)


def read_log(path=None, **options):
    return _plumb.read_log(path, **options)


calibrate.__doc__ = _keyword_doc(
    "Calibrates every sensor of `log` (a plumb.Log, or a path read with default options) as "
    "`plumb calibrate` does, and returns a plumb.CalibrationResult. accel_from also takes a "
    "plumb.Calibration.\n\nRaises InputError for bad input or options, DataError when the "
    "data cannot support a fit.",
    _plumb._calibrate_options())
calibrate.__signature__ = _signature(_plumb._calibrate_options(), first=(("log", _NO_DEFAULT),))
noise.__doc__ = _keyword_doc(
    "The noise analysis of a still recording `log` (a plumb.Log, or a path) as `plumb noise` "
    "does, streamed: returns a plumb.NoiseAnalysis (.kalibr, .allan, .axes, .save()). "
    "calibration also takes a plumb.Calibration; the reading options apply to a path.",
    _plumb._noise_options())
noise.__signature__ = _signature(_plumb._noise_options(), first=(("log", _NO_DEFAULT),))
read_log.__doc__ = _keyword_doc(
    "Reads a log as the CLI does: `path` one file with every column (CSV, whitespace text, or "
    "a bag: ROS 1 .bag, MCAP, ROS 2 bag folder or .db3), or accel=, gyro=, mag=: one file per "
    "sensor. Returns a plumb.Log; raises InputError (file, line, field) on bad input.",
    _plumb._read_options())
read_log.__signature__ = _signature(_plumb._read_options(), first=(("path", None),))
plan.__doc__ = _keyword_doc(
    "Expected 1-sigma of each accelerometer parameter (and, with gyro_noise, gyroscope "
    "parameter) for a protocol, before recording it, as `plumb plan` computes it. Returns a "
    "namespace: sigma {name: 1-sigma} (bias in `units`, scale relative, nonorthogonality in "
    "rad), extra_sigma, condition_number, worst_amplification, advice, ..., gyro.",
    _plumb._plan_options(), required=("accel_noise",))
plan.__signature__ = _signature(_plumb._plan_options(), required=("accel_noise",))


# Notebook display: the bound classes' _repr_html_ call these.

def _cell(v):
    if isinstance(v, float):
        return f"{v:.6g}"
    if isinstance(v, list):
        return "[" + ", ".join(_cell(x) for x in v) + "]"
    if isinstance(v, dict):
        return "; ".join(f"{k}: {_cell(x)}" for k, x in v.items())
    return str(v)


def _calibration_html(cal):
    """The calibration's blocks as tables (a notebook's display)."""
    d = cal.to_dict()
    parts = [f"<div><b>plumb calibration</b> ({_html.escape(str(d.get('generator', '')))})"]
    for name in ("accelerometer", "gyroscope", "magnetometer"):
        block = d.get(name)
        if block is None:
            continue
        rows = "".join(
            f"<tr><td style='text-align:left'>{_html.escape(k)}</td>"
            f"<td style='text-align:left;font-family:monospace'>{_html.escape(_cell(v))}</td></tr>"
            for k, v in block.items())
        parts.append(f"<h4>{name}</h4><table>{rows}</table>")
    parts.append("</div>")
    return "".join(parts)


def _result_html(res):
    """The calibration report (summary tables and plots) in an isolated frame, and the
    summary text."""
    doc = _html.escape(res.report_html(), quote=True)
    return (f"<iframe srcdoc=\"{doc}\" style=\"width:100%;height:900px;border:0\"></iframe>"
            f"<details><summary>summary</summary><pre>{_html.escape(res.summary)}</pre>"
            "</details>")
