"""The tutorial (docs/tutorial.py, a literate script) runs as written: from a DeepLabCut file and
IBAMR-format dumps to N, Q and M with the library alone, and its maps."""

import subprocess
import sys

import numpy as np
import pytest
import xarray as xr
from conftest import ROOT


def test_the_tutorial_runs_and_gives_the_moments(tmp_path):
    pytest.importorskip("movement")
    r = subprocess.run(
        [sys.executable, str(ROOT / "docs" / "tutorial.py"), str(tmp_path)],
        capture_output=True,
        text=True,
        cwd=tmp_path,
    )
    assert r.returncode == 0, r.stdout[-3000:] + r.stderr[-3000:]
    assert "Warning" not in r.stderr, r.stderr[-3000:]
    with xr.open_dataset(tmp_path / "internal_forces.nc") as ds:
        M = ds.bending_moment.values
    assert np.isfinite(M).all() and np.abs(M).max() > 0
    assert np.abs(M[:, [0, -1]]).max() < 1e-12 * np.abs(M).max()  # free ends
    assert (tmp_path / "maps.png").stat().st_size > 10_000
