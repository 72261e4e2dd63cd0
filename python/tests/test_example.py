"""The notebook example runs as written, on the tiny direct shear instead of the main one."""

import json
import os

import pytest

from conftest import REPO

NOTEBOOK = REPO / "examples" / "python" / "direct_shear.ipynb"


def test_the_notebook_cells_run_in_order(tmp_path, monkeypatch):
    pytest.importorskip("matplotlib")
    cells = [c for c in json.loads(NOTEBOOK.read_text())["cells"] if c["cell_type"] == "code"]
    source = ["".join(c["source"]) for c in cells]
    main = 'test = examples / "direct-shear.toml"'
    assert any(main in s for s in source), "the notebook runs the main direct shear"
    # The notebook's folder is its working folder; its output goes to a temporary one.
    monkeypatch.chdir(NOTEBOOK.parent)
    monkeypatch.syspath_prepend(str(NOTEBOOK.parent))
    namespace = {}
    for s in source:
        s = s.replace(main, 'test = examples / "sweep-tiny" / "shear.toml"')
        s = s.replace('examples.parent / "out"', f"Path({str(tmp_path)!r})")
        exec(compile(s, str(NOTEBOOK), "exec"), namespace)
    result = namespace["result"]
    assert result.summary["peak_strength_pa"] > 0
    assert (result.dir / "stress-and-cracks.png").stat().st_size > 0
    assert os.fspath(result.dir).startswith(str(tmp_path))
