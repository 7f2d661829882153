"""The workflow through a real one-node SLURM cluster (Debian's slurm-wlm and munge), installed and
started by the test, against a local run."""

import os
import re
import subprocess
import time
from pathlib import Path

import pytest
import xarray as xr

from conftest import ROOT, copy_project, smk

pytestmark = pytest.mark.slow
TOOL = ROOT / "tools" / "slurm-local.sh"
JOBCOMP = Path("/var/log/slurm/jobcomp.log")


@pytest.fixture(scope="module")
def cluster():
    if os.geteuid() != 0:
        pytest.fail("the SLURM test installs and starts daemons: it must run as root (CI does)")
    running_before = {
        d
        for d in ("munged", "slurmctld", "slurmd")
        if subprocess.run(["pgrep", "-x", d], capture_output=True).returncode == 0
    }
    subprocess.run([str(TOOL), "install"], check=True)
    subprocess.run([str(TOOL), "start"], check=True)
    yield
    if not running_before:  # stop only what this test started
        subprocess.run([str(TOOL), "stop"], check=True)


def _completed_jobs(name):
    if not JOBCOMP.exists():
        return []
    return [l for l in JOBCOMP.read_text().splitlines() if f"Name={name} " in l and "JobState=COMPLETED" in l]


def test_default_workflow_through_slurm_equals_local_run(cluster, ran, tmp_path):
    local, _ = ran
    project = copy_project(tmp_path)
    extra = tmp_path / "chunks.yaml"
    extra.write_text("fluid:\n  chunks: 4\n")  # more fluid-force jobs than the local run's 2
    t0 = time.time()
    r = smk(project, "--profile", "profiles/slurm", "--configfile", "config/config.yaml", str(extra))
    log = r.stdout + r.stderr
    run_id = re.search(r"SLURM run ID: ([0-9a-f-]{36})", log)
    assert run_id, log[-3000:]
    # SLURM's own records: every submitted job completed under this run's name
    n_submitted = len(re.findall(r"Job \d+ has been submitted with SLURM jobid (\d+)", log))
    assert n_submitted >= 10, log[-3000:]
    time.sleep(2)
    assert len(_completed_jobs(run_id.group(1))) == n_submitted
    assert subprocess.run(["squeue", "-h"], capture_output=True, text=True).stdout.strip() == ""
    # outputs equal the local run (the 4-chunk gather included)
    for rel in (
        "larva/fluid_forces.nc",
        "larva/internal_forces.nc",
        "larva/power.nc",
        "larva/fictitious_forces.nc",
        "larva-truth/internal_forces.nc",
        "validation/cantilever.nc",
        "validation/reconstruction.nc",
    ):
        with xr.open_dataset(local / "results" / rel) as a, xr.open_dataset(project / "results" / rel) as b:
            assert a.identical(b), rel
    assert (project / "results/larva/fluid_forces.nc").read_bytes() == (
        local / "results/larva/fluid_forces.nc"
    ).read_bytes()
    print(f"SLURM run: {n_submitted} jobs in {time.time() - t0:.0f} s")
