"""IBAMR's own eel3d run: the kinematics tool against the files IBAMR wrote, the fluid inside the
body, IBAMR's body momentum, and the data-precision rules the real files need."""

from pathlib import Path

import numpy as np
import pytest
from conftest import eel_run

from fishbeam.adapters.eel3d import EelRun, eel_inputs, read_vertex, structure_volume, table_names
from fishbeam.fluid.ibamr.extraction import IBAMRCase, SurfaceParameters, finest_cell
from fishbeam.units import CFDUnits
from fishbeam.fluid.ibamr.reader import list_dumps
from fishbeam.io import InputError
from fishbeam.body.kinematics import KinematicsInterpolator, time_precision
from fishbeam.validation.eel3d import interior_velocity_check

RUN = Path(__file__).parents[2] / "data" / "ibamr-eel3d"


@pytest.fixture(scope="module")
def eel():
    return eel_run()


def test_initial_points_are_ibamrs_vertex_file(eel):
    """The Lagrangian points rebuilt from the eel definition are the 2333 points IBAMR's generator
    wrote, to the file's 6 significant digits."""
    _, _, info = eel
    assert info["vertex_misfit"] < 6e-6
    assert len(read_vertex(RUN / "eel3d.vertex")) == 2333


def test_structure_volume_and_mass_distribution(eel):
    _, morph, _ = eel
    assert structure_volume(RUN / "console.log") == pytest.approx(0.00339508)
    # the section areas of IBAMR's points integrate to its structure volume
    assert np.trapezoid(morph.area.values, morph.s.values) == pytest.approx(0.00339508, rel=1e-12)
    assert morph.attrs["lagrangian_points"] == 2333


def test_centre_of_mass_follows_ibamrs_table(eel):
    """The integrated translational velocity reproduces IBAMR's COM table within its precision."""
    _, _, info = eel
    assert info["com_table_misfit"] < 2e-5


def test_body_momentum_equals_ibamrs(eel):
    """Momentum of the rebuilt body (kinematics x IBAMR's point masses) = IBAMR's structure volume
    x its rigid translational velocity, at every step."""
    kin, morph, _ = eel
    ki = KinematicsInterpolator(kin)
    trans = np.loadtxt(table_names(RUN)["trans"])
    rhoA = (morph.density * morph.area).values
    s = kin.s.values
    for row in trans[9::20]:
        P = np.trapezoid(rhoA[:, None] * ki.velocity(row[0]), s, axis=0)
        np.testing.assert_allclose(
            P[:2], 0.00339508 * row[1:3], rtol=0, atol=2e-3 * np.abs(0.00339508 * trans[:, 2]).max()
        )


def test_fluid_inside_the_body_moves_with_the_kinematics(eel):
    """IBAMR's velocity sampled on the rebuilt centreline matches the kinematics (a 3-cell shift,
    the control, fits far worse)."""
    kin, _, _ = eel
    rows = interior_velocity_check(list_dumps(RUN / "viz_eel3d"), kin)
    assert len(rows) == 5
    for r in rows:
        assert r["on_body"]["correlation"] > 0.995 and 0.95 < r["on_body"]["slope"] < 1.05
        assert r["shifted"]["rms_misfit"] > 5 * r["on_body"]["rms_misfit"]


def test_times_within_the_precision_of_the_data_are_accepted():
    """IBAMR's tables carry 6 significant digits: a dump at 0.19977144 lies at the end of
    kinematics ending at 0.199771 (clipped, not extrapolated); one further out is refused."""
    assert time_precision(np.array([0.0, 0.1, 0.199771])) == pytest.approx(5e-7)
    import xarray as xr

    t = np.array([0.0, 0.1, 0.15, 0.199771])
    s = np.linspace(0, 1, 5)
    kin = xr.Dataset(
        {"centreline": (("time", "s", "component"), np.zeros((4, 5, 3)))},
        coords={"time": t, "s": s, "component": ["x", "y", "z"]},
    )
    ki = KinematicsInterpolator(kin)
    assert ki.check(0.19977144, "dump") == pytest.approx(0.199771)
    with pytest.raises(InputError, match="outside the kinematics"):
        ki.check(0.1998, "dump")


def test_offset_cells_use_the_largest_spacing():
    """The finest level here has dx = dy = 2 dz: one cell is dx, not dz."""
    dumps = list_dumps(RUN / "viz_eel3d")
    cell = finest_cell(dumps, CFDUnits(nondimensional=True))
    assert cell == pytest.approx(0.015625)
    assert SurfaceParameters(1.0, "cells").offset_m(cell) == pytest.approx(0.015625)


def test_bad_eel_files_are_refused(tmp_path):
    bad = tmp_path / "com"
    bad.write_text("0.001 1 2\n")
    n = table_names(RUN)
    with pytest.raises(InputError, match="expected 4 columns"):
        EelRun.from_files(RUN / "input3d_small", RUN / "eel3d.vertex", bad, n["rot"], n["trans"], [0.015625] * 3)
    with pytest.raises(InputError, match="not found"):
        EelRun.from_files(RUN / "eel3d.vertex", RUN / "eel3d.vertex", n["com"], n["rot"], n["trans"], [0.015625] * 3)


def test_eel3d_inputs_command_writes_files_the_stages_accept(tmp_path):
    from fishbeam.cli import main
    from fishbeam.body.kinematics import open_kinematics
    from fishbeam.body.morphology import open_morphology

    assert main(["eel3d-inputs", str(RUN), str(tmp_path)]) == 0
    kin, morph = open_kinematics(tmp_path / "kinematics.nc"), open_morphology(tmp_path / "morphology.nc")
    assert kin.sizes["time"] == 201 and "section_axis" in kin and morph.attrs["lagrangian_points"] == 2333
    assert main(["eel3d-inputs", str(tmp_path), str(tmp_path / "out")]) == 2  # not a run folder


def test_inspect_dump_reports_a_truncated_processor_file(tmp_path, capsys):
    import shutil

    from fishbeam.cli import main

    dump = tmp_path / "visit_dump.00040"
    shutil.copytree(RUN / "viz_eel3d" / "visit_dump.00040", dump)
    f = dump / "processor_cluster.00001.samrai"
    f.write_bytes(f.read_bytes()[:1000])
    assert main(["inspect-dump", str(dump)]) == 2
    assert "processor_cluster.00001.samrai" in capsys.readouterr().err


def test_eel3d_inputs_command_names_what_is_wrong(tmp_path, capsys):
    """A rotation table cut short, a missing input file, a run folder that does not exist and a
    console log without the structure volume: each a message naming the file, exit 2."""
    import shutil

    from fishbeam.cli import main

    run = tmp_path / "run"
    shutil.copytree(RUN, run, ignore=shutil.ignore_patterns("viz_eel3d"))
    (run / "viz_eel3d").mkdir()
    shutil.copytree(RUN / "viz_eel3d" / "visit_dump.00040", run / "viz_eel3d" / "visit_dump.00040")
    out = tmp_path / "out"
    rot = table_names(run)["rot"]
    lines = rot.read_text().splitlines(keepends=True)
    rot.write_text("".join(lines[: len(lines) // 2]))
    assert main(["eel3d-inputs", str(run), str(out)]) == 2
    assert f"{rot} has {len(lines) // 2} rows" in capsys.readouterr().err
    shutil.copy(table_names(RUN)["rot"], rot)
    assert main(["eel3d-inputs", str(run), str(out), "--input", "no_such_input"]) == 2
    assert "no_such_input: the run's input file does not exist" in capsys.readouterr().err
    assert main(["eel3d-inputs", str(tmp_path / "nowhere"), str(out)]) == 2
    assert "nowhere: the run folder does not exist" in capsys.readouterr().err
    (run / "console.log").write_text("")
    assert main(["eel3d-inputs", str(run), str(out)]) == 2
    assert "console.log: no 'VOLUME OF THE STRUCTURE = ...' line" in capsys.readouterr().err
    assert not out.exists()


def test_a_body_the_grid_cannot_resolve_is_refused(eel):
    """The eel's dumps read with a wrong length unit (1 CFD unit = 1 km: the body is 0.064
    finest cells long) are refused before any dump is read, with the numbers."""
    from fishbeam.body.frames import head_frame
    from fishbeam.stages.ibamr import fluid_chunk

    kin, morph, _ = eel
    frame = head_frame(kin, morph)
    case = IBAMRCase(1.0, 1e-3, units=CFDUnits(1e3, 1.0, 1e9), surface=SurfaceParameters(), control=_cv(False))
    with pytest.raises(InputError, match=r"the CFD grid cannot have resolved this body.*cfd_length_unit"):
        fluid_chunk(RUN / "viz_eel3d", 0, None, kin, frame, morph, case=case)


def test_an_offset_whose_surface_overlaps_in_the_bend_is_refused_and_a_large_one_warned(eel):
    """50 cells (0.78 body lengths) folds the offset surface on the inside of the bend: refused;
    4.5 cells, past the studied 2-4 cells, runs with a warning; 3 cells runs silently."""
    import warnings

    from fishbeam.fluid.ibamr.extraction import GridChecks, bend_overlap, ibamr_chunk
    from fishbeam.body.frames import head_frame

    kin, morph, _ = eel
    frame = head_frame(kin, morph)
    dump = list_dumps(RUN / "viz_eel3d")[-1:]  # t = 0.2, the most bent
    units = CFDUnits(nondimensional=True)

    def run(cells, checks=GridChecks()):
        return ibamr_chunk(
            dump,
            kin,
            frame,
            morph,
            IBAMRCase(
                units=units,
                fluid_density=1.0,
                viscosity=1e-3,
                surface=SurfaceParameters(cells, "cells"),
                control=_cv(False),
                checks=checks,
            ),
        )

    with pytest.raises(InputError, match=r"offset surface of neighbouring sections overlaps \(curvature"):
        run(50.0)
    with pytest.warns(UserWarning, match="beyond the 4 cells the offset studies cover"):
        run(4.5)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        run(3.0)
    # the overlap measure on a circle of radius R: kappa = 1/R exactly
    s = np.linspace(0.0, 1.0, 201)
    R = 0.5
    circle = np.stack([R * np.sin(s / R), R * (1 - np.cos(s / R)), 0 * s], 1)
    assert bend_overlap(circle, s, np.full(s.size, 0.2), 0.3) == pytest.approx((0.1 + 0.3) / R, rel=1e-3)


def test_a_surface_outside_the_finest_level_is_refused():
    from fishbeam.fluid.ibamr.extraction import GridChecks

    checks = GridChecks()
    checks.levels(np.full(100, 2), 2, "dump")  # every face on the finest level: accepted
    level = np.full(100, 2)
    level[:7] = 1
    with pytest.raises(InputError, match=r"dump: 7 % of the offset surface's faces lie outside the finest level"):
        checks.levels(level, 2, "dump")
    GridChecks(finest_level_fraction=0.9).levels(level, 2, "dump")  # allowed by the config


def _cv(enabled):
    from fishbeam.fluid.ibamr.extraction import ControlVolume

    return ControlVolume(enabled)


def _eel_case(control=True):
    from fishbeam.fluid.ibamr.extraction import ControlVolume

    return IBAMRCase(
        1.0, 0.000139953646, CFDUnits(nondimensional=True), control=ControlVolume(control, body_volume=0.00339508)
    )


def test_kinematics_out_of_step_with_the_dumps_are_refused(eel):
    """IBAMR's own fluid inside the eel moves with the body best at the kinematics' own times
    (within 0.3 % of the tail motion's time scale, measured here); the same kinematics labelled
    0.03 later (3.8 % of it) are refused, naming the offset (issue 34: 1 ms out of step put M off
    by 9.5 % of its peak, silently)."""
    from fishbeam.fluid.ibamr.extraction import extract_fluid_forces

    kin, morph, _ = eel
    dumps = list_dumps(RUN / "viz_eel3d")[1:-1]  # t = 0.04 .. 0.16: inside the shifted kinematics too
    ff = extract_fluid_forces(dumps, kin, morph, _eel_case())
    offset = float(ff.attrs["kinematics_time_offset"].split(" s")[0])
    assert abs(offset) < 0.005 * ff.attrs["time_offset_reference"]
    late = kin.assign_coords(time=("time", kin.time.values + 0.03, kin.time.attrs))
    with pytest.raises(InputError, match=r"out of step: .* shifted by 0.02\d* s .*checks.max_time_offset_fraction"):
        extract_fluid_forces(dumps, late, morph, _eel_case())
    # a flow whose interior does not follow the body cannot tell: said, not guessed
    from fishbeam.fluid.ibamr.gather import time_offset

    still = ff.copy()
    still["interior_velocity_misfit_shifted"] = ff.interior_velocity_misfit_shifted * 0 + 5.0
    assert time_offset(still)[0] is None and "does not follow it" in time_offset(still)[1]


def test_a_run_whose_time_step_varies_goes_through_every_stage(tmp_path, eel):
    """IBAMR's time step limited by its CFL number: the same run's tables with steps that vary
    smoothly by 3 % (below dt_max) give kinematics that every stage takes, with the derivatives
    second order on the uneven steps (issue 34: the project's own time-step check refused them)."""
    import shutil

    from fishbeam.fluid.reduced_order import reduced_fluid_forces
    from fishbeam.stages.frames import fictitious
    from fishbeam.stages.inverse import internal_forces
    from fishbeam.stages.power import power
    from fishbeam.stages.trial import TrialChecks, open_trial
    from fishbeam.io import save_dataset

    run = tmp_path / "run"
    shutil.copytree(RUN, run, ignore=shutil.ignore_patterns("viz_eel3d"))
    (run / "viz_eel3d").symlink_to(RUN / "viz_eel3d")
    names = table_names(run)
    t = np.loadtxt(names["rot"])[:, 0]
    dt = np.diff(np.concatenate([[0.0], t]))
    warped = np.cumsum(dt * (1 - 0.03 * np.sin(np.linspace(0, 3, t.size)) ** 2))
    for key in ("com", "rot", "trans"):
        table = np.loadtxt(names[key])
        idx = np.searchsorted(t, table[:, 0] - 1e-9)
        table[:, 0] = warped[np.clip(idx, 0, t.size - 1)]
        np.savetxt(names[key], table, fmt="%.9g", delimiter="\t")
    kin, morph, _ = eel_inputs(
        run / "input3d_small", run / "eel3d.vertex", names["com"], names["rot"], names["trans"],
        run / "viz_eel3d" / "visit_dump.00040", console_log=run / "console.log",
    )  # fmt: skip
    steps = np.diff(kin.time.values)
    assert steps.max() / steps.min() > 1.02
    save_dataset(kin, tmp_path / "kinematics.nc", "test")
    save_dataset(morph, tmp_path / "morphology.nc", "test")
    kin, morph = open_trial(tmp_path / "kinematics.nc", tmp_path / "morphology.nc", TrialChecks(), nondimensional=True)
    assert kin.attrs["time_steps"].startswith("uneven, varying smoothly")
    frame = fictitious(kin, morph)
    fluid = reduced_fluid_forces(kin, frame, morph, "rft", fluid_density=1.0, viscosity=1.4e-4)
    out = internal_forces(frame, fluid, morph)
    pw = power(kin, morph, fluid)
    assert np.isfinite(out.bending_moment.values).all() and np.isfinite(pw.fluid_power.values).all()


def test_nan_in_a_dump_is_named_as_such(tmp_path, eel):
    """NaN in the velocity where the surface samples was reported as faces outside the finest
    level (the sampler passes over missing data): now the file, the dataset and the variable."""
    import shutil

    import h5py

    from fishbeam.fluid.ibamr.extraction import extract_fluid_forces

    kin, morph, _ = eel
    dump = tmp_path / "visit_dump.00080"
    shutil.copytree(RUN / "viz_eel3d" / "visit_dump.00080", dump)
    for f in dump.glob("processor_cluster.*.samrai"):
        with h5py.File(f, "r+") as h:

            def poison(name, obj):
                if isinstance(obj, h5py.Dataset) and name.endswith("U.00") and "level.00002" in name:
                    data = obj[()]
                    data[data.size // 2] = np.nan
                    obj[...] = data

            h.visititems(poison)
    with pytest.raises(InputError, match=r"dataset '.*U.00' \(variable 'U'\) holds 1 NaN/inf value"):
        extract_fluid_forces([dump], kin, morph, _eel_case(False))


def test_every_offset_in_one_pass_equals_one_pass_per_offset(eel):
    """IBAMR's own dumps at the three offsets of the default run (2, 3, 4 finest cells) in one pass
    over each dump (``ibamr_chunks``, each patch read once) give what one pass per offset gives,
    every variable bit for bit, with the control volume on; only the pass's own counts of what it
    read differ (the union of the three surfaces' patches)."""
    from dataclasses import replace

    from fishbeam.body.frames import head_frame
    from fishbeam.fluid.ibamr.extraction import ibamr_chunk, ibamr_chunks

    kin, morph, _ = eel
    dumps = list_dumps(RUN / "viz_eel3d")[1:3]
    frame = head_frame(kin, morph)
    case = _eel_case()
    together = ibamr_chunks(dumps, kin, frame, morph, case, offsets=[2.0, 3.0, 4.0])
    read = {"patches_read", "bytes_read"}
    for o, one in together.items():
        alone = ibamr_chunk(dumps, kin, frame, morph, replace(case, surface=replace(case.surface, offset=o)))
        assert set(one.variables) == set(alone.variables) and one.attrs == alone.attrs
        for v in set(alone.variables) - read:
            np.testing.assert_array_equal(one[v].values, alone[v].values, err_msg=f"offset {o}: {v}")
        assert np.all(one.patches_read.values >= alone.patches_read.values)
    assert together[2.0].surface_offset < together[3.0].surface_offset < together[4.0].surface_offset
