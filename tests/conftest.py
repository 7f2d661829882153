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

# The order pytest-xdist hands test files to its two workers (--dist loadfile, in this order,
# each to the first worker free): the default run's file first, so that one worker starts the
# run at once; the long files that need no default run next, on the other worker meanwhile; the
# SLURM tests, which read the default run, after them (by then it is made), their production
# test first; the rest in collection order, to whichever worker is free.
FIRST = (
    "test_workflow.py",
    "test_uncertainty_stage.py",
    "test_controlvolume.py",
    "test_sampling_scale.py",
    "test_tracker_trial.py",
    "test_slurm.py",
)


def pytest_collection_modifyitems(session, config, items):
    rank = {name: i for i, name in enumerate(FIRST)}
    items.sort(key=lambda item: rank.get(item.path.name, len(FIRST)))  # stable: file order kept otherwise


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


def eel_run():
    """``(kin, morph, info)`` of IBAMR's own eel3d run (data/ibamr-eel3d), placed as IBAMR moved it."""
    from fishbeam.adapters.eel3d import eel_inputs, table_names

    run = ROOT / "data" / "ibamr-eel3d"
    n = table_names(run)
    tables = (n["com"], n["rot"], n["trans"])
    first = run / "viz_eel3d" / "visit_dump.00040"
    return eel_inputs(run / "input3d_small", run / "eel3d.vertex", *tables, first, console_log=run / "console.log")


def copy_project(dst):
    for name in ("Snakefile", "config", "workflow", "src", "profiles", "data"):
        src = ROOT / name
        (shutil.copytree if src.is_dir() else shutil.copy)(src, dst / name)
    return dst


@pytest.fixture(scope="session")
def project(tmp_path_factory):
    """A copy of the project's workflow, to run and edit without touching the checkout."""
    return copy_project(tmp_path_factory.mktemp("project"))


@pytest.fixture(scope="session")
def ran(tmp_path_factory, worker_id):
    """The default workflow run, made once per test session: (project folder, wall seconds).

    With pytest-xdist's workers the first to ask makes it, in a folder all workers share, under
    a file lock the others wait on; they then read the same folder (its outputs cannot be copied
    elsewhere: Snakemake's code record holds the folder). The tests that edit or re-run that
    project live in tests/workflow/test_workflow.py, on one worker (--dist loadfile); other files only read
    it. What the run printed is in ``console.txt`` beside the project (:func:`default_run_console`).
    """
    import fcntl
    import json

    shared = tmp_path_factory.getbasetemp()
    if worker_id != "master":
        shared = shared.parent  # the folder of this session's workers
    root = shared / "default-run"
    with open(shared / "default-run.lock", "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)  # released when the file closes
        done = shared / "default-run.json"
        if not done.exists():
            project = shared / "default-run-project"
            project.mkdir()
            copy_project(project)
            t0 = time.time()
            r = smk(project, "--cores", "2", check=False)
            root.mkdir()
            (root / "console.txt").write_text(r.stdout + r.stderr)
            failed = f"the default run failed ({r.returncode}):\n{r.stdout[-3000:]}\n{r.stderr[-3000:]}"
            done.write_text(
                json.dumps({"project": str(project), "elapsed": time.time() - t0, "error": r.returncode and failed})
            )
        record = json.loads(done.read_text())
    if record["error"]:  # one failed run, reported by every test that needs it (not made twice)
        raise AssertionError(record["error"])
    return Path(record["project"]), record["elapsed"]


def default_run_console(project) -> str:
    """What the default run printed (see :func:`ran`)."""
    return (Path(project).parent / "default-run" / "console.txt").read_text()


def imported_modules(project, scripts):
    """{script: the fishbeam modules it really imports}: each script's import statements executed
    in one fresh interpreter, the fishbeam modules forgotten between scripts (an independent
    measurement of what the workflow derives from the source; the third-party libraries stay
    loaded, so the scripts after the first cost little)."""
    import ast
    import json

    statements = {}
    for script in scripts:
        tree = ast.parse((project / "workflow/scripts" / script).read_text())
        statements[script] = "\n".join(ast.unparse(n) for n in tree.body if isinstance(n, (ast.Import, ast.ImportFrom)))
    code = f"""
import json, sys
sys.path.insert(0, 'workflow/scripts'); sys.path.insert(0, 'src')
found = {{}}
for script, lines in {statements!r}.items():
    for k in [k for k in sys.modules if k.startswith('fishbeam') or k.startswith('_common')]:
        del sys.modules[k]
    exec(lines, {{}})
    found[script] = sorted(m.__file__ for k, m in sys.modules.items() if k.startswith('fishbeam') and m.__file__)
print(json.dumps(found))
"""
    out = subprocess.run([sys.executable, "-c", code], cwd=project, capture_output=True, text=True, check=True).stdout
    return {s: {os.path.relpath(f, project / "src/fishbeam") for f in files} for s, files in json.loads(out).items()}
