"""Type stub of the bikestab extension module (python/bikestab_module.cpp, docs/PYTHON.md)."""

from typing import Any, Literal, Mapping, Optional, Sequence, TypedDict, Union

import numpy as np
import numpy.typing as npt

__version__: str

# A preset name, the JSON text of a bicycle (as the API's "bicycle"), or a dict in any of its JSON
# forms; the 26 benchmark parameters alone (BicycleParameters' names) may be ufloats.
Bicycle = Union[str, Mapping[str, Any]]
ModelName = Optional[Literal["closed-form", "multibody"]]
Speeds = Union[npt.ArrayLike, Mapping[str, float]]

class FieldError(TypedDict):
    field: str
    value: str
    message: str

class InputError(ValueError):
    """A broken rule of the input boundary, as the API's problem document."""

    detail: str
    errors: list[FieldError]
    status: int
    type: str
    def __init__(
        self, detail: str, errors: Sequence[FieldError] = ..., status: int = ..., type: str = ...
    ) -> None: ...

class Preset(TypedDict):
    name: str
    description: str
    parametrisation: Literal["benchmark", "sevilla"]

class Modes(TypedDict):
    speed: float
    stable: bool
    labels: list[str]
    eigenvalues: npt.NDArray[np.complex128]  # (4,)
    eigenvectors: npt.NDArray[np.complex128]  # (4, 2): lean, steer
    model: str
    parametrisation: str

class SweepResult(TypedDict):
    speeds: npt.NDArray[np.float64]  # (n,)
    eigenvalues: npt.NDArray[np.complex128]  # (n, k), NaN where a mode does not exist
    labels: list[str]  # k: weave, weave2, capsize, castor, ...
    stable: npt.NDArray[np.bool_]  # (n,)
    model: str
    parametrisation: str

class Crossing(TypedDict):
    speed: float
    mode: str
    becomes: Literal["stable", "unstable"]
    condition: Literal["hurwitz", "det_K"]

class Sensitivities(TypedDict):
    weave_speed: Optional[dict[str, float]]
    capsize_speed: Optional[dict[str, float]]

class BandResult(TypedDict):
    weave_speed: Optional[float]
    capsize_speed: Optional[float]
    weave_birth_speed: Optional[float]
    stable_intervals: list[tuple[float, Optional[float]]]
    crossings: list[Crossing]
    description: str
    sensitivities: Optional[Sensitivities]
    model: str
    parametrisation: str

class Matrices(TypedDict):
    M: npt.NDArray[np.float64]  # (2, 2)
    C1: npt.NDArray[np.float64]
    K0: npt.NDArray[np.float64]
    K2: npt.NDArray[np.float64]
    g: float
    model: str
    parametrisation: str

class Conversion(TypedDict):
    name: str
    parametrisation: Literal["benchmark"]
    description: str
    parameters: dict[str, float]

def presets() -> list[Preset]:
    """The bicycles shipped with bikestab, sorted by name."""

def eig(bicycle: Bicycle, speed: float, model: ModelName = None) -> npt.NDArray[np.complex128]:
    """The four eigenvalues [1/s] at `speed` [m/s], in the order of `bikestab eig --json`."""

def modes(bicycle: Bicycle, speed: float, model: ModelName = None) -> Modes:
    """The eigenvalues at one speed with their mode labels and eigenvectors."""

def sweep(bicycle: Bicycle, speeds: Speeds, model: ModelName = None) -> SweepResult:
    """Eigenvalues over speeds (a 1-D array-like, or {'from', 'to', 'step'}), one column per mode curve."""

def band(bicycle: Bicycle, model: ModelName = None) -> BandResult:
    """The exact self-stable speed band, its crossings and the sensitivities of its critical speeds."""

def matrices(bicycle: Bicycle, model: ModelName = None) -> Matrices:
    """M, C1, K0, K2 (2x2 arrays) and g of the linearised equations of motion."""

def convert(bicycle: Bicycle) -> Conversion:
    """The bicycle as the 26 benchmark parameters (itself a bicycle for the other functions)."""

def study(spec: Union[str, Mapping[str, Any]]) -> dict[str, Any]:
    """Runs a design study spec in this process (no cache) and returns its result document."""
