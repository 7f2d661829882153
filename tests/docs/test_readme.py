"""The README is a guide a newcomer can follow: short, no commit hashes, and its "Your own trial"
steps, run as written (the shell blocks in order, in a copy of the project), give a result."""

import re
import subprocess
import sys
from pathlib import Path

import xarray as xr
from conftest import ROOT, copy_project

README = (ROOT / "README.md").read_text()


def test_the_readme_is_a_guide_not_a_log():
    assert len(README.splitlines()) <= 150
    hashes = re.findall(r"\b[0-9a-f]{7,40}\b", README)  # what a short commit hash looks like
    assert not hashes, f"commit hashes in the README: {hashes} (measured figures go to docs/benchmarks.md)"
    assert "## Your own trial" in README


def _own_trial_blocks():
    section = README.split("## Your own trial", 1)[1].split("\n## ", 1)[0]
    blocks = re.findall(r"```bash\n(.*?)```", section, re.S)
    assert len(blocks) >= 4, "the walk-through lost its commands"
    return [re.sub(r"^ {3}", "", b, flags=re.M) for b in blocks]  # the blocks are indented in the list


def test_your_own_trial_as_written_gives_a_result(tmp_path):
    project = copy_project(tmp_path)
    bin_dir = Path(sys.executable).parent
    script = "set -euo pipefail\nexport PATH=" + str(ROOT / "tests" / "bin") + ":$PATH\n"
    for block in _own_trial_blocks():
        script += block.replace(".venv/bin/", f"{bin_dir}/") + "\n"
    env_path = f"PYTHONPATH={project / 'src'}"
    r = subprocess.run(["bash", "-c", f"export {env_path}\n{script}"], cwd=project, capture_output=True, text=True)
    assert r.returncode == 0, r.stdout[-3000:] + r.stderr[-3000:]
    out = project / "results/mytrial"
    with xr.open_dataset(out / "internal_forces.nc") as ds:
        M = ds.bending_moment.values
        assert ds.sizes["time"] == 61 and abs(M).max() > 0 and (abs(M[:, [0, -1]]) < 1e-12 * abs(M).max()).all()
    assert (out / "maps.png").stat().st_size > 10_000
    assert "warnings raised: none" in r.stdout + r.stderr
