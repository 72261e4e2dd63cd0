"""Type stubs of rockdem's compiled module."""

from os import PathLike
from typing import Any, Callable, Dict, List, Optional, Tuple, Union

import numpy as np
import numpy.typing as npt

__version__: str

class RockdemError(Exception):
    """A bad file, key or value, or a test that could not be run."""

class Material:
    """A material read from a material file."""
    @property
    def name(self) -> str: ...
    def to_dict(self) -> Dict[str, Any]: ...

class Specimen:
    """A bonded specimen: grains, bonds, shape and genesis report."""
    @property
    def positions(self) -> npt.NDArray[np.float64]: ...
    @property
    def radii(self) -> npt.NDArray[np.float64]: ...
    @property
    def bonds(self) -> npt.NDArray[np.uint32]: ...
    @property
    def shape(self) -> str: ...
    @property
    def material(self) -> Material: ...
    @property
    def report(self) -> Dict[str, Any]: ...
    def save(self, path: Union[str, PathLike[str]]) -> None: ...
    @staticmethod
    def load(path: Union[str, PathLike[str]]) -> "Specimen": ...
    def __len__(self) -> int: ...

def load_material(path: Union[str, PathLike[str]]) -> Material: ...
def load_specimen(path: Union[str, PathLike[str]]) -> Specimen: ...
def genesis(material: Union[Material, str, PathLike[str]], shape: str, seed: int = 1) -> Specimen: ...
def run_test(
    test: Union[str, Dict[str, Any]],
    out: Optional[str] = None,
    progress: Optional[Callable[[Dict[str, Any]], Any]] = None,
    check_rate: bool = False,
    vtk_every: Optional[int] = None,
    threads: Optional[int] = None,
) -> Tuple[List[str], List[Dict[str, Any]]]: ...
def thresholds(
    count: npt.ArrayLike,
    stress: npt.ArrayLike,
    x: Optional[npt.ArrayLike] = None,
    max_segments: int = 6,
    seed: Optional[int] = None,
) -> Dict[str, Any]: ...
def envelope(
    sigma3: npt.ArrayLike, sigma1: npt.ArrayLike, sigma3_max: Optional[float] = None
) -> Dict[str, Any]: ...
def calibrate(
    path: str,
    out: str,
    resume: bool = False,
    threads: Optional[int] = None,
    progress: Optional[Callable[[Dict[str, Any]], Any]] = None,
) -> Dict[str, Any]: ...
