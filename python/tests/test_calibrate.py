"""rockdem.calibrate: the command line's calibration, its journal and its outputs."""

import json
import shutil

import rockdem
from conftest import MATERIAL, without_timing

TINY = """material = "rock.toml"
seeds = [1, 2]
[budget]
evaluations = 4
[stages]
iterations = 1
[parameters]
"flat_joint.tensile_strength" = ["1 MPa", "12 MPa"]
"flat_joint.cohesion" = ["2 MPa", "30 MPa"]
[targets]
ucs = "6 MPa"
brazilian_strength = "1 MPa"
[specimens]
compression = "rectangle:8mmx16mm"
brazilian = "disc:10mm"
[loading.compression]
strain_rate = "2 /s"
post_peak = 0.9
seating_max_steps = 2000
"""


def test_a_tiny_calibration_writes_a_material_that_reads_back(tmp_path):
    shutil.copy(MATERIAL, tmp_path / "rock.toml")
    (tmp_path / "tiny.toml").write_text(TINY)
    seen = []
    summary = rockdem.calibrate(tmp_path / "tiny.toml", tmp_path / "out", threads=2, progress=seen.append)
    out = tmp_path / "out"
    assert summary == json.loads((out / "summary.json").read_text())
    assert (out / "report.html").exists() and (out / "journal.jsonl").exists()
    # One progress update per evaluation, as the journal records them.
    journal = [json.loads(l) for l in (out / "journal.jsonl").read_text().splitlines() if l.strip()]
    assert len(seen) >= 1 and len(seen) <= len(journal)
    calibrated = [p for p in out.glob("*.toml")]
    assert calibrated, "the calibrated material file"
    assert rockdem.load_material(calibrated[0]).name
    # Resuming a finished calibration reruns nothing and gives the same summary.
    lines = len(journal)
    again = rockdem.calibrate(tmp_path / "tiny.toml", out, resume=True, threads=1)
    assert without_timing(again) == without_timing(summary)
    assert len((out / "journal.jsonl").read_text().splitlines()) == lines
