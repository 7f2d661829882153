"""The workflow through a real one-node SLURM cluster (Debian's slurm-wlm and munge), installed
and started by the tests, against the local run."""

import os
import re
import shutil
import subprocess
import time
from pathlib import Path

import pytest
import xarray as xr

from conftest import ROOT, copy_project, smk

pytestmark = pytest.mark.slow
TOOL = ROOT / "tools" / "slurm-local.sh"
JOBCOMP = Path("/var/log/slurm/jobcomp.log")


@pytest.fixture(scope="session")
def cluster():
    """The one-node cluster, up until the session ends: with SLURM installed but its controller
    down, every later snakemake call (local ones too) would wait 9 s on the SLURM plugin's
    `scontrol show config` at start-up."""
    if os.geteuid() != 0:
        pytest.skip("the SLURM tests install and start daemons: they need root (CI runs as root)")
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


def _submitted(log):
    """(rule, SLURM job id) of every job the SLURM executor submitted, from Snakemake's console."""
    return re.findall(r"Job \d+ has been submitted with SLURM jobid (\d+) \(log: [^)]*rule_(\w+?)/", log)


def test_production_size_chunk_within_its_memory_request(cluster, tmp_path):
    """One fluid-force job of a production-size trial (the larva at l/250: 4 levels, 602 patches of
    at most 32^3 cells over 8 processor files; two dumps, P and U) through SLURM with the
    control volume: SLURM gives it the rule's mem_mb, and the job's own peak memory (Snakemake's
    benchmark of it) stays within that request."""
    import yaml

    from fishbeam.validation.reference.larva import LarvaTrial
    from fishbeam.validation.reference.production import write_production_dumps

    project = copy_project(tmp_path)
    data = project / "data" / "production"
    levels, _ = write_production_dumps(data / "viz", n_dumps=2, extra=False)
    assert sum(len(L.boxes) for L in levels) > 500
    larva = LarvaTrial()
    larva.kinematics().to_netcdf(data / "kinematics.nc")
    larva.morphology().to_netcdf(data / "morphology.nc")
    header = (project / "config" / "trials.tsv").read_text().splitlines()[0].split("\t")
    row = dict.fromkeys(header, "")
    row.update(
        trial="production",
        kinematics="../data/production/kinematics.nc",
        morphology="../data/production/morphology.nc",
        fluid_source="ibamr",
        dumps="../data/production/viz",
        fluid_density="1000",
        viscosity="0.0008301",
        cfd_length_unit="0.001",
        cfd_time_unit="0.001",
        cfd_mass_unit="0.000001",
        nondimensional="false",
        control_volume="true",
    )
    manifest = project / "config" / "production.tsv"
    manifest.write_text("\t".join(header) + "\n" + "\t".join(row[c] for c in header) + "\n")
    mem_mb = yaml.safe_load((project / "config" / "config.yaml").read_text())["fluid"]["job"]["mem_mb"]
    r = smk(
        project,
        "--profile",
        "profiles/slurm",
        "results/production/fluid_chunks/offset3/chunk0.nc",
        "--slurm-init-seconds-before-status-checks",
        "1",
        "--config",
        f"trials={manifest}",
        "validation={comparisons: {}}",
    )
    log = r.stdout + r.stderr
    (job,) = [j for j, rule in _submitted(log) if rule == "fluid_forces_chunk"]
    time.sleep(2)
    record = [l for l in JOBCOMP.read_text().splitlines() if f"JobId={job} " in l]
    assert record and "JobState=COMPLETED" in record[0], record
    tres = re.search(r"Tres=\S*mem=(\d+)M", record[0])
    assert tres and int(tres.group(1)) == mem_mb, record[0]  # SLURM was asked for the rule's mem_mb
    bench = (project / "logs/production/benchmarks/fluid_chunk0.tsv").read_text().splitlines()
    cols = dict(zip(bench[0].split("\t"), bench[1].split("\t")))
    peak = float(cols["max_rss"])
    assert 0 < peak <= mem_mb, cols
    with xr.open_dataset(project / "results/production/fluid_chunks/offset3/chunk0.nc") as ds:
        assert ds.sizes["time"] == 2 and ds.attrs["control_volume"] == 1
        assert ds.attrs["quadrature_points_per_dump"] > 100_000 and ds.patches_read.values.min() > 20
    print(f"production chunk: peak {peak:.0f} MB of {mem_mb} MB requested, {cols['s']} s")


# After the production test: by then the other worker has made the default run it compares with.
def test_larva_trial_through_slurm_equals_local_run(cluster, ran, tmp_path):
    """The bundled larva's stages through SLURM, its dumps in 3 fluid-force jobs (the local run has
    2): every job completes in SLURM's own records and the outputs equal the local run's bytes.
    The bundled trial itself (its synthetic dumps: a minute of one core) is the local run's,
    copied with its times; the gather is a checkpoint, so one still runs through SLURM."""
    local, _ = ran
    project = copy_project(tmp_path)
    shutil.copytree(local / "results/bundled/larva", project / "results/bundled/larva")
    targets = ["larva/fluid_forces.nc", "larva/internal_forces.nc", "larva/power.nc", "larva-truth/internal_forces.nc"]
    extra = tmp_path / "chunks.yaml"
    extra.write_text("fluid:\n  dumps_per_chunk: 10\n")  # 3 fluid-force jobs of the 29 dumps (2 locally)
    t0 = time.time()
    r = smk(
        project,
        "--profile",
        "profiles/slurm",
        *[f"results/{t}" for t in targets],
        "--slurm-init-seconds-before-status-checks",
        "1",  # the profile's 5 s: a test cluster answers at once, and the wait grows by 10 s per check
        "--configfile",
        "config/config.yaml",
        str(extra),
    )
    log = r.stdout + r.stderr
    run_id = re.search(r"SLURM run ID: ([0-9a-f-]{36})", log)
    assert run_id, log[-3000:]
    jobs = _submitted(log)
    assert sum(rule == "fluid_forces_chunk" for _, rule in jobs) == 3, log[-3000:]
    assert "fluid_forces" in {rule for _, rule in jobs} and "bundled_larva" not in {rule for _, rule in jobs}
    time.sleep(2)
    assert len(_completed_jobs(run_id.group(1))) == len(jobs)
    assert subprocess.run(["squeue", "-h"], capture_output=True, text=True).stdout.strip() == ""
    for rel in targets + ["larva/fictitious_forces.nc"]:
        with xr.open_dataset(local / "results" / rel) as a, xr.open_dataset(project / "results" / rel) as b:
            assert a.identical(b), rel
    assert (project / "results/larva/fluid_forces.nc").read_bytes() == (
        local / "results/larva/fluid_forces.nc"
    ).read_bytes()
    print(f"SLURM run: {len(jobs)} jobs in {time.time() - t0:.0f} s")
