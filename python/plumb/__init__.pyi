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

class UnsupportedFit(RuntimeError):
    remedy: str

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

class CalibrationResult:
    @property
    def summary(self) -> str: ...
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
) -> Log: ...
def load_calibration(path: _Path) -> Calibration: ...
def calibrate(
    log: Union[Log, _Path],
    *,
    output_units: Optional[str] = ...,
    gravity: float = ...,
    threshold: Optional[float] = ...,
    window: float = ...,
    min_pose: float = ...,
    min_still_start: float = ...,
    acc_model: str = ...,
    acc_data: str = ...,
    accel_from: Union[None, Calibration, _Path] = ...,
    no_accel: bool = ...,
    gyro_output_units: str = ...,
    gyro_model: str = ...,
    gyro_bias: str = ...,
    field_norm: float = ...,
    mag_robust: str = ...,
    mag_robust_threshold: float = ...,
    mag_align_tolerance: float = ...,
    mag_no_align: bool = ...,
    no_gyro: bool = ...,
    no_mag: bool = ...,
    poses: bool = ...,
    motions: bool = ...,
    quiet: bool = ...,
) -> CalibrationResult: ...
def noise(
    log: Union[Log, _Path],
    *,
    acc_lsb_per_g: float = ...,
    gyro_lsb_per_dps: float = ...,
    calibration: Union[None, Calibration, _Path] = ...,
    split_gaps: bool = ...,
    max_gap: float = ...,
    per_decade: int = ...,
    max_tau: float = ...,
    rate: Optional[float] = ...,
    rostopic: str = ...,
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
