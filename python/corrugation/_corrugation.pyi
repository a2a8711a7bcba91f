"""Type stubs of the compiled module (python/src/lib.rs). The package
``corrugation`` wraps these; see its docstrings for the equations."""

from os import PathLike
from typing import Any, Dict, List, Optional, Tuple, Union

import numpy as np
import numpy.typing as npt

__version__: str

_F64 = npt.NDArray[np.float64]
_Path = Union[str, PathLike[str]]

class Model:
    """The modal model of eq (1)-(9): modes, contact stiffness k_c (N/m),
    wear gain K_b per pass, mean speed V (m/s). Immutable; pickles bit for
    bit."""

    @staticmethod
    def preset(name: str) -> Model: ...
    @staticmethod
    def from_toml(text: str) -> Model: ...
    @staticmethod
    def load(path: _Path) -> Model: ...
    @staticmethod
    def from_physical(path: _Path) -> Model: ...
    def to_toml(self) -> str: ...
    def to_dict(self) -> Dict[str, Any]: ...
    def accelerated(self, factor: float) -> Model: ...
    def with_damping_scale(self, factor: float) -> Model: ...
    def wavelength_of(self, frequency_hz: float) -> float: ...
    @property
    def name(self) -> Optional[str]: ...
    @property
    def mean_speed(self) -> float: ...
    @property
    def contact_stiffness(self) -> float: ...
    @property
    def wear_gain(self) -> float: ...
    @property
    def wear_acceleration(self) -> float: ...
    @property
    def modes(self) -> List[Dict[str, float]]: ...
    @property
    def is_fitted(self) -> bool: ...
    @property
    def fit_band_hz(self) -> Optional[Tuple[float, float]]: ...
    @property
    def fit_error(self) -> Optional[float]: ...
    @property
    def sections(self) -> List[Dict[str, float]]: ...
    @property
    def contact_filter(self) -> str: ...
    @property
    def contact_semi_axis(self) -> Optional[float]: ...
    @property
    def wheel_load(self) -> Optional[float]: ...
    def __reduce__(self) -> Tuple[Any, Tuple[str]]: ...
    def __eq__(self, other: object) -> bool: ...

class PhysicalModel:
    """A physical-parameter file with a [track] table: Table 1's contact and
    wear chain on a real track's receptance (no modes). Immutable; pickles
    bit for bit."""

    @staticmethod
    def load(path: _Path) -> PhysicalModel: ...
    @staticmethod
    def from_toml(text: str, base_dir: Optional[_Path] = None) -> PhysicalModel: ...
    @property
    def name(self) -> Optional[str]: ...
    @property
    def mean_speed(self) -> float: ...
    @property
    def contact_stiffness(self) -> float: ...
    @property
    def wear_gain(self) -> float: ...
    @property
    def wear_acceleration(self) -> float: ...
    @property
    def contact_filter(self) -> str: ...
    @property
    def contact_semi_axis(self) -> float: ...
    @property
    def contact_position(self) -> str: ...
    @property
    def support(self) -> str: ...
    @property
    def unused_keys(self) -> List[str]: ...
    def __reduce__(self) -> Tuple[Any, Tuple[str, Optional[str], Optional[str]]]: ...
    def __eq__(self, other: object) -> bool: ...

def _physical_from_texts(
    text: str, track_csv: Optional[str], wheel_csv: Optional[str]
) -> PhysicalModel: ...
def _track_response(
    model: PhysicalModel,
    frequency_hz: _F64,
    speed_ratio: float = 1.0,
    contact_filter: Optional[str] = None,
    train: Optional[Train] = None,
) -> _F64: ...
def _track_growth(
    model: PhysicalModel,
    dist: str,
    std: Optional[float] = None,
    width95: Optional[float] = None,
    lower: Optional[float] = None,
    mode: Optional[float] = None,
    upper: Optional[float] = None,
    speeds_log: Optional[str] = None,
    speed_unit: Optional[str] = None,
    speeds: Optional[_F64] = None,
    contact_filter: Optional[str] = None,
    fmin: Optional[float] = None,
    fmax: Optional[float] = None,
    train: Optional[Train] = None,
) -> Dict[str, Any]: ...
def _track_sweep(
    model: PhysicalModel,
    dist: str,
    std_max: Optional[float] = None,
    variance_max: Optional[float] = None,
    width95_max: Optional[float] = None,
    points: int = 41,
    contact_filter: Optional[str] = None,
    fmin: Optional[float] = None,
    fmax: Optional[float] = None,
    train: Optional[Train] = None,
) -> Dict[str, Any]: ...
def _track_optimize(
    model: PhysicalModel,
    min_ratio: float,
    max_ratio: float,
    max_std: Optional[float] = None,
    timetable: bool = False,
    speed_precision: float = 0.0,
    robust_damping: Optional[Tuple[float, float]] = None,
    robust_frequency: Optional[Tuple[float, float]] = None,
    atoms: Optional[int] = None,
    fmin: Optional[float] = None,
    fmax: Optional[float] = None,
    tolerance: float = 1e-4,
    contact_filter: Optional[str] = None,
    train: Optional[Train] = None,
) -> Dict[str, Any]: ...
def fit_model(
    model: PhysicalModel,
    fmin: float = 20.0,
    fmax: float = 3000.0,
    max_order: int = 40,
    tolerance: float = 1e-3,
    points: int = 400,
    contact_filter: Optional[str] = None,
) -> Model: ...

def response(
    model: Model, frequency_hz: _F64, speed_ratio: float = 1.0, independent_modes: bool = False
) -> _F64: ...
def growth(
    model: Model,
    dist: str,
    std: Optional[float] = None,
    width95: Optional[float] = None,
    lower: Optional[float] = None,
    mode: Optional[float] = None,
    upper: Optional[float] = None,
    damping_scale: float = 1.0,
    independent_modes: bool = False,
    speeds_log: Optional[str] = None,
    speed_unit: Optional[str] = None,
    speeds: Optional[_F64] = None,
) -> Dict[str, Any]: ...
def sweep(
    model: Model,
    dist: str,
    std_max: Optional[float] = None,
    variance_max: Optional[float] = None,
    width95_max: Optional[float] = None,
    points: int = 41,
    damping_scale: float = 1.0,
    independent_modes: bool = False,
) -> Dict[str, Any]: ...
def simulate(
    model: Model,
    z0: _F64,
    dx: float,
    speed_ratios: _F64,
    acceleration: float = 1.0,
    threads: Optional[int] = None,
) -> _F64: ...
def _simulate_moving(
    model: PhysicalModel,
    z0: _F64,
    dx: float,
    speed_ratios: _F64,
    train: Optional[Train] = None,
    contact: str = "linear",
    contact_filter: Optional[str] = None,
    wavelengths: Optional[Tuple[float, float]] = None,
) -> _F64: ...
def analytic(
    model: Model,
    profile: str,
    speed_ratios: _F64,
    x: _F64,
    amplitude: Optional[float] = None,
    wavelength: Optional[float] = None,
    bump_length: Optional[float] = None,
    position: Optional[float] = None,
    tolerance: float = 1e-8,
    precision: str = "auto",
) -> Dict[str, Any]: ...
def optimize(
    model: Model,
    min_ratio: float,
    max_ratio: float,
    max_std: Optional[float] = None,
    timetable: bool = False,
    speed_precision: float = 0.0,
    robust_damping: Optional[Tuple[float, float]] = None,
    robust_frequency: Optional[Tuple[float, float]] = None,
    atoms: Optional[int] = None,
    fmin: Optional[float] = None,
    fmax: Optional[float] = None,
    tolerance: float = 1e-4,
) -> Dict[str, Any]: ...
def assess_site(path: str) -> Dict[str, Any]: ...
def assess_site_report(path: str) -> Tuple[Dict[str, Any], str]: ...

class Track:
    """A track: a Timoshenko rail on continuous or discrete supports, or a
    measured receptance (docs/formats.md, "Track file"), and the contact
    position in the bay. Immutable; pickles bit for bit."""

    @staticmethod
    def load(path: _Path) -> Track: ...
    @staticmethod
    def from_toml(text: str, base_dir: Optional[_Path] = None) -> Track: ...
    @property
    def support(self) -> str: ...
    @property
    def position_m(self) -> Optional[float]: ...

class Train:
    """A train: the wheels on one rail, front first, at their offsets
    behind the first (docs/formats.md, "Train file"). A wheel's
    ``wheel_receptance`` CSV is read relative to the file (``load``), to
    ``base_dir`` (default the working directory) or taken from
    ``wheel_receptances`` (path as named -> text). Immutable; pickles
    through its texts."""

    @staticmethod
    def load(path: _Path, allow_implausible: bool = False) -> Train: ...
    @staticmethod
    def from_toml(
        text: str,
        allow_implausible: bool = False,
        base_dir: Optional[_Path] = None,
        wheel_receptances: Optional[Dict[str, str]] = None,
    ) -> Train: ...
    @property
    def offsets(self) -> List[float]: ...
    @property
    def name(self) -> Optional[str]: ...
    def __len__(self) -> int: ...

def receptance(
    track: Track,
    frequency_hz: _F64,
    position: Union[str, float, None] = None,
    distance: float = 0.0,
) -> npt.NDArray[np.complex128]: ...
def track_summary(
    track: Track,
    fmin: float,
    fmax: float,
    points: int = 400,
    log: bool = True,
    decay: bool = False,
    position: Union[str, float, None] = None,
    distance: float = 0.0,
) -> Dict[str, Any]: ...
def _track_from_texts(text: str, csv: Optional[str]) -> Track: ...
def _bench_growth_rust(model: Model, std: float, n: int) -> float: ...
def _bench_simulate_rust(
    model: Model, z0: _F64, dx: float, speed_ratios: _F64, acceleration: float, n: int
) -> float: ...
