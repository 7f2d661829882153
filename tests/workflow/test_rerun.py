"""What re-runs after an input changes inside a CFD dump folder: only the chunk that holds it
(issue 34: one changed dump re-extracted every chunk of its trial)."""

from conftest import copy_project, planned_rules, smk

CHUNKS = ["results/eel3d/fluid_chunks/offset3/chunk0.nc", "results/eel3d/fluid_chunks/offset3/chunk1.nc"]


def _planned_chunks(project, *args):
    r = smk(project, "-n", "--cores", "1", *CHUNKS, *args)
    out = r.stdout + r.stderr
    return {c for c in CHUNKS if f"output: {c}" in out}


def test_a_changed_dump_reextracts_its_own_chunk_only(tmp_path):
    project = copy_project(tmp_path)
    rows = (project / "config/trials.tsv").read_text().splitlines()
    eel = next(r for r in rows if r.startswith("eel3d\t"))
    (project / "config/eel.tsv").write_text(rows[0] + "\n" + eel + "\n")
    (project / "config/eel.yaml").write_text("trials: config/eel.tsv\nfluid:\n  dumps_per_chunk: 3\n")
    args = ("--configfile", "config/config.yaml", "config/eel.yaml")
    smk(project, "--cores", "2", *CHUNKS, *args)  # 6 dumps: 0, 40, 80 | 120, 160, 200
    assert _planned_chunks(project, *args) == set()
    viz = project / "data/ibamr-eel3d/viz_eel3d"
    # other content under the same name (Snakemake compares the checksums of small inputs)
    patch_file = viz / "visit_dump.00160/processor_cluster.00001.samrai"  # in chunk 1
    patch_file.write_bytes(patch_file.read_bytes() + b"\0")
    assert _planned_chunks(project, *args) == {CHUNKS[1]}
    summary = viz / "visit_dump.00040/summary.samrai"  # a dump's grid: every chunk's offset in cells
    summary.write_bytes(summary.read_bytes() + b"\0")
    assert _planned_chunks(project, *args) == set(CHUNKS)
    assert "bundled_larva" not in planned_rules(project, *CHUNKS, *args)
