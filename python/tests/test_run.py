"""rockdem.run: the same test as the command line, its tables, progress and Ctrl-C."""

import _thread
import csv
import json
import signal
import threading
import time
import warnings

import numpy as np
import pytest

import rockdem
from conftest import MATERIAL, cli, tiny_shear, without_timing


@pytest.fixture(scope="module")
def shear(tmp_path_factory):
    """The tiny shear run by Python and by the command line, into two folders."""
    dir = tmp_path_factory.mktemp("shear")
    test = tiny_shear(dir)
    result = rockdem.run(test, out=dir / "py", threads=2)
    done = cli("run", str(test), "--out", str(dir / "cli"), "--quiet", "--threads", "1")
    assert done.returncode == 0, done.stderr
    return dir, test, result


def test_python_and_the_command_line_give_the_same_summary(shear):
    dir, _, result = shear
    from_cli = json.loads((dir / "cli" / "summary.json").read_text())
    assert without_timing(result.summary) == without_timing(from_cli)
    # And the file Python wrote is the dict it returned.
    written = json.loads((dir / "py" / "summary.json").read_text())
    assert without_timing(written) == without_timing(result.summary)


def test_the_history_arrays_are_the_history_file(shear):
    dir, _, result = shear
    with open(dir / "cli" / "history.csv") as f:
        rows = list(csv.DictReader(f))
    assert list(result.history) == list(rows[0])
    for name, values in result.history.items():
        assert isinstance(values, np.ndarray) and values.dtype == np.float64
        assert np.array_equal(values, np.array([float(r[name]) for r in rows])), name
    # The peak of the summary is the largest shear stress of the history.
    assert result.summary["peak_strength_pa"] == pytest.approx(result.history["shear_stress_pa"].max(), rel=1e-12)


def test_the_crack_table_counts_the_summarys_cracks(shear):
    _, _, result = shear
    n = result.summary["cracks"]["total"]
    assert all(len(v) == n for v in result.cracks.values())
    modes = result.cracks["mode"]
    assert sum(1 for m in modes if m == "tension") == result.summary["cracks"]["tension"]
    # The history's crack count ends at the catalogue's length.
    assert result.history["cracks_total"][-1] == n
    assert result.events is None


def test_the_figures_are_written_and_listed(shear):
    dir, _, result = shear
    assert result.dir == dir / "py"
    names = {p.name for p in result.figures}
    assert "stress.png" in names and all(p.exists() and p.stat().st_size > 0 for p in result.figures)
    assert (dir / "py" / "report.html").exists() and (dir / "py" / "final.rds").exists()


def test_a_dict_runs_like_its_file_and_writes_nothing_without_out(shear, tmp_path):
    dir, test, result = shear
    import tomllib  # Python >= 3.11; the package itself needs no TOML reader

    as_dict = tomllib.loads(test.read_text())
    before = set(tmp_path.iterdir())
    again = rockdem.run(as_dict)
    assert without_timing(again.summary) == without_timing(result.summary)
    assert again.dir is None and again.figures == []
    assert set(tmp_path.iterdir()) == before


def test_to_pandas_gives_the_history_frame(shear):
    pandas = pytest.importorskip("pandas")
    _, _, result = shear
    frame = result.to_pandas()
    assert isinstance(frame, pandas.DataFrame)
    assert list(frame.columns) == list(result.history) and len(frame) == len(result.history["step"])
    assert len(result.to_pandas("cracks")) == result.summary["cracks"]["total"]
    with pytest.raises(ValueError, match="events"):
        result.to_pandas("events")


def test_a_bad_test_dict_raises_the_readers_message():
    with pytest.raises(rockdem.RockdemError, match="the test dict") as e:
        rockdem.run({"test": "direct_shear", "shape": "shear-block:20mmx10mm", "material": "nowhere.toml"})
    assert "nowhere.toml" in str(e.value)
    with pytest.raises(rockdem.RockdemError, match="no_such_key"):
        rockdem.run({"test": "direct_shear", "no_such_key": 1})


def test_a_bad_unit_in_a_test_file_raises_like_the_command_line(tmp_path):
    test = tiny_shear(tmp_path)
    test.write_text(test.read_text().replace('normal_stress = "0.51 MPa"', 'normal_stress = "0.51 mm"'))
    with pytest.raises(rockdem.RockdemError) as e:
        rockdem.run(test)
    assert "normal_stress" in str(e.value) and "mm" in str(e.value)
    done = cli("run", str(test), "--out", str(tmp_path / "cli"))
    assert done.returncode != 0 and str(e.value).splitlines()[0] in done.stderr


def test_progress_reaches_the_callback_in_order(tmp_path):
    seen = []
    rockdem.run(tiny_shear(tmp_path), progress=seen.append)
    phases = [u["phase"] for u in seen]
    assert phases[0] == "genesis" and phases[1] == "specimen" and phases[-1] == "loading"
    loading = [u for u in seen if u["phase"] == "loading"]
    assert loading[-1]["fraction"] == pytest.approx(1.0) or loading[-1]["step"] > 0
    assert [u["step"] for u in loading] == sorted(u["step"] for u in loading)


def test_an_exception_in_the_callback_stops_the_run(tmp_path):
    calls = []

    def fail(update):
        calls.append(update)
        if update["phase"] == "loading":
            raise ValueError("stop here")

    with pytest.raises(ValueError, match="stop here"):
        rockdem.run(tiny_shear(tmp_path, displacement="2 mm"), out=tmp_path / "out", progress=fail)
    # It stopped at once: no summary was written for the unfinished test.
    assert not (tmp_path / "out" / "summary.json").exists()


def test_ctrl_c_stops_a_long_run_and_leaves_python_usable(tmp_path):
    # A shear long enough to take far more than the interrupt's delay: the tiny shear sheared
    # 5 mm ends in about 2 s on a fast machine, a thin margin over 1 s, so this one is 4 x the
    # grains at a tenth of the speed (about 15 s uninterrupted; the interrupt stops it at 1 s).
    test = tiny_shear(tmp_path, displacement="5 mm")
    text = test.read_text()
    slow = text.replace('"shear-block:20mmx10mm"', '"shear-block:40mmx20mm"').replace(
        "[loading]\n", '[loading]\nshear_velocity = "0.00625 m/s"\n'
    )
    assert slow.count("40mmx20mm") == 1 and slow.count("0.00625 m/s") == 1, "its keys moved"
    test.write_text(slow)
    # A shell's background job inherits SIGINT ignored, and then interrupt_main does nothing:
    # Python's own handler, as an interactive session has it, for the test's duration.
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    timer = threading.Timer(1.0, _thread.interrupt_main)
    started = time.monotonic()
    timer.start()
    try:
        with pytest.raises(KeyboardInterrupt):
            rockdem.run(test, out=tmp_path / "out")
    finally:
        timer.cancel()
        signal.signal(signal.SIGINT, previous)
    # The run stops at its first record (or genesis cycle) after the request.
    assert time.monotonic() - started < 30
    assert not (tmp_path / "out" / "summary.json").exists()
    # The next run is not interrupted by the old request.
    (tmp_path / "again").mkdir()
    result = rockdem.run(tiny_shear(tmp_path / "again"))
    assert result.summary["peak_strength_pa"] > 0


def test_a_biaxial_series_gives_one_result_per_confinement(tmp_path):
    test = tmp_path / "biaxial.toml"
    test.write_text(
        f'test = "biaxial"\nmaterial = "{MATERIAL.as_posix()}"\nshape = "rectangle:10mmx20mm"\nseed = 3\n'
        '[loading]\nconfinement = ["0.2 MPa", "1 MPa"]\nstrain_rate = "2 /s"\n[record]\nevery = 20\n'
    )
    results = rockdem.run(test, out=tmp_path / "out")
    assert isinstance(results, list) and len(results) == 2
    for r, sigma3 in zip(results, (0.2e6, 1e6)):
        assert r.summary["conditions"]["confinement_pa"] == pytest.approx(sigma3)
        assert r.dir.parent == tmp_path / "out" and (r.dir / "summary.json").exists()
    # More confinement, more strength; the series files are written as `rockdem run` writes them.
    assert results[1].summary["peak_strength_pa"] > results[0].summary["peak_strength_pa"]
    assert (tmp_path / "out" / "envelope.csv").exists()


def test_the_gil_is_released_while_a_test_runs(tmp_path):
    ticks = []
    stop = threading.Event()

    def count():
        while not stop.is_set():
            ticks.append(time.monotonic())
            time.sleep(0.01)

    other = threading.Thread(target=count)
    other.start()
    try:
        started = time.monotonic()
        rockdem.run(tiny_shear(tmp_path))
        ended = time.monotonic()
    finally:
        stop.set()
        other.join()
    # The other thread kept running through the test. Had the GIL been held it could not
    # have ticked at all until the end; a loaded machine may stretch each 10 ms sleep.
    during = [t for t in ticks if started < t < ended]
    assert len(during) >= max(5, 0.1 * (ended - started) / 0.01)


def test_warnings_are_the_command_lines(tmp_path):
    # Too fast and too small: genesis, the quasi-static checks and the rate check all warn.
    test = tiny_shear(tmp_path)
    test.write_text(test.read_text().replace("ramp_steps", 'shear_velocity = "1 m/s"\nramp_steps'))
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        rockdem.run(test, check_rate=True)
    ours = [str(w.message) for w in caught if issubclass(w.category, rockdem.RockdemWarning)]
    done = cli("run", str(test), "--out", str(tmp_path / "cli"), "--quiet", "--check-rate")
    assert done.returncode == 0, done.stderr
    theirs = [l.removeprefix("warning: ") for l in done.stderr.splitlines() if l.startswith("warning: ")]
    assert len(theirs) >= 3 and ours == theirs
