"""Type stubs of rockdem."""

from os import PathLike
from pathlib import Path
from typing import Any, Callable, Dict, List, Optional, Union

from ._native import (
    Material as Material,
    RockdemError as RockdemError,
    Specimen as Specimen,
    envelope as envelope,
    genesis as genesis,
    load_material as load_material,
    load_specimen as load_specimen,
    thresholds as thresholds,
)

__version__: str

class RockdemWarning(UserWarning): ...

class Result:
    summary: Dict[str, Any]
    history: Dict[str, Any]
    cracks: Dict[str, Any]
    events: Optional[Dict[str, Any]]
    dir: Optional[Path]
    @property
    def figures(self) -> List[Path]: ...
    def to_pandas(self, table: str = "history") -> Any: ...

def run(
    test: Union[str, PathLike[str], Dict[str, Any]],
    out: Optional[Union[str, PathLike[str]]] = None,
    progress: Optional[Callable[[Dict[str, Any]], Any]] = None,
    check_rate: bool = False,
    vtk_every: Optional[int] = None,
    threads: Optional[int] = None,
) -> Union[Result, List[Result]]: ...
def calibrate(
    path: Union[str, PathLike[str]],
    out: Union[str, PathLike[str]],
    resume: bool = False,
    threads: Optional[int] = None,
    progress: Optional[Callable[[Dict[str, Any]], Any]] = None,
) -> Dict[str, Any]: ...
