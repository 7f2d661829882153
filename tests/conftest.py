import os
import re
import shutil
import subprocess
import sys
import time
from pathlib import Path

import pytest

from fishbeam.validation.reference.swimmer import SwimmerParameters, reference_dataset, simulate_swimmer


@pytest.fixture(scope="session")
def swimmer():
    """A reference swimmer (1000 steps per cycle) and its parameters, shared by tests."""
    p = SwimmerParameters(steps_per_cycle=1000)
    ref = reference_dataset(p, simulate_swimmer(p))
    return p, ref


ROOT = Path(__file__).resolve().parents[1]
SNAKEMAKE = str(Path(sys.executable).parent / "snakemake")


def smk(cwd, *args, check=True):
    """Run snakemake in ``cwd``; raise with its output if it fails (unless ``check`` is False)."""
    env = dict(os.environ, PYTHONPATH=os.pathsep.join([str(Path(cwd) / "src"), os.environ.get("PYTHONPATH", "")]))
    if not any("slurm" in str(a) for a in args):  # a local run: no 9 s wait on a stopped SLURM (tests/bin)
        env["PATH"] = os.pathsep.join([str(ROOT / "tests" / "bin"), env.get("PATH", "")])
    r = subprocess.run([SNAKEMAKE, *args], cwd=cwd, capture_output=True, text=True, env=env)
    if check and r.returncode != 0:
        raise AssertionError(
            f"snakemake {' '.join(args)} failed ({r.returncode}):\n{r.stdout[-3000:]}\n{r.stderr[-3000:]}"
        )
    return r


def planned_rules(cwd, *args):
    """Rule names of the jobs a dry run plans (from its job-stats table)."""
    r = smk(cwd, "-n", "--cores", "2", *args)
    out = r.stdout + r.stderr
    if "Nothing to be done" in out:
        return set()
    table = out.split("Job stats:")[1].split("total")[0]
    return {m.group(1) for m in re.finditer(r"^(\w+)\s+\d+\s*$", table, re.M)} - {"job"}


def copy_project(dst):
    for name in ("Snakefile", "config", "workflow", "src", "profiles", "data"):
        src = ROOT / name
        (shutil.copytree if src.is_dir() else shutil.copy)(src, dst / name)
    return dst


@pytest.fixture(scope="session")
def project(tmp_path_factory):
    """A copy of the project's workflow, to run and edit without touching the checkout."""
    return copy_project(tmp_path_factory.mktemp("project"))


CONSOLE = {}  # what the default run printed, for tests that read the console


@pytest.fixture(scope="session")
def ran(project):
    """The default workflow run once on this machine: (project folder, wall seconds, console)."""
    t0 = time.time()
    r = smk(project, "--cores", "2")
    CONSOLE["default_run"] = r.stdout + r.stderr
    return project, time.time() - t0
