"""What the workflow costs before it computes: Snakemake's planning of a study's manifest.

1. A manifest of 100 reduced-order trials (``rft`` and ``ebt`` in turn, on the bundled larva's
   kinematics and morphology, with varied fluid viscosity and tracking noise): the dry run's wall
   time (``snakemake -n``: parsing, the manifest's validation, the DAG of every trial's jobs),
   and with it the jobs planned per trial.
2. An ``ibamr`` trial of 1000 dumps (empty IBAMR-shaped dump folders: a dry run lists and
   counts them, reads none): the dry run's wall time and its chunk jobs.
3. The start-up of one job's Python before it computes: ``import`` of the modules the internal-
   forces script uses, in a fresh interpreter.

Each in a copy of the project in a temporary folder, after the bundled larva has been made
there once (its files are the 100 trials' inputs). Last line: ``ratio <planning seconds per
trial of the 100-trial manifest over one job's Python start-up>``.
Run: .venv/bin/python benchmarks/planning.py   (about 3 minutes here)
"""

from __future__ import annotations

import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from _record import recorded

ROOT = Path(__file__).resolve().parents[1]
SNAKEMAKE = str(Path(sys.executable).parent / "snakemake")
COLUMNS = (
    "trial kinematics morphology fluid_source dumps fluid_forces fluid_density viscosity cfd_length_unit "
    "cfd_time_unit cfd_mass_unit nondimensional control_volume cfd_body_volume tracking_sd tracking_correlation_time"
).split()


def _copy_project(dst: Path):
    keep = ("Snakefile", "config", "workflow", "profiles", "data")
    for name in keep:
        src = ROOT / name
        (shutil.copytree if src.is_dir() else shutil.copy2)(src, dst / name)
    (dst / "src").symlink_to(ROOT / "src")


def _smk(cwd, *args):
    env = {"PATH": f"{ROOT / 'tests' / 'bin'}:{Path(sys.executable).parent}:/usr/bin:/bin", "HOME": str(cwd)}
    t0 = time.perf_counter()
    r = subprocess.run([SNAKEMAKE, *args], cwd=cwd, capture_output=True, text=True, env=env)
    wall = time.perf_counter() - t0
    if r.returncode:
        raise SystemExit(r.stdout[-3000:] + r.stderr[-3000:])
    return wall, r.stdout + r.stderr


def _jobs(out):
    table = out.split("Job stats:")[1].split("total")
    return int(table[1].split()[0])


def manifest_of(path: Path, rows):
    path.write_text("\t".join(COLUMNS) + "\n" + "".join("\t".join(r.get(c, "") for c in COLUMNS) + "\n" for r in rows))


def main():
    folder = Path(tempfile.mkdtemp(prefix="fishbeam-planning-"))
    try:
        _copy_project(folder)
        wall, _ = _smk(folder, "--cores", "2", "results/bundled/larva/kinematics.nc")
        print(f"the bundled larva made in the copy: {wall:.1f} s", flush=True)
        base = {
            "kinematics": "../results/bundled/larva/kinematics.nc",
            "morphology": "../results/bundled/larva/morphology.nc",
            "fluid_density": "1000",
            "cfd_length_unit": "1",
            "cfd_time_unit": "1",
            "cfd_mass_unit": "1",
            "nondimensional": "false",
        }
        rows = [
            {
                **base,
                "trial": f"study-{k:03d}",
                "fluid_source": ("rft", "ebt")[k % 2],
                "viscosity": f"{0.8e-3 + 1e-5 * k:.6g}",
                "tracking_sd": f"{(2 + k % 5) * 1e-6:.3g}",
            }
            for k in range(100)
        ]
        study = folder / "config" / "study.tsv"
        manifest_of(study, rows)
        config = ["--config", f"trials={study}", "validation={comparisons: {}}"]
        wall, out = _smk(folder, "-n", "--cores", "2", *config)
        jobs = _jobs(out)
        per_trial = wall / len(rows)
        print(
            f"100-trial manifest (rft/ebt), dry run: {wall:.1f} s ({per_trial:.3f} s per trial), {jobs} jobs planned "
            f"({(jobs - 1) / len(rows):.1f} per trial)",
            flush=True,
        )
        dumps = folder / "dumps1000"
        for k in range(1000):
            d = dumps / f"visit_dump.{10 * k:05d}"
            d.mkdir(parents=True)
            (d / "summary.samrai").touch()
            (d / "processor_cluster.00000.samrai").touch()
        big = folder / "config" / "big.tsv"
        manifest_of(
            big,
            [
                {
                    **base,
                    "trial": "big",
                    "fluid_source": "ibamr",
                    "dumps": "../dumps1000",
                    "viscosity": "0.0008301",
                    "cfd_length_unit": "0.001",
                    "cfd_time_unit": "0.001",
                    "cfd_mass_unit": "0.000001",
                    "control_volume": "false",
                }
            ],
        )
        wall, out = _smk(folder, "-n", "--cores", "2", "--config", f"trials={big}", "validation={comparisons: {}}")
        print(f"1000-dump ibamr trial, dry run: {wall:.1f} s, {_jobs(out)} jobs planned", flush=True)
        t0 = time.perf_counter()
        imports = "import fishbeam.stages.inverse, fishbeam.stages.trial, fishbeam.io, xarray, scipy.interpolate"
        subprocess.run([sys.executable, "-c", imports], check=True)
        startup = time.perf_counter() - t0
        print(f"one job's Python start-up and imports (internal_forces' modules): {startup:.2f} s", flush=True)
    finally:
        shutil.rmtree(folder, ignore_errors=True)
    print(f"planning per trial over one job's start-up: {per_trial / startup:.2f}")
    print(f"ratio {per_trial / startup:.2f}")


if __name__ == "__main__":
    with recorded(__file__):
        main()
