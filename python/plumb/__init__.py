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

Errors are plumb.InputError (a ValueError: bad input, with the library's one-line message
naming the file, line and field) and plumb.UnsupportedFit (the data cannot support the fit:
the CLI's exit code 3). This package is thin: every computation is the library's.
"""

import html as _html
import inspect as _inspect
import json as _json

import numpy as _np

from . import _plumb
from ._plumb import (
    Calibration,
    CalibrationResult,
    InputError,
    Log,
    NoiseAnalysis,
    UnsupportedFit,
    __version__,
    load_calibration,
    read_log,
)

__all__ = [
    "Calibration",
    "CalibrationResult",
    "InputError",
    "Log",
    "NoiseAnalysis",
    "SensorBlock",
    "UnsupportedFit",
    "__version__",
    "calibrate",
    "load_calibration",
    "noise",
    "plan",
    "read_log",
]


def _keyword_doc(summary, options, required=()):
    """A docstring listing `options` [(name, default, description)], read from the library's
    options structs at import, so no default is written twice."""
    lines = [summary, "", "Keyword options (default, description with units):", ""]
    for name, default, doc in options:
        shown = "required" if name in required else repr(default)
        lines.append(f"    {name} = {shown}")
        lines.append(f"        {doc}")
    return "\n".join(lines)


def _signature(options, first=(), required=()):
    params = [_inspect.Parameter(n, _inspect.Parameter.POSITIONAL_OR_KEYWORD) for n in first]
    for name, default, _ in options:
        params.append(_inspect.Parameter(
            name, _inspect.Parameter.KEYWORD_ONLY,
            default=_inspect.Parameter.empty if name in required else default))
    return _inspect.Signature(params)


def calibrate(log, **options):
    return _plumb.calibrate(log, **options)


def noise(log, **options):
    return _plumb.noise(log, **options)


def plan(**options):
    return _plumb.plan(**options)


calibrate.__doc__ = _keyword_doc(
    "Calibrates every sensor of `log` (a plumb.Log, or a path read with default options) as "
    "`plumb calibrate` does, and returns a plumb.CalibrationResult.\n\nRaises InputError for "
    "bad input or options, UnsupportedFit when the data cannot support a fit.",
    _plumb._calibrate_options())
calibrate.__signature__ = _signature(_plumb._calibrate_options(), first=("log",))
noise.__doc__ = _keyword_doc(
    "The noise analysis of a still recording `log` (a plumb.Log, or a path) as `plumb noise` "
    "does, streamed: returns a plumb.NoiseAnalysis (.kalibr, .allan, .axes, .save()).",
    _plumb._noise_options())
noise.__signature__ = _signature(_plumb._noise_options(), first=("log",))
plan.__doc__ = _keyword_doc(
    "Expected 1-sigma of each accelerometer parameter (and, with gyro_noise, gyroscope "
    "parameter) for a protocol, before recording it, as `plumb plan` computes it. Returns a "
    "namespace: sigma {name: 1-sigma} (bias in `units`, scale relative, nonorthogonality in "
    "rad), extra_sigma, condition_number, worst_amplification, advice, ..., gyro.",
    _plumb._plan_options(), required=("accel_noise",))
plan.__signature__ = _signature(_plumb._plan_options(), required=("accel_noise",))


def _as_value(v):
    """Lists of numbers become float64 arrays, mappings stay mappings of such values."""
    if isinstance(v, dict):
        return {k: _as_value(x) for k, x in v.items()}
    if isinstance(v, list) and v and all(
            isinstance(x, (int, float, type(None), list)) for x in v):
        return _np.array(v, dtype=float)
    return v


class SensorBlock:
    """One sensor's block of a Calibration, read-only: the calibration file's keys as
    attributes (numbers, strings, float64 arrays for vectors and matrices, dicts for sigma
    and fit). accelerometer: model, input_units, output_units, bias, scale,
    nonorthogonality, matrix (T*S: calibrated = matrix @ (raw - bias)), sigma, fit and the
    extended models' terms; gyroscope: bias, matrix (calibrated = matrix @ (raw - bias)),
    sigma, fit; magnetometer: offset, matrix, field_norm, aligned_to_accelerometer, dip_deg,
    sigma, fit."""

    def __init__(self, name, block):
        self._name = name
        self._block = block

    def __getattr__(self, key):
        try:
            return _as_value(self._block[key])
        except KeyError:
            raise AttributeError(f"the {self._name} block has no '{key}'") from None

    def __dir__(self):
        return list(self._block) + ["to_dict"]

    def keys(self):
        """The block's keys, in the file's order."""
        return list(self._block)

    def to_dict(self):
        """The block as plain Python types (JSON-serialisable)."""
        return _json.loads(_json.dumps(self._block))

    def __repr__(self):
        return f"<plumb.SensorBlock {self._name}: {', '.join(self._block)}>"


def _block_property(name):
    def get(self):
        block = _json.loads(self.to_json()).get(name)
        return None if block is None else SensorBlock(name, block)

    return property(get, doc=f"The {name} block (plumb.SensorBlock), None when absent.")


def _to_dict(self):
    """The calibration as plain Python types (JSON-serialisable): the calibration file's keys
    and nesting, every number at full precision (None where it is not finite)."""
    return _json.loads(self.to_json())


def _cell(v):
    if isinstance(v, float):
        return f"{v:.6g}"
    if isinstance(v, list):
        return "[" + ", ".join(_cell(x) for x in v) + "]"
    if isinstance(v, dict):
        return "; ".join(f"{k}: {_cell(x)}" for k, x in v.items())
    return str(v)


def _calibration_html(self):
    """The calibration's blocks as tables (a notebook's display)."""
    d = self.to_dict()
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


def _result_html(self):
    """The calibration report (summary tables and plots) in an isolated frame, and the
    summary text."""
    doc = _html.escape(self.report_html(), quote=True)
    return (f"<iframe srcdoc=\"{doc}\" style=\"width:100%;height:900px;border:0\"></iframe>"
            f"<details><summary>summary</summary><pre>{_html.escape(self.summary)}</pre>"
            "</details>")


Calibration.accelerometer = _block_property("accelerometer")
Calibration.gyroscope = _block_property("gyroscope")
Calibration.magnetometer = _block_property("magnetometer")
Calibration.to_dict = _to_dict
Calibration._repr_html_ = _calibration_html
Calibration.__repr__ = lambda self: "<plumb.Calibration: {}>".format(", ".join(
    n for n in ("accelerometer", "gyroscope", "magnetometer")
    if getattr(self, n) is not None))
CalibrationResult._repr_html_ = _result_html
CalibrationResult.__repr__ = lambda self: f"<plumb.CalibrationResult of {self.log.source}>"
