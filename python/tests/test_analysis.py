"""rockdem.thresholds and rockdem.envelope on arrays, against analytic answers and the CLI."""

import csv
import json
import math

import numpy as np
import pytest

import rockdem
from conftest import cli


def two_knee_count(n=400, ci=40e6, cd=80e6, peak=100e6):
    """A count flat up to ``ci``, rising at 1 per MPa to ``cd``, then at 10 per MPa to the peak."""
    stress = np.linspace(0.0, peak, n)
    mpa = stress / 1e6
    count = np.where(stress < ci, 0.0, mpa - ci / 1e6)
    count = np.where(stress < cd, count, (cd - ci) / 1e6 + 10.0 * (mpa - cd / 1e6))
    return np.floor(count), stress


def test_thresholds_find_the_knees_of_a_two_knee_count():
    count, stress = two_knee_count()
    strain = stress / 20e9  # a linear loading: the abscissa the lab would use
    t = rockdem.thresholds(count, stress, x=strain, seed=7)
    assert t["ci"]["percent_of_peak"] == pytest.approx(40.0, abs=2.0)
    assert t["cd"]["percent_of_peak"] == pytest.approx(80.0, abs=2.0)
    lo, hi = t["cd"]["stress_interval"]
    assert lo <= t["cd"]["stress"] <= hi


def test_thresholds_on_arrays_equal_the_command_line_on_the_same_file(tmp_path):
    count, stress = two_knee_count()
    strain = stress / 20e9
    path = tmp_path / "record.csv"
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["count", "stress_pa", "strain"])
        for row in zip(count, stress, strain):
            w.writerow([repr(float(v)) for v in row])
    done = cli("thresholds", str(path), "--count", "count", "--stress", "stress_pa", "--x", "strain",
               "--seed", "7", "--json")
    assert done.returncode == 0, done.stderr
    from_cli = json.loads(done.stdout)
    from_py = rockdem.thresholds(count, stress, x=strain, seed=7)
    for key in ("ci", "cd", "fit", "peak_index", "peak_stress"):
        assert from_py[key] == from_cli[key], key


def test_thresholds_reject_a_decreasing_count_and_unequal_arrays():
    count, stress = two_knee_count()
    count[200] = count[199] - 5
    with pytest.raises(rockdem.RockdemError, match="must not decrease"):
        rockdem.thresholds(count, stress)
    with pytest.raises(rockdem.RockdemError, match="one of each"):
        rockdem.thresholds(count[:10], stress)
    with pytest.raises(rockdem.RockdemError, match="expected 1 to 6"):
        rockdem.thresholds(*two_knee_count(), max_segments=9)


def test_the_envelope_recovers_an_exact_mohr_coulomb_rock():
    c, phi = 10e6, math.radians(30.0)
    q = math.tan(math.pi / 4 + phi / 2) ** 2
    sigma3 = np.array([0.0, 2e6, 5e6, 10e6, 20e6])
    sigma1 = 2 * c * math.sqrt(q) + q * sigma3
    e = rockdem.envelope(sigma3, sigma1)
    mc = e["mohr_coulomb"]
    assert mc["cohesion_mpa"] == pytest.approx(10.0, rel=1e-9)
    assert mc["phi_deg"] == pytest.approx(30.0, rel=1e-9)
    assert mc["r_squared"] == pytest.approx(1.0, abs=1e-12)
    assert e["points"] == 5 and len(e["data"]) == 5 and isinstance(e["warnings"], list)


def test_the_envelope_needs_two_confinements():
    with pytest.raises(rockdem.RockdemError, match="at least two confinements"):
        rockdem.envelope(np.array([5e6, 5e6, 5e6]), np.array([50e6, 51e6, 52e6]))
    with pytest.raises(rockdem.RockdemError, match="one of each"):
        rockdem.envelope(np.array([0.0, 5e6]), np.array([50e6]))
