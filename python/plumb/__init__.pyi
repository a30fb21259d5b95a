# Type stubs of the plumb package (the C++ module plumb._plumb and its thin Python layer).
from os import PathLike
from types import SimpleNamespace
from typing import Any, Optional, Union

import numpy as np
import numpy.typing as npt

__version__: str
_Path = Union[str, "PathLike[str]"]
_Array = npt.ArrayLike
_F64 = npt.NDArray[np.float64]

class InputError(ValueError):
    remedy: str

class DataError(RuntimeError):
    remedy: str

UnsupportedFit = DataError

class Diagnostic:
    @property
    def code(self) -> str: ...
    @property
    def severity(self) -> str: ...
    @property
    def sensor(self) -> str: ...
    @property
    def message(self) -> str: ...
    @property
    def values(self) -> dict[str, float]: ...

class Log:
    def __init__(
        self,
        *,
        t: Optional[_Array] = ...,
        acc: Optional[_Array] = ...,
        gyro: Optional[_Array] = ...,
        mag: Optional[_Array] = ...,
        temp: Optional[_Array] = ...,
        mag_t: Optional[_Array] = ...,
        rate: Optional[float] = ...,
        acc_units: Optional[str] = ...,
        gyro_units: Optional[str] = ...,
        mag_units: Optional[str] = ...,
        source: str = ...,
    ) -> None: ...
    @property
    def t(self) -> _F64: ...
    @property
    def acc(self) -> Optional[_F64]: ...
    @property
    def accel(self) -> Optional[_F64]: ...
    @property
    def gyro(self) -> Optional[_F64]: ...
    @property
    def mag(self) -> Optional[_F64]: ...
    @property
    def mag_t(self) -> Optional[_F64]: ...
    @property
    def temp(self) -> Optional[_F64]: ...
    @property
    def acc_units(self) -> Optional[str]: ...
    @property
    def accel_units(self) -> Optional[str]: ...
    @property
    def gyro_units(self) -> Optional[str]: ...
    @property
    def mag_units(self) -> Optional[str]: ...
    @property
    def rate_hz(self) -> float: ...
    @property
    def duration_s(self) -> float: ...
    @property
    def source(self) -> str: ...
    @property
    def decisions(self) -> list[str]: ...
    @property
    def warnings(self) -> list[str]: ...
    def __len__(self) -> int: ...

class SensorBlock:
    # The calibration file's keys of one sensor's block as attributes.
    model: str
    input_units: str
    output_units: str
    bias: _F64
    scale: _F64
    nonorthogonality: _F64
    matrix: _F64
    offset: _F64
    field_norm: float
    aligned_to_accelerometer: bool
    dip_deg: float
    sigma: dict[str, Any]
    fit: dict[str, Any]
    def __getattr__(self, key: str) -> Any: ...
    def keys(self) -> list[str]: ...
    def to_dict(self) -> dict[str, Any]: ...

class Calibration:
    @property
    def accelerometer(self) -> Optional[SensorBlock]: ...
    @property
    def gyroscope(self) -> Optional[SensorBlock]: ...
    @property
    def magnetometer(self) -> Optional[SensorBlock]: ...
    @property
    def generator(self) -> str: ...
    def apply(self, log: Union[Log, _Path]) -> Log: ...
    def save(self, path: _Path) -> None: ...
    def to_dict(self) -> dict[str, Any]: ...
    def to_json(self) -> str: ...
    def to_yaml(self) -> str: ...
    def _repr_html_(self) -> str: ...

class AccelResult:
    # numpy structured arrays: poses (t_begin_s, t_end_s, mean (3,), std (3,), samples,
    # residual_before, residual_after, residual_held_out, used, left_out_because);
    # model_choice (model, parameters, rmse_fit, rmse_held_out, t_vs_simplest, failure, chosen)
    poses: np.ndarray
    model_choice: Optional[np.ndarray]
    data: str
    input_units: str
    output_units: str
    threshold_factor: float
    rmse_before: float
    rmse_after: float
    rmse_held_out: float
    given: bool

class GyroResult:
    # motions (from_pose, to_pose, t_begin_s, t_end_s, angle_deg, residual_before_deg,
    # residual_after_deg, residual_held_out_deg, used, left_out_because); model_choice as
    # AccelResult's, in deg
    motions: np.ndarray
    model_choice: Optional[np.ndarray]
    motions_used: int
    rms_before_deg: float
    rms_after_deg: float

class CalibrationResult:
    @property
    def summary(self) -> str: ...
    @property
    def accel(self) -> Optional[AccelResult]: ...
    @property
    def gyro(self) -> Optional[GyroResult]: ...
    @property
    def diagnostics(self) -> list[Diagnostic]: ...
    @property
    def calibration(self) -> Calibration: ...
    @property
    def notes(self) -> list[str]: ...
    @property
    def warnings(self) -> list[str]: ...
    @property
    def log(self) -> Log: ...
    def report_html(self) -> str: ...
    def save_report(self, path: _Path) -> None: ...
    def _repr_html_(self) -> str: ...

class Store:
    # A calibration store (SQLite, docs/history.md): every calibration of every device.
    def __init__(self, path: _Path, read_only: bool = ...) -> None: ...
    def add(self, result: CalibrationResult, *, device: str, path: Optional[_Path] = ...) -> int: ...
    def devices(self) -> list[str]: ...
    # id, device, recorded_unix_s, added_unix_s, log, log_sha256, refused, reason, and
    # parameters: {group: {names, unit, value (n, k), sigma (n, k), covariance (n, k, k)}}
    def sessions(self, device: str = ...) -> dict[str, Any]: ...
    def repeatability(self, device: str, *, alpha: float = ..., drift_alpha: float = ...,
                      drift_z: float = ...) -> list[dict[str, Any]]: ...
    def drift(self, device: str, *, alpha: float = ..., drift_alpha: float = ...,
              drift_z: float = ...) -> list[dict[str, Any]]: ...
    def for_time(self, device: str, unix_s: float) -> Optional[dict[str, Any]]: ...
    def integrity_check(self) -> str: ...

class NoiseAnalysis:
    @property
    def kalibr(self) -> dict[str, Union[float, str]]: ...
    @property
    def kalibr_yaml(self) -> str: ...
    @property
    def allan(self) -> dict[str, SimpleNamespace]: ...
    @property
    def axes(self) -> list[dict[str, Any]]: ...
    @property
    def samples(self) -> int: ...
    @property
    def rate_hz(self) -> float: ...
    @property
    def duration_s(self) -> float: ...
    @property
    def decisions(self) -> list[str]: ...
    @property
    def warnings(self) -> list[str]: ...
    def save(self, path: _Path) -> None: ...

class Replay:
    # A finished log replayed as plumb view shows it (docs/live_view.md).
    @property
    def times(self) -> _F64: ...
    @property
    def step_s(self) -> float: ...
    @property
    def end_s(self) -> float: ...
    @property
    def poses(self) -> int: ...
    @property
    def detection_error(self) -> str: ...
    def state(self, t: float) -> dict[str, Any]: ...
    def __len__(self) -> int: ...

def replay(log: Union[Log, _Path], step_s: Optional[float] = ...) -> Replay: ...

# read_log, calibrate and noise: the keywords are the option registry's
# (plumb/options/option_registry.hpp); python/tests/test_registry.py checks these stubs
# against it. Other names it accepts (accel_model for acc_model, rate_hz for rate, ...) are
# left out here.
def read_log(
    path: Optional[_Path] = ...,
    *,
    accel: Optional[_Path] = ...,
    gyro: Optional[_Path] = ...,
    mag: Optional[_Path] = ...,
    columns: Optional[str] = ...,
    rate: Optional[float] = ...,
    time_units: Optional[str] = ...,
    acc_units: Optional[str] = ...,
    gyro_units: Optional[str] = ...,
    mag_units: Optional[str] = ...,
    skip_bad_rows: bool = ...,
    topic: Optional[str] = ...,
    mag_topic: Optional[str] = ...,
    temp_topic: Optional[str] = ...,
    time: str = ...,
) -> Log: ...
def load_calibration(path: _Path) -> Calibration: ...
def calibrate(
    log: Union[Log, _Path],
    *,
    output_units: Optional[str] = ...,
    gravity: Optional[float] = ...,
    threshold: Optional[float] = ...,
    window: float = ...,
    min_pose: float = ...,
    min_still_start: float = ...,
    acc_model: str = ...,
    acc_data: str = ...,
    poses: bool = ...,
    quiet: bool = ...,
    gyro_output_units: str = ...,
    gyro_bias: str = ...,
    gyro_model: str = ...,
    motions: bool = ...,
    accel_from: Union[None, Calibration, _Path] = ...,
    no_accel: bool = ...,
    no_gyro: bool = ...,
    field_norm: float = ...,
    mag_robust: str = ...,
    mag_robust_threshold: float = ...,
    mag_align_tolerance: float = ...,
    mag_no_align: bool = ...,
    no_mag: bool = ...,
) -> CalibrationResult: ...
def noise(
    log: Union[Log, _Path],
    *,
    calibration: Union[None, Calibration, _Path] = ...,
    acc_lsb_per_g: Optional[float] = ...,
    gyro_lsb_per_dps: Optional[float] = ...,
    rostopic: str = ...,
    split_gaps: bool = ...,
    max_gap: Optional[float] = ...,
    per_decade: int = ...,
    max_tau: float = ...,
    columns: Optional[str] = ...,
    rate: Optional[float] = ...,
    time_units: Optional[str] = ...,
    acc_units: Optional[str] = ...,
    gyro_units: Optional[str] = ...,
    mag_units: Optional[str] = ...,
    skip_bad_rows: bool = ...,
    topic: Optional[str] = ...,
    mag_topic: Optional[str] = ...,
    temp_topic: Optional[str] = ...,
    time: str = ...,
) -> NoiseAnalysis: ...
def plan(
    *,
    accel_noise: float,
    poses: int = ...,
    hold_s: float = ...,
    still_start_s: float = ...,
    rate_hz: float = ...,
    units: str = ...,
    directions: Optional[_Array] = ...,
    acc_model: str = ...,
    gyro_noise: float = ...,
    gyro_units: str = ...,
    move_s: float = ...,
    gyro_bias: str = ...,
) -> SimpleNamespace: ...
