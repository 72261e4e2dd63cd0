"""Shared fixtures: the repository's example material, tiny test files and the CLI binary."""

import os
import subprocess
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
MATERIAL = REPO / "examples" / "materials" / "synthetic-rock.toml"

# The tiny direct shear of the CLI's tests: a 20 x 10 mm block sheared 0.1 mm at 0.51 MPa.
TINY_SHEAR = """test = "direct_shear"
material = "{material}"
shape = "shear-block:20mmx10mm"
seed = 3

[loading]
normal_stress = "0.51 MPa"
max_shear_displacement = "{displacement}"
ramp_steps = 200
seating_ratio = 1e-3
seating_max_steps = 3000

[record]
every = 20
"""


def tiny_shear(dir: Path, displacement: str = "0.1 mm") -> Path:
    """Writes the tiny shear test file into ``dir`` and returns its path."""
    path = dir / "shear.toml"
    path.write_text(TINY_SHEAR.format(material=MATERIAL.as_posix(), displacement=displacement))
    return path


def rockdem_bin() -> Path:
    """The command line built by the cargo tests (or ROCKDEM_BIN)."""
    path = Path(os.environ.get("ROCKDEM_BIN", REPO / "target" / "release" / "rockdem"))
    if not path.exists():
        pytest.fail(f"{path} does not exist: build it with `cargo build --release` or set ROCKDEM_BIN")
    return path


def cli(*args: str) -> subprocess.CompletedProcess:
    """Runs ``rockdem ARGS`` and returns what it printed."""
    return subprocess.run([str(rockdem_bin()), *args], capture_output=True, text=True)


def without_timing(v):
    """``v`` without its wall-clock times, the only values that differ between two runs."""
    if isinstance(v, dict):
        return {k: without_timing(x) for k, x in v.items() if "wall_clock" not in k and k != "session_s"}
    if isinstance(v, list):
        return [without_timing(x) for x in v]
    return v
