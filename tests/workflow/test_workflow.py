"""The Snakemake workflow end to end, in a temporary copy of the project."""

import json
import os
import re
import subprocess
from pathlib import Path

import pytest
import xarray as xr
import yaml

from conftest import copy_project, default_run_console, imported_modules, planned_rules, smk

pytestmark = pytest.mark.slow
# The tests that edit or re-run the default run's project (the `ran` fixture) live in this one
# file: pytest-xdist's --dist loadfile runs a file on one worker, so no two of them touch that
# project at once. The SLURM tests (tests/workflow/test_slurm.py) only read it, from the other worker:
# the larva's and larva-truth's results and the bundled larva, which no test here may rewrite.


def test_dry_run_plans_the_whole_dag(tmp_path):
    rules = planned_rules(copy_project(tmp_path))
    assert {
        "bundled_larva",
        "fluid_forces_chunk",
        "fluid_forces",
        "fictitious_forces",
        "internal_forces",
        "power",
        "trial_figures",
        "cantilever",
        "reference_swimmer",
        "reference_swimmer_figures",
        "offset_study",
        "larva_comparison",
        "eel3d_inputs",
        "ibamr_eel3d",
        "ibamr_eel3d_internal",
        "actuation",
        "cohort",
        "all",
    } <= rules


def test_full_default_run_within_time_and_bars(ran):
    project, elapsed = ran
    # the work of the run, robust to a loaded machine: the CPU
    # seconds of every job, from Snakemake's benchmark files, fit 5 minutes of this machine's 2 cores
    benchmarks = list((project / "logs").rglob("benchmarks/*.tsv"))
    assert len(benchmarks) >= 40
    rows = [dict(zip(*(line.split("\t") for line in b.read_text().splitlines()[:2]))) for b in benchmarks]
    cpu = sum(float(r["cpu_time"]) for r in rows)
    assert cpu < 2 * 300, f"the default run's jobs took {cpu:.0f} CPU seconds ({elapsed:.0f} s wall)"
    print(f"default run: {elapsed:.0f} s wall, {cpu:.0f} CPU seconds in {len(benchmarks)} jobs")
    console = default_run_console(project)
    # the run ends by saying where results are, which targets passed, and that its own defaults warn of nothing
    assert "fishbeam: results in results/<trial>/" in console and "PASS cantilever" in console
    assert "warnings raised: none" in console, console[-3000:]
    res = project / "results"
    for trial in ("larva", "larva-truth", "larva-rft", "larva-ebt", "eel3d"):
        for f in (
            "fluid_forces.nc",
            "fictitious_forces.nc",
            "internal_forces.nc",
            "power.nc",
            "maps.png",
            "maps.pdf",
            "uncertainty.nc",
            "uncertainty.png",
            "uncertainty.pdf",
            "contributions.nc",
            "muscle.nc",
            "waves.nc",
            "actuation.png",
            "actuation.pdf",
            "waves.png",
            "waves.pdf",
        ):
            assert (res / trial / f).stat().st_size > 0
    # the bars: config/config.yaml is their one statement; every summary records the one it used
    bars = yaml.safe_load((project / "config/config.yaml").read_text())["validation"]
    cant = json.loads((res / "validation/cantilever.json").read_text())
    assert cant["bar_fraction_of_length"] == bars["cantilever"]["bar_fraction_of_length"]
    assert cant["error_fraction_of_length"] < cant["bar_fraction_of_length"] and len(cant["refinement"]) >= 3
    rec = json.loads((res / "validation/reconstruction.json").read_text())
    for q, bar in bars["swimmer"]["bars_percent"].items():
        assert rec[q]["bar_percent"] == bar and rec[q]["max_error_percent_of_peak"] < bar, q
    # Figs. S2D and S2E recovered from the motion: a target of its own in the summary
    assert rec["muscle"]["bars"] == bars["swimmer"]["muscle_bars"] and all(rec["muscle"]["passed"].values())
    assert "PASS muscle_recovery" in console
    off = json.loads((res / "validation/offset.json").read_text())
    assert off["bar_percent"] == bars["offset_study"]["bar_percent"]
    assert off["chosen_error_percent"] < off["bar_percent"]
    assert off["smallest_offset_below_bar"] <= off["chosen_offset"]  # the configured offset is among those below
    cmp_ = json.loads((res / "validation/larva_comparison.json").read_text())
    assert cmp_["bending_moment"]["rms_difference_percent_of_reference_peak"] < 5.0
    red = json.loads((res / "validation/reduced_comparison.json").read_text())
    assert set(red) == {"RFT", "EBT"}
    eel = json.loads((res / "validation/ibamr_eel3d.json").read_text())
    by_offset = {r["offset_cells"]: r for r in eel["offsets"]}
    for o, bar in bars["ibamr_eel3d"]["bars"].items():  # 3 cells: the trial's configured offset
        assert eel["bars"][str(float(o))] == bar and by_offset[float(o)]["max_corrected_error_over_peak"] <= bar
    assert eel["passed"] == {"2.0": True, "3.0": True}
    assert min(by_offset[3.0]["raw_over_ibamr_magnitude"]) > 1.4  # the raw traction is far off: the point
    # the second route: N, Q, M straight from the flow, against the inverse at every dump
    inner = json.loads((res / "validation/ibamr_eel3d_internal.json").read_text())
    assert [round(d["time"], 6) for d in inner["dumps"]] == [0.04, 0.08, 0.12, 0.16, 0.2]
    ib = bars["ibamr_eel3d"]["internal_bars"]
    assert inner["bars"] == ib
    assert inner["largest_inverse_M_max_over_peak"] <= ib["m_max"]
    assert inner["largest_inverse_M_rms_over_peak"] <= ib["m_rms"]
    assert inner["largest_inverse_Q_max_over_peak"] <= ib["q_max"]
    assert inner["passed"] == {"m_max": True, "m_rms": True, "q_max": True}
    # what the correction does: the inverse on the raw traction is far from the flow's M
    assert inner["largest_inverse_raw_traction_M_max_over_peak"] > 2 * inner["largest_inverse_M_max_over_peak"]

    for trial in ("larva", "larva-truth", "larva-rft", "larva-ebt", "eel3d"):
        with xr.open_dataset(res / trial / "uncertainty.nc") as u:
            sources = u.attrs["sources"].split(", ")
            expected = ["tracking", "offset", "basis"] if trial in ("larva", "eel3d") else ["tracking", "basis"]
            # the tissue's parameters: a source of the passive and muscle moments (eel3d has no tissue model)
            assert sources == expected + ([] if trial == "eel3d" else ["tissue"])
            for q in ("normal_force", "shear_force", "bending_moment"):
                for src in expected + ["combined"]:
                    assert {f"{q}_{src}_{v}" for v in ("sd", "lower", "upper")} <= set(u.data_vars), (trial, q, src)
                assert bool((u[f"{q}_combined_lower"] <= u[q]).all() and (u[q] <= u[f"{q}_combined_upper"]).all())
    # what N, Q, M are made of: on every bundled trial (each fluid source) the parts sum to them
    for trial in ("larva", "larva-truth", "larva-rft", "larva-ebt", "eel3d"):
        with (
            xr.open_dataset(res / trial / "contributions.nc") as c,
            xr.open_dataset(res / trial / "internal_forces.nc") as i,
        ):
            for q in ("normal_force", "shear_force", "bending_moment"):
                total = i[q].transpose("time", "s").values
                err = abs(c[q].sum("part").transpose("time", "s").values - total).max()
                assert err <= 1e-10 * abs(total).max(), (trial, q, err / abs(total).max())
        with xr.open_dataset(res / trial / "muscle.nc") as m, xr.open_dataset(res / trial / "waves.nc") as w:
            assert ("muscle_moment" in m) == (trial != "eel3d")  # nondimensional, no modulus in its row: no tissue
            assert 0 <= float(w.curvature_travelling_index) <= 1
    # the spatial rod: on every bundled trial (planar) it gives the plane model's N, Q, M; its
    # out-of-plane loads vanish where the fluid has no force normal to the plane, and are what the
    # CFD's (1e-4 of the in-plane force) makes on the ibamr trials
    for trial in ("larva", "larva-truth", "larva-rft", "larva-ebt", "eel3d"):
        with xr.open_dataset(res / trial / "internal_forces.nc") as i:
            assert i.attrs["model"] == "planar"
            for q in ("normal_force", "shear_force", "bending_moment"):
                assert abs(i[f"alternative_{q}"] - i[q]).max() <= 1e-9 * abs(i[q]).max(), (trial, q)
            level = 1e-9 if trial not in ("larva", "eel3d") else 1e-3
            for q in ("shear_force_dv", "bending_moment_dv", "torsion"):
                ref = i.shear_force if q == "shear_force_dv" else i.bending_moment
                assert abs(i[q]).max() <= level * abs(ref).max(), (trial, q)
        assert (res / trial / "spatial_maps.png").stat().st_size > 0
    rod = json.loads((res / "validation/spatial_rod.json").read_text())
    assert all(rod["passed"].values()) and rod["tail_out_of_plane_over_length"] >= 0.1
    assert rod["bars"] == bars["spatial_rod"]["bars"] and "PASS spatial_rod" in console
    cohort_rows = (res / "cohort/cohort.tsv").read_text().splitlines()
    assert len(cohort_rows) == 6 and cohort_rows[0].startswith("trial\t")
    with xr.open_dataset(res / "eel3d/fluid_forces.nc") as ff:
        assert ff.attrs["unit_system"].startswith("nondimensional") and ff.attrs["control_volume"] == 1
        assert {"total_surface_traction", "momentum_flux", "momentum_rate", "body_momentum"} <= set(ff.data_vars)
        added = {"annulus_force", "annulus_moment", "pressure_reference", "interior_velocity_misfit"}
        assert added <= set(ff.data_vars)
        assert ff.attrs["pressure_reference"] == "far_field"
        assert float(ff.interior_velocity_misfit.max()) < 0.5  # IBAMR's interior moves with the eel
        # IBAMR's step-0 dump is the fluid at rest while the eel already moves: no force time, no stencil
        assert ff.time.values[0] > 0 and ff.attrs["dumps_excluded"].startswith("t = 0:")
        assert str(ff.rate_scheme.values[0]) == "forward3"
    for name in (
        "cantilever",
        "reference_swimmer",
        "reconstruction",
        "muscle_recovery",
        "spatial_rod",
        "offset",
        "larva_comparison",
        "reduced_comparison",
        "ibamr_eel3d",
        "ibamr_eel3d_internal",
    ):
        assert (res / "validation" / f"{name}.png").exists() and (res / "validation" / f"{name}.pdf").exists()


def _planned_jobs(project, *args):
    """(rule, trial) of every job a dry run plans (trial None for a job without one)."""
    r = smk(project, "-n", "--cores", "2", *args)
    jobs, rule = set(), None
    for line in (r.stdout + r.stderr).splitlines():
        m = re.match(r"^(?:local)?(?:rule|checkpoint) (\w+):", line)
        if m:
            if rule:
                jobs.add((rule, None))
            rule = m.group(1)
        w = re.match(r"^\s+wildcards: .*trial=([\w-]+)", line)
        if w and rule:
            jobs.add((rule, w.group(1)))
            rule = None
    if rule:
        jobs.add((rule, None))
    return jobs


def test_adding_a_trial_reruns_that_trial_and_the_cohort_only(ran):
    project, _ = ran
    manifest = project / "config/trials.tsv"
    text = manifest.read_text()
    row = next(line for line in text.splitlines() if line.startswith("larva-rft\t"))
    try:
        manifest.write_text(text + row.replace("larva-rft\t", "larva-rft2\t", 1).replace("0.0008301", "0.0009") + "\n")
        jobs = _planned_jobs(project)
        assert {t for _, t in jobs} == {"larva-rft2", None}, sorted(jobs, key=str)
        assert {r for r, t in jobs if t is None} == {"cohort", "all"}
        assert {"fictitious_forces", "internal_forces", "uncertainty", "actuation"} <= {r for r, _ in jobs}
    finally:
        manifest.write_text(text)
    assert planned_rules(project) == set()


def test_second_run_has_nothing_to_do(ran):
    project, _ = ran
    assert planned_rules(project) == set()


def test_parameter_edit_reruns_only_its_dependents(ran):
    project, _ = ran
    cfg = project / "config/config.yaml"
    text = cfg.read_text()
    try:
        cfg.write_text(text.replace("solver: linear", "solver: lm"))
        assert planned_rules(project) == {
            "internal_forces",
            "trial_figures",
            "uncertainty",
            "larva_comparison",
            "reduced_comparison",
            "ibamr_eel3d_internal",
            "actuation",
            "cohort",
            "all",
        }
        cfg.write_text(text.replace("smoothing: 0.0 ", "smoothing: 0.5 "))
        assert planned_rules(project) == {
            "fictitious_forces",
            "fluid_forces_chunk",
            "fluid_forces",
            "fluid_forces_offset",
            "internal_forces",
            "power",
            "trial_figures",
            "uncertainty",
            "larva_comparison",
            "reduced_comparison",
            "ibamr_eel3d",
            "ibamr_eel3d_internal",
            "actuation",
            "cohort",
            "all",
        }
        # an acceptance check changes no number: nothing re-runs (it applies when a job next runs)
        edited = text.replace("arc_length_tolerance: 0.05 ", "arc_length_tolerance: 0.06 ")
        assert edited != text
        cfg.write_text(edited)
        assert planned_rules(project) == set()
        cfg.write_text(text.replace("normal_drag: 1.0 ", "normal_drag: 1.2 "))  # only the rft/ebt trials use it
        assert planned_rules(project) == {
            "fluid_forces",
            "internal_forces",
            "power",
            "trial_figures",
            "uncertainty",
            "reduced_comparison",
            "actuation",
            "cohort",
            "all",
        }
    finally:
        cfg.write_text(text)
    assert planned_rules(project) == set()


def _executed_rules(result):
    """Rule names of the jobs a (real) snakemake run executed, from its console."""
    return set(re.findall(r"^(?:local)?(?:rule|checkpoint) (\w+):", result.stdout + result.stderr, re.M))


def _job_graph(project, *how):
    """(rule of each job, job -> jobs that take its outputs), from snakemake --dag (``how``:
    --forceall by default)."""
    dot = smk(project, "--dag", *(how or ("--forceall",))).stdout
    rule_of = {j: label.split("\\n")[0] for j, label in re.findall(r'^\s*(\d+)\[label = "([^"]+)"', dot, re.M)}
    edges = {}
    for a, b in re.findall(r"^\s*(\d+) -> (\d+)", dot, re.M):
        edges.setdefault(a, set()).add(b)
    return rule_of, edges


def test_library_edit_reruns_exactly_the_rules_that_import_it(ran):
    """Editing a library module plans exactly the rules whose scripts import it (measured by
    importing each script's imports) and every job downstream of them."""
    project, _ = ran
    scripts = {
        r: re.search(r'script:\s*"\.\./scripts/(\w+\.py)"', block).group(1)
        for r, block in re.findall(
            r"^(?:rule|checkpoint) (\w+):(.*?)(?=^(?:rule|checkpoint) |\Z)",
            "\n".join(p.read_text() for p in sorted((project / "workflow/rules").glob("*.smk"))),
            re.M | re.S,
        )
        if "script:" in block
    }
    by_script = imported_modules(project, sorted(set(scripts.values())))
    imports = {r: by_script[sc] for r, sc in scripts.items()}
    # two job graphs, as a dry run plans: when the checkpoint (the bundled larva) is to run, the
    # jobs whose inputs it decides (the larva's fluid-force chunks) cannot be planned yet, as in
    # the --forceall graph; when it is not, they are, as in the graph with every other rule forced.
    rules_text = "\n".join(p.read_text() for p in sorted((project / "workflow/rules").glob("*.smk")))
    checkpoints = set(re.findall(r"^checkpoint (\w+):", rules_text, re.M))
    others = sorted(set(scripts) - checkpoints)
    graphs = [_job_graph(project), _job_graph(project, "--forcerun", *others)]

    def downstream(rules):
        rule_of, graph = graphs[0] if rules & checkpoints else graphs[1]
        jobs = {j for j, r in rule_of.items() if r in rules}
        out, todo = set(jobs), list(jobs)
        while todo:
            for nxt in graph.get(todo.pop(), ()):
                if nxt not in out:
                    out.add(nxt)
                    todo.append(nxt)
        return {rule_of[j] for j in out}

    modules = sorted(set().union(*imports.values()))
    assert {
        "body/kinematics.py",
        "fluid/ibamr/controlvolume.py",
        "fluid/dataset.py",
        "stages/frames.py",
        "adapters/eel3d.py",
    } <= set(modules)
    # the head-frame stage runs nothing of the fluid package (IBAMR reader, sampler, surface, ...)
    assert not any(m.startswith("fluid/") for m in imports["fictitious_forces"])
    # every package is exercised: each holds a module whose edit is tested below (by its group)
    packages = {m.rsplit("/", 1)[0] for m in modules if "/" in m}
    assert {"body", "fluid", "fluid/ibamr", "mechanics", "mechanics/forward", "stages"} <= packages
    # edit the AMR sampler, the module of each package that the fewest rules import (the sharpest
    # test of what must not re-run), then modules adding rules not yet covered until every rule has
    # been planned through an edit: modules imported by the same rules plan the same jobs, so this
    # exercises every package and every rule while keeping the suite short
    users = {m: frozenset(r for r, mods in imports.items() if m in mods) for m in modules}
    package = {m: m.rsplit("/", 1)[0] if "/" in m else "" for m in modules}
    chosen = ["fluid/ibamr/sampler.py"]
    for pkg in sorted(set(package.values())):
        inside = sorted(m for m in modules if package[m] == pkg and not m.endswith("__init__.py"))
        if inside and not any(package[m] == pkg for m in chosen):
            chosen.append(min(inside, key=lambda m: len(users[m])))
    covered = set().union(*(users[m] for m in chosen))
    while covered != set(imports):
        chosen.append(max(modules, key=lambda m: len(users[m] - covered)))
        covered |= users[chosen[-1]]
    assert {package[m] for m in chosen} == {package[m] for m in modules if not m.endswith("__init__.py")}
    groups = {m: m for m in chosen}
    for module in sorted(groups.values()):
        path = project / "src/fishbeam" / module
        text = path.read_text()
        try:
            path.write_text(text + "\n_FISHBEAM_TEST_EDIT = 1\n")  # code, not a comment
            direct = {r for r, mods in imports.items() if module in mods}
            jobs = downstream(direct)  # empty for a module only rules outside the default run import
            assert planned_rules(project) == (jobs | {"all"} if jobs else set()), module
        finally:
            path.write_text(text)
    assert planned_rules(project) == set()
    # a comment and a docstring edited in the module every rule imports plan nothing
    path = project / "src/fishbeam/io.py"
    text = path.read_text()
    try:
        edited = text.replace('"""', '"""Edited. ', 1).replace("\nimport ", "\n# a comment\nimport ", 1)
        assert edited != text
        path.write_text(edited)
        assert planned_rules(project) == set()
    finally:
        path.write_text(text)


def test_replacing_a_file_inside_a_dump_folder_reruns_its_trial(ran):
    project, _ = ran
    f = project / "data/ibamr-eel3d/viz_eel3d/visit_dump.00080/processor_cluster.00001.samrai"
    data, st = f.read_bytes(), f.stat()
    try:
        f.write_bytes(data + b"\0")  # same name, other content
        rules = planned_rules(project)
        assert {"fluid_forces_chunk", "fluid_forces", "ibamr_eel3d"} <= rules and "bundled_larva" not in rules
    finally:
        f.write_bytes(data)
        os.utime(f, ns=(st.st_atime_ns, st.st_mtime_ns))
    assert planned_rules(project) == set()


def test_single_stage_single_trial_is_one_command(ran):
    project, _ = ran
    r = smk(
        project,
        "-n",
        "--cores",
        "1",
        "--forcerun",
        "results/larva/power.nc",
        "--until",
        "power",
        "results/larva/power.nc",
    )
    stats = r.stdout.split("Job stats:")[1].split("total")[0]
    assert re.findall(r"^(\w+)\s+(\d+)\s*$", stats, re.M) == [("power", "1")], stats
    assert re.findall(r"^\s+output: (\S+)", r.stdout, re.M) == ["results/larva/power.nc"], r.stdout[-2000:]


def test_summary_reports_only_what_this_run_made(ran):
    """After the default run, a targeted run of another manifest: its summary names only that
    manifest's trial, no validation verdict (none of its targets), and no warning of a log an
    earlier run left (one is planted in an old log)."""
    project, _ = ran
    rows = (project / "config/trials.tsv").read_text().splitlines()
    row = next(r for r in rows[1:] if r.startswith("larva-rft\t")).replace("larva-rft\t", "other-rft\t", 1)
    manifest = project / "config" / "other_trials.tsv"
    manifest.write_text(rows[0] + "\n" + row + "\n")
    old_log = project / "logs/larva/power.log"
    text, st = old_log.read_text(), old_log.stat()
    old_log.write_text(text + "2026-01-01 00:00:00,000 WARNING planted by the test\n")
    os.utime(old_log, ns=(st.st_atime_ns, st.st_mtime_ns))
    try:
        r = smk(project, "--cores", "2", "results/other-rft/power.nc", "--config", f"trials={manifest}")
    finally:
        manifest.unlink()
        old_log.write_text(text)
        os.utime(old_log, ns=(st.st_atime_ns, st.st_mtime_ns))
    out = r.stdout + r.stderr
    assert "fishbeam: results in results/<trial>/ for other-rft; validation" in out, out[-2000:]
    assert "no validation target ran in this run" in out and "PASS" not in out and "FAIL" not in out
    assert "planted by the test" not in out and "warnings raised: none" in out, out[-2000:]


def test_manifest_elsewhere_with_relative_paths(project, tmp_path):
    other = tmp_path / "elsewhere"
    other.mkdir()
    rows = (project / "config/trials.tsv").read_text().splitlines()
    header, line = rows[0], rows[1]
    rel = os.path.relpath(project / "results", other)
    line = line.replace("../results", rel)
    (other / "trials.tsv").write_text(header + "\n" + line.replace("larva\t", "moved\t", 1) + "\n")
    rules = planned_rules(project, "--config", f"trials={other / 'trials.tsv'}")
    assert "internal_forces" in rules and "larva_comparison" not in rules


def test_bad_manifest_stops_before_any_job(project, tmp_path):
    """A bad manifest row stops the workflow at parsing, its message on the console (every kind of
    bad row is in tests/workflow/test_manifest.py, without Snakemake)."""
    rows = (project / "config/trials.tsv").read_text().splitlines()
    # the manifest's paths are relative to its own folder: put it beside the original
    target = project / "config" / "bad_trials.tsv"
    target.write_text(
        rows[0] + "\n" + rows[1].replace("../results/bundled/larva/morphology.nc", "/nowhere/m.nc", 1) + "\n"
    )
    try:
        r = smk(project, "--cores", "1", "--config", f"trials={target}", check=False)
    finally:
        target.unlink()
    out = r.stdout + r.stderr
    assert r.returncode != 0 and "trial 'larva', column 'morphology': /nowhere/m.nc does not exist" in out, out[-2000:]
    assert _executed_rules(r) == set()


@pytest.mark.parametrize(
    "override, key",
    [
        ("inverse:\n  n_control: 2\n", "n_control"),  # out of range
        ("validation:\n  swimmer:\n    length: -1.0\n", "length"),  # a negative length
        ("bogus_key: 1\n", "bogus_key"),  # an unknown key
        ("fluid:\n  offset: twenty\n", "offset"),  # a wrong type
    ],
)
def test_bad_config_value_names_the_key(project, tmp_path, override, key):
    extra = tmp_path / "override.yaml"
    extra.write_text(override)
    r = smk(project, "-n", "--cores", "1", "--configfile", "config/config.yaml", str(extra), check=False)
    assert r.returncode != 0 and key in (r.stdout + r.stderr)


def test_lint_is_clean(project):
    r = smk(project, "--lint")
    assert "good condition" in r.stdout + r.stderr


def test_report(ran):
    project, _ = ran
    smk(project, "--report", "report.html")
    html = (project / "report.html").read_text(errors="ignore")
    assert "cantilever" in html.lower()
    assert "uncertainty.png" in html  # the per-trial uncertainty figures are in the report


def test_data_error_reaches_the_console_and_leaves_no_output(project):
    """A kinematics file that is not NetCDF: the run stops, the console says which file and why
    (not only the log), and no output of the stage is left behind."""
    from fishbeam.validation.reference.larva import LarvaTrial

    bad = project / "config" / "text_kinematics.nc"
    bad.write_text("time,s,x\n0,0,0\n")
    morph = project / "config" / "broken_morphology.nc"
    LarvaTrial().morphology().to_netcdf(morph)  # a good morphology, without making the bundled trial
    rows = (project / "config/trials.tsv").read_text().splitlines()
    row = (
        rows[2]
        .replace("larva-truth", "broken", 1)
        .replace("../results/bundled/larva/kinematics.nc", "text_kinematics.nc")
        .replace("../results/bundled/larva/morphology.nc", morph.name)
    )
    manifest = project / "config" / "broken_trials.tsv"
    manifest.write_text(rows[0] + "\n" + row + "\n")
    try:
        r = smk(
            project,
            "--cores",
            "1",
            "results/broken/fictitious_forces.nc",
            "--config",
            f"trials={manifest}",
            check=False,
        )
    finally:
        bad.unlink()
        manifest.unlink()
        morph.unlink()
    assert r.returncode != 0
    out = r.stdout + r.stderr
    assert _executed_rules(r) == {"fictitious_forces"}, out[-3000:]  # the failing stage alone
    assert re.search(
        r"fishbeam fictitious_forces \[trial=broken\]: ERROR: InputError: .*text_kinematics.nc: is not a "
        r"NetCDF file",
        out,
    ), out[-3000:]
    assert not (project / "results/broken/fictitious_forces.nc").exists()


def test_empty_manifest_is_named(project, tmp_path):
    empty = tmp_path / "empty.tsv"  # not in the shared project: other tests run there
    empty.write_text("")
    r = smk(project, "-n", "--cores", "1", "--config", f"trials={empty}", check=False)
    assert r.returncode != 0 and "empty.tsv: the file is empty" in r.stdout + r.stderr


def test_yaml_exponent_numbers_are_numbers(project, tmp_path):
    """YAML 1.1 reads 2e-5 as a string; config/README.md spells numbers so: they are accepted."""
    extra = tmp_path / "override.yaml"
    extra.write_text("fluid:\n  offset: 2e-5\n  offset_unit: m\n")
    r = smk(project, "-n", "--cores", "1", "--configfile", "config/config.yaml", str(extra), check=False)
    assert r.returncode == 0, r.stdout[-2000:] + r.stderr[-2000:]


def test_every_output_variable_is_documented(ran):
    """docs/data-formats.md names every variable of every per-trial output of the default run."""

    project, _ = ran
    text = (Path(__file__).parents[2] / "docs" / "data-formats.md").read_text()
    missing = set()
    # uncertainty.nc names its variables <quantity>_<source>_<statistic>; the docs give that pattern
    # and its wave descriptors waves_<x> (x a scalar of waves.nc); waves.nc names its per-field
    # variables <field>_<descriptor>, and the docs give that pattern too
    pattern = re.compile(r"^(\w+?)_(tracking|offset|basis|tissue|combined)_(mean|sd|lower|upper)$")
    fields = re.compile(r"^(curvature|bending_moment|muscle_moment)_(\w+)$")

    def documented(v, nc=""):
        m = pattern.match(v)
        if nc == "uncertainty.nc" and m:
            src = "S" if m.group(2) != "combined" else "combined"
            return f"`Q_{src}_{m.group(3)}`" in text and documented(m.group(1), nc)
        if nc == "uncertainty.nc" and v.startswith("waves_"):
            return "`waves_<x>`" in text and documented(v[len("waves_") :], "waves.nc")
        f = fields.match(v)
        if nc == "waves.nc" and f:
            return f"`<field>_{f.group(2)}`" in text
        if nc == "uncertainty.nc" and v in ("normal_force", "shear_force", "bending_moment"):
            return "`Q`" in text
        return f"`{v}`" in text

    for nc in sorted((project / "results").glob("*/*.nc")) + sorted((project / "results").glob("*/uncertainty/*.nc")):
        if nc.parent.name in ("bundled", "validation"):
            continue
        with xr.open_dataset(nc) as ds:
            missing |= {f"{nc.name}:{v}" for v in ds.data_vars if not documented(v, nc.name)}
    assert not missing, sorted(missing)


def test_uncertainty_refuses_a_nominal_result_its_inputs_do_not_give(ran):
    """uncertainty.nc starts from internal_forces.nc: a file that its inputs no longer give is named."""

    from fishbeam.fluid.reduced_order import ResistiveCoefficients
    from fishbeam.stages.trial import open_trial
    from fishbeam.mechanics.uncertainty import TrackingNoise
    from fishbeam.stages.uncertainty import trial_uncertainty
    from fishbeam.io import InputError

    project, _ = ran
    res = project / "results"
    kin, morph = open_trial(res / "bundled/larva/kinematics.nc", res / "bundled/larva/morphology.nc")
    fluid = xr.load_dataset(res / "larva-rft/fluid_forces.nc")
    nominal = xr.load_dataset(res / "larva-rft/internal_forces.nc")
    kw = dict(
        source="rft",
        frames={"head_fraction": 0.1, "plane": "global", "derivative_scheme": "central", "smoothing": 0.0},
        inverse={"n_control": 12, "spline_degree": 5, "fixed_ends": True, "solver": "linear"},
        settings={"level": 0.9, "samples": 3, "seed": 1, "noise": TrackingNoise(5e-6), "n_control": [10]},
        fluid_params={"fluid_density": 1000.0, "viscosity": 0.0008301},
        reduced=ResistiveCoefficients("drag", 1.0, 1.0, 0.05),
    )
    ok = trial_uncertainty(kin, morph, fluid, nominal, **kw)
    assert ok.attrs["sources"] == "tracking, basis"
    again = trial_uncertainty(kin, morph, fluid, nominal, **kw)
    assert ok.identical(again)  # seeded: the same every run
    bad = nominal.copy()
    bad["bending_moment"] = bad.bending_moment * 1.01
    with pytest.raises(InputError, match="internal_forces.nc: 'bending_moment' differs"):
        trial_uncertainty(kin, morph, fluid, bad, **kw)


def test_a_job_runs_alone_in_one_python_process(ran):
    """workflow/scripts/_standalone.py: the job that makes a file, run outside the scheduler (for
    pdb or a profiler) with the snakemake object a job gets, writes the bytes the workflow wrote,
    also for a gather whose inputs a checkpoint decides; a file no rule makes is named. (Not the
    larva's own files: tests/workflow/test_slurm.py reads those from the other worker meanwhile.)"""
    import sys

    project, _ = ran
    for rel in ("results/larva-rft/power.nc", "results/larva/uncertainty/fluid_forces_offset2.nc"):
        path = project / rel
        before, st = path.read_bytes(), path.stat()
        path.unlink()
        try:
            r = subprocess.run(
                [sys.executable, "workflow/scripts/_standalone.py", rel], cwd=project, capture_output=True, text=True
            )
            assert r.returncode == 0, r.stderr[-3000:]
            assert path.read_bytes() == before, rel
        finally:
            path.write_bytes(before)
            os.utime(path, ns=(st.st_atime_ns, st.st_mtime_ns))
    r = subprocess.run(
        [sys.executable, "workflow/scripts/_standalone.py", "results/larva/nothing.nc"],
        cwd=project,
        capture_output=True,
        text=True,
    )
    assert r.returncode != 0 and "results/larva/nothing.nc: no rule with a script makes this file" in r.stderr
    assert planned_rules(project) == set()


# Last in the file: it leaves the eel's chunk files made at another chunking (other tests of the
# default run would see them planned).
def test_chunking_change_reruns_only_the_chunks_and_their_gather(ran, tmp_path):
    """fluid.dumps_per_chunk changes how the dumps are split into jobs, not a number: the chunks
    and their gathers (nominal and the uncertainty's offsets, which the figures depend on through
    the uncertainty stage) re-run, the gathered files byte-identical, nothing after them (the
    gathers are checkpoints). A real run: only after a gather has run can Snakemake compare its
    file's checksum, so a dry run still lists the jobs downstream."""
    project, _ = ran
    # the figures (after every stage of the trial, uncertainty and actuation included) and a validation
    eel = ["results/eel3d/maps.png", "results/validation/ibamr_eel3d_internal.json"]
    gathered = project / "results/eel3d/fluid_forces.nc"
    before = gathered.read_bytes()
    after = {f: f.stat().st_mtime for f in [project / p for p in eel] + [project / "results/eel3d/internal_forces.nc"]}
    chunks = tmp_path / "chunks.yaml"
    chunks.write_text("fluid:\n  dumps_per_chunk: 7\n")
    r = smk(project, "--cores", "2", *eel, "--configfile", str(chunks))  # targets first: --configfile takes the rest
    assert _executed_rules(r) == {"fluid_forces_chunk", "fluid_forces", "fluid_forces_offset"}, r.stdout[-2000:]
    assert gathered.read_bytes() == before
    assert {f: f.stat().st_mtime for f in after} == after
    assert planned_rules(project, *eel, "--configfile", str(chunks)) == set()
