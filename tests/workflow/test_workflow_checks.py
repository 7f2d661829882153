"""Issue 34 through the workflow itself: an input no fish has stops its first stage with the
message on the console, and what the plane model cannot see is in the end-of-run summary."""

import re

import numpy as np
from conftest import smk

from fishbeam.io import save_dataset
from fishbeam.validation.reference.larva import LarvaTrial


def _trial(project, name, kin, morph):
    cfg = project / "config"
    save_dataset(kin, cfg / f"{name}_kinematics.nc", "test")
    save_dataset(morph, cfg / f"{name}_morphology.nc", "test")
    rows = (cfg / "trials.tsv").read_text().splitlines()
    row = next(r for r in rows if r.startswith("larva-rft\t"))
    row = (
        row.replace("larva-rft", name, 1)
        .replace("../results/bundled/larva/kinematics.nc", f"{name}_kinematics.nc")
        .replace("../results/bundled/larva/morphology.nc", f"{name}_morphology.nc")
    )
    manifest = cfg / f"{name}_trials.tsv"
    manifest.write_text(rows[0] + "\n" + row + "\n")
    return manifest


def test_a_morphology_in_mm_labelled_m_stops_the_first_stage(project):
    larva = LarvaTrial(n_s=41)
    morph = larva.morphology()
    for v in ("width", "height"):
        morph[v] = morph[v] * 1000.0
    morph = morph.drop_vars(["area", "second_moment"])
    manifest = _trial(project, "mm", larva.kinematics(), morph)
    r = smk(project, "--cores", "1", "results/mm/internal_forces.nc", "--config", f"trials={manifest}", check=False)
    out = r.stdout + r.stderr
    assert r.returncode != 0
    assert re.search(
        r"fishbeam fictitious_forces \[trial=mm\]: ERROR: InputError: .*mm_morphology.nc: variable 'width' is at "
        r"most 0.45 m on a body 0.0038 m long .*checks.section_fraction_range",
        out,
    ), out[-3000:]
    assert not (project / "results/mm/fictitious_forces.nc").exists()


def test_a_body_out_of_its_plane_is_in_the_end_of_run_summary(project):
    larva = LarvaTrial(n_s=41)
    kin = larva.kinematics()
    s, t = kin.s.values, kin.time.values
    lift = 0.1 * s[-1] * (s / s[-1]) ** 2 * np.sin(2 * np.pi * larva.frequency * t)[:, None]  # tail 10 % of l
    kin["centreline"] = (
        kin.centreline.dims,
        kin.centreline.values + lift[..., None] * larva.plane[:, 2],
        kin.centreline.attrs,
    )
    manifest = _trial(project, "oop", kin, larva.morphology())
    r = smk(project, "--cores", "2", "results/oop/internal_forces.nc", "--config", f"trials={manifest}")
    out = r.stdout + r.stderr
    summary = out.split("fishbeam: results in")[1]
    assert "warnings raised:" in summary and "warnings raised: none" not in summary
    assert re.search(r"logs/oop/fictitious_forces.log: the centreline leaves its deformation plane by up to", summary)
