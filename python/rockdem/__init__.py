"""rockdem in Python: the virtual rock laboratory's files, tests and analyses.

The same readers, machines and analyses as the ``rockdem`` command line (one Rust
implementation behind both), with numpy arrays in and out. See docs/python.md.

    >>> import rockdem
    >>> result = rockdem.run("examples/direct-shear.toml", out="out/py-shear")
    >>> result.summary["peak_strength_pa"]
    >>> result.history["shear_displacement_m"]
"""

from __future__ import annotations

import os
import warnings
from pathlib import Path
from typing import Any, Callable, Dict, List, Optional, Union

from . import _native
from ._native import (
    Material,
    RockdemError,
    Specimen,
    envelope,
    genesis,
    load_material,
    load_specimen,
    thresholds,
)

__version__ = _native.__version__

__all__ = [
    "Material",
    "Result",
    "RockdemError",
    "RockdemWarning",
    "Specimen",
    "calibrate",
    "envelope",
    "genesis",
    "load_material",
    "load_specimen",
    "run",
    "thresholds",
]

PathLike = Union[str, "os.PathLike[str]"]


class RockdemWarning(UserWarning):
    """What ``rockdem run`` prints as ``warning: …``: a genesis that did not settle, a test
    that was not quasi-static, a Brazilian split off the centre, a failed rate check."""


class Result:
    """One finished test: its summary and its tables, as ``rockdem run`` writes them.

    ``history``, ``cracks`` and ``events`` map each CSV column (units in the names) to a
    numpy array (text columns to a list). ``events`` is ``None`` outside the AE mode.
    ``dir`` and ``figures`` are set when the run was given an output folder.
    """

    def __init__(self, raw: Dict[str, Any]) -> None:
        self.summary: Dict[str, Any] = raw["summary"]
        self.history: Dict[str, Any] = raw["history"]
        self.cracks: Dict[str, Any] = raw["cracks"]
        self.events: Optional[Dict[str, Any]] = raw["events"]
        self.dir: Optional[Path] = Path(raw["dir"]) if raw["dir"] is not None else None

    @property
    def figures(self) -> List[Path]:
        """The figures of the test (PNG, each with an SVG beside it), when written."""
        if self.dir is None:
            return []
        return sorted(self.dir.glob("*.png"))

    def to_pandas(self, table: str = "history") -> Any:
        """``history`` (or ``cracks``, ``events``) as a pandas DataFrame; needs pandas."""
        try:
            import pandas
        except ImportError as e:
            raise ImportError("Result.to_pandas needs pandas: pip install pandas") from e
        if table not in ("history", "cracks", "events"):
            raise ValueError(f"table {table!r}: expected 'history', 'cracks' or 'events'")
        columns = getattr(self, table)
        if columns is None:
            raise ValueError(f"this test has no {table} (the AE mode writes events)")
        return pandas.DataFrame(columns)

    def __repr__(self) -> str:
        peak = self.summary.get("peak_strength_pa")
        peak = f"{peak / 1e6:.4g} MPa" if isinstance(peak, (int, float)) else "?"
        return f"<rockdem.Result {self.summary.get('test', '?')}: peak {peak}>"


def run(
    test: Union[PathLike, Dict[str, Any]],
    out: Optional[PathLike] = None,
    progress: Optional[Callable[[Dict[str, Any]], Any]] = None,
    check_rate: bool = False,
    vtk_every: Optional[int] = None,
    threads: Optional[int] = None,
) -> Union[Result, List[Result]]:
    """Runs a test file (or a dict of the same keys and units) as ``rockdem run`` does.

    With ``out`` every output file is written there as the command line writes it;
    without it nothing is written. Returns a :class:`Result`, or a list of them (one per
    σ3) for a biaxial series. ``progress`` is called with a dict per update; Ctrl-C stops
    the run and raises ``KeyboardInterrupt``. Errors raise :class:`RockdemError` with the
    command line's message; its warnings are issued as :class:`RockdemWarning`.
    """
    messages, raw = _native.run_test(
        test if isinstance(test, dict) else os.fspath(test),
        None if out is None else os.fspath(out),
        progress,
        check_rate,
        vtk_every,
        threads,
    )
    for message in messages:
        warnings.warn(message, RockdemWarning, stacklevel=2)
    results = [Result(r) for r in raw]
    return results[0] if len(results) == 1 else results


def calibrate(
    path: PathLike,
    out: PathLike,
    resume: bool = False,
    threads: Optional[int] = None,
    progress: Optional[Callable[[Dict[str, Any]], Any]] = None,
) -> Dict[str, Any]:
    """Calibrates as ``rockdem calibrate`` does, into ``out``; returns its summary.json.

    ``resume=True`` continues from the journal of an interrupted calibration.
    """
    return _native.calibrate(os.fspath(path), os.fspath(out), resume, threads, progress)
