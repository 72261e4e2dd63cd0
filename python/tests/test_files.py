"""Materials and specimens: the readers' messages, genesis and the specimen file."""

import numpy as np
import pytest

import rockdem
from conftest import MATERIAL, cli


def test_a_material_reads_with_its_name_and_si_values():
    m = rockdem.load_material(MATERIAL)
    assert m.name and m.name in repr(m)
    d = m.to_dict()
    assert d["name"] == m.name
    # Lengths arrive in SI, as the reader converted them: grains of a fraction of a mm.
    assert 1e-5 < d["grains"]["radius_min"] < d["grains"]["radius_max"] < 1e-2


def test_a_bad_unit_raises_the_command_lines_message(tmp_path):
    text = MATERIAL.read_text()
    bad = tmp_path / "bad.toml"
    # A strength in kilograms: the reader must name the file, the key and what it expected.
    lines = [l for l in text.splitlines() if l.strip().startswith("tensile_strength")]
    assert lines, "the example material has a tensile_strength"
    bad.write_text(text.replace(lines[0], 'tensile_strength = "5 kg"', 1))
    with pytest.raises(rockdem.RockdemError) as e:
        rockdem.load_material(bad)
    message = str(e.value)
    assert "bad.toml" in message and "tensile_strength" in message and "kg" in message
    # The same words as `rockdem genesis` prints for the same file.
    out = cli("genesis", str(bad), "--shape", "disc:10mm", "--out", str(tmp_path / "s.rds"))
    assert out.returncode != 0
    assert message.splitlines()[0] in out.stderr


def test_a_missing_file_raises_with_its_path(tmp_path):
    with pytest.raises(rockdem.RockdemError, match="nowhere.toml"):
        rockdem.load_material(tmp_path / "nowhere.toml")
    with pytest.raises(rockdem.RockdemError, match="nowhere.rds"):
        rockdem.load_specimen(tmp_path / "nowhere.rds")


def test_a_bad_shape_says_what_was_expected():
    with pytest.raises(rockdem.RockdemError, match="rectangle:WxH"):
        rockdem.genesis(MATERIAL, "square:10mm")


def lens(r1, r2, d):
    """The area common to two circles of radii r1, r2 whose centres are d apart."""
    if d >= r1 + r2:
        return 0.0
    if d <= abs(r1 - r2):
        return np.pi * min(r1, r2) ** 2
    a1 = r1**2 * np.arccos((d**2 + r1**2 - r2**2) / (2 * d * r1))
    a2 = r2**2 * np.arccos((d**2 + r2**2 - r1**2) / (2 * d * r2))
    return a1 + a2 - 0.5 * np.sqrt((-d + r1 + r2) * (d + r1 - r2) * (d - r1 + r2) * (d + r1 + r2))


@pytest.fixture(scope="module")
def disc():
    return rockdem.genesis(rockdem.load_material(MATERIAL), "disc:10mm", seed=2)


def test_genesis_fills_the_shape_to_its_reported_porosity(disc):
    pos, r = disc.positions, disc.radii
    n = len(disc)
    assert pos.shape == (n, 2) and r.shape == (n,) and n == disc.report["particles"]
    assert np.all(r > 0)
    # Every grain centre lies inside the 10 mm disc, which genesis centres on the origin.
    assert np.all(np.hypot(pos[:, 0], pos[:, 1]) <= 5e-3)
    # Solid area / specimen area = 1 - porosity, the solid being each grain clipped to the
    # specimen minus the lenses where grains overlap: circle-circle intersections, exactly.
    R = 5e-3
    clipped = sum(lens(ri, R, np.hypot(*p)) for ri, p in zip(r, pos))
    d = np.hypot(*(pos[:, None, :] - pos[None, :, :]).transpose(2, 0, 1))
    overlaps = sum(lens(r[i], r[j], d[i, j]) for i in range(n) for j in range(i + 1, n) if d[i, j] < r[i] + r[j])
    solid = (clipped - overlaps) / (np.pi * R**2)
    assert solid == pytest.approx(1 - disc.report["porosity"], abs=2e-3)
    b = disc.bonds
    assert b.ndim == 2 and b.shape[1] == 2 and len(b) > n  # a bonded packing: > 2 bonds per grain / 2
    assert b.max() < n and np.all(b[:, 0] != b[:, 1])
    assert "disc" in disc.shape and disc.material.name


def test_genesis_takes_a_material_path_and_is_deterministic(disc):
    again = rockdem.genesis(MATERIAL, "disc:10mm", seed=2)
    assert np.array_equal(again.positions, disc.positions)
    other = rockdem.genesis(MATERIAL, "disc:10mm", seed=3)
    assert not np.array_equal(other.positions[: min(len(other), len(disc))], disc.positions[: min(len(other), len(disc))])


def test_a_saved_specimen_reads_back_bit_for_bit(disc, tmp_path):
    path = tmp_path / "disc.rds"
    disc.save(path)
    back = rockdem.load_specimen(path)
    assert np.array_equal(back.positions, disc.positions)
    assert np.array_equal(back.radii, disc.radii)
    assert np.array_equal(back.bonds, disc.bonds)
    assert back.report == disc.report
    assert np.array_equal(rockdem.Specimen.load(path).positions, disc.positions)
