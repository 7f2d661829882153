"""Reading IBAMR dumps, AMR sampling and fluid-force extraction against exact answers."""

import shutil
import warnings
from pathlib import Path

import numpy as np
import pytest
import xarray as xr

from fishbeam.fluid.ibamr.sampler import Sampler
from fishbeam.fluid.ibamr.extraction import ControlVolume, IBAMRCase, SurfaceParameters, extract_fluid_forces
from fishbeam.units import CFDUnits
from fishbeam.fluid.ibamr.reader import VisItDump, list_dumps
from fishbeam.io import InputError
from fishbeam.body.morphology import make_morphology
from fishbeam.validation.reference import flows
from fishbeam.validation.reference.dumps import uniform_hierarchy, write_visit_dump
from fishbeam.validation.offsets import steady_case
from fishbeam.validation.reference.stokeslet_body import StokesletBody

REAL = Path(__file__).parents[2] / "data" / "ibamr-eel3d" / "viz_eel3d"


FINE = SurfaceParameters(offset=2e-5, offset_unit="m", n_segments=80, rings_per_segment=6, points_per_ring=96)


# -- real IBAMR output ----------------------------------------------------------------------
def test_real_dump_metadata():
    dumps = list_dumps(REAL)
    assert [d.name for d in dumps] == [f"visit_dump.{i:05d}" for i in range(0, 201, 40)]
    d = VisItDump.open(dumps[-1])
    assert d.time == pytest.approx(0.2) and d.iteration == 200 and d.dim == 3 and d.n_levels == 3
    assert [len(d.patches_at(L)) for L in range(3)] == [2, 2, 2]
    np.testing.assert_allclose(d.dx[0], [0.25, 0.25, 0.125])
    np.testing.assert_array_equal(d.ratios[1:], 4)
    np.testing.assert_allclose(d.dx[1:] * d.ratios[1:], d.dx[:-1])
    assert d.variables["U"].depth == 3 and not d.variables["U"].cell_centred
    assert d.variables["Div U"].cell_centred  # a name with a space
    # nesting: every fine patch lies inside the union of the coarser level's patches
    for L in (1, 2):
        for p in d.patches_at(L):
            corners = np.array(np.meshgrid(*zip(p.xlo, p.xup), indexing="ij")).reshape(3, -1).T
            inner = corners + 1e-9 * np.sign(np.mean(corners, 0) - corners)
            for c in inner:
                assert any(np.all((np.array(q.xlo) <= c) & (c <= np.array(q.xup))) for q in d.patches_at(L - 1))
    # patch boxes are consistent with the physical extents: xlo = XLO + dx * lower
    for p in d.patches:
        np.testing.assert_allclose(p.xlo, d.xlo + d.dx[p.level] * np.array(p.lower))


def test_real_dump_samples_equal_stored_values_and_extents():
    d = VisItDump.open(REAL / "visit_dump.00200")
    sp = Sampler(d, "P")
    for L in range(3):
        for p in d.patches_at(L):
            data = d.read(p, "P")[..., 0]
            lo, hi = d.extents["P"]
            assert lo - 1e-7 <= data.min() and data.max() <= hi + 1e-7
            rng = np.random.default_rng(L)
            idx = np.stack([rng.integers(1, n - 1, 30) for n in data.shape], -1)
            pts = d.xlo + (np.array(p.lower) + idx) * d.dx[L]
            vals, _, lev = sp.sample(pts)
            # points sampled on this level reproduce the stored node values exactly
            on = lev == L
            np.testing.assert_allclose(vals[on, 0], data[tuple(idx[on].T)], rtol=1e-6, atol=1e-7)


def test_real_dump_step0_is_zero_and_far_field_is_quiet():
    d0 = VisItDump.open(REAL / "visit_dump.00000")
    v, g, _ = Sampler(d0, "U").sample(np.array([[6.0, 0.0, 0.0], [0.0, -2.0, 0.2]]), gradient=True)
    assert np.all(v == 0) and np.all(g == 0)
    d = VisItDump.open(REAL / "visit_dump.00200")
    near = np.random.default_rng(1).uniform([5.4, -0.2, -0.15], [6.6, 0.3, 0.15], (2000, 3))
    far = np.random.default_rng(2).uniform([-0.4, -2.4, -0.4], [3.0, -1.5, 0.4], (2000, 3))
    su = Sampler(d, "U")
    un = np.linalg.norm(su.sample(near)[0], axis=1).max()
    uf, gf, lf = su.sample(far, gradient=True)
    assert np.all(lf == 0)
    assert np.linalg.norm(uf, axis=1).max() < 0.05 * un
    # smooth: the gradient-based first-order prediction between two nearby far points is good
    a = far[:200]
    b = a + 0.05
    ua = su.sample(a, True)
    ub = su.sample(b)[0]
    pred = ua[0] + np.einsum("pvd,d->pv", ua[1], np.full(3, 0.05))
    assert np.abs(pred - ub).max() < 0.2 * np.abs(ub - ua[0]).max() + 1e-9


def test_lazy_reading_touches_only_needed_patches():
    d = VisItDump.open(REAL / "visit_dump.00200")
    pts = np.random.default_rng(3).uniform([5.4, -0.2, -0.15], [5.9, 0.3, 0.15], (500, 3))
    Sampler(d, "U").sample(pts, gradient=True)
    read = {d.patches[i].level for i in d.patches_read}
    assert read == {2} and len(d.patches_read) == 1  # the x < 6 fine patch only
    assert d.bytes_read == 3 * 4 * np.prod(d.data_shape(d.patches_at(2)[0], "U"))


def test_real_dump_bad_input(tmp_path):
    with pytest.raises(InputError, match="summary.samrai: missing"):
        VisItDump.open(tmp_path)
    broken = tmp_path / "visit_dump.00200"
    shutil.copytree(REAL / "visit_dump.00200", broken)
    f = broken / "processor_cluster.00001.samrai"
    f.chmod(0o644)
    f.write_bytes(f.read_bytes()[:5000])  # truncated
    d = VisItDump.open(broken)
    with pytest.raises(InputError, match="processor_cluster.00001.samrai"):
        Sampler(d, "P").sample(np.array([[6.5, 0.0, 0.0]]))
    with pytest.raises(InputError, match="variable 'Q' is not in the dump"):
        Sampler(d, "Q")
    with pytest.raises(InputError, match="outside every patch"):
        Sampler(VisItDump.open(REAL / "visit_dump.00200"), "P").sample(np.array([[100.0, 0.0, 0.0]]))


# -- exact flow fields ----------------------------------------------------------------------
def _sphere_case(tmp_path, flow, ncell_coarse=(10, 6, 6)):
    a = 1e-3
    s = np.linspace(0, 2 * a, 201)
    w = 2 * np.sqrt(np.clip(a * a - (s - a) ** 2, 0, None))
    morph = make_morphology(s, w, w, 1000.0)
    cl = np.stack([s, 0 * s, 0 * s], -1)
    # a straight body has no deformation plane of its own: the head frame is given
    kin = xr.Dataset(
        {
            "centreline": (("time", "s", "component"), np.stack([cl, cl])),
            "head_orientation": (("time", "component", "axis"), np.stack([np.eye(3)] * 2)),
        },
        coords={"time": [0.0, 1.0], "s": s, "component": ["x", "y", "z"], "axis": ["x", "y", "z"]},
    )
    xlo, levels = uniform_hierarchy(
        [-4 * a, -3 * a, -3 * a],
        [6 * a, 3 * a, 3 * a],
        ncell_coarse,
        [((-1.5 * a,) * 3, (3.5 * a, 1.5 * a, 1.5 * a)), ((-0.5 * a, -1.2 * a, -1.2 * a), (2.5 * a, 1.2 * a, 1.2 * a))],
    )
    folder = write_visit_dump(
        tmp_path / "visit_dump.00001",
        0.5,
        1,
        xlo,
        levels,
        {"P": (lambda x: flow(x)[0][:, None], False), "U": (lambda x: flow(x)[1], False)},
    )
    return a, kin, morph, folder


def test_uniform_pressure_gives_zero_force(tmp_path):
    a, kin, morph, folder = _sphere_case(tmp_path, lambda x: flows.uniform(x, 1e3))
    ff = extract_fluid_forces(
        [folder],
        kin,
        morph,
        steady_case(units=CFDUnits(), viscosity=1e-3, surface=SurfaceParameters(offset=1e-4, offset_unit="m")),
    )
    assert np.abs(ff.total_force.values).max() < 1e-12 * 1e3 * 4 * np.pi * a**2


def test_hydrostatic_pressure_gives_buoyancy_of_mesh_volume(tmp_path):
    from fishbeam.fluid.ibamr.surface import body_surface

    a, kin, morph, folder = _sphere_case(tmp_path, lambda x: flows.hydrostatic(x, 1000.0, 9.81))
    sp = SurfaceParameters(offset=1e-4, offset_unit="m")
    ff = extract_fluid_forces([folder], kin, morph, steady_case(units=CFDUnits(), viscosity=1e-3, surface=sp))
    surf = body_surface(
        kin.centreline.values[0],
        kin.s.values,
        morph.width.values,
        morph.height.values,
        [0, 0, 1],
        sp.n_segments,
        rings_per_segment=sp.rings_per_segment,
        points_per_ring=sp.points_per_ring,
        offset=sp.offset,
    )
    assert surf.mesh.is_watertight
    F = ff.total_force.values[0]
    assert F[2] == pytest.approx(1000.0 * 9.81 * surf.mesh.volume, rel=1e-5)  # float32 dumps
    assert np.abs(F[:2]).max() < 1e-6 * F[2]


def test_stokes_sphere_drag_and_its_split(tmp_path):
    mu, U = 1e-3, np.array([1e-3, 0, 0])
    a = 1e-3

    def flow(x):
        return flows.stokes_sphere(x, np.array([a, 0, 0]), a, U, mu)

    a, kin, morph, folder = _sphere_case(tmp_path, flow)
    drag = -6 * np.pi * mu * a * U[0]

    def at(offset):
        surface = SurfaceParameters(offset, "m", n_segments=20, rings_per_segment=4, points_per_ring=48)
        return extract_fluid_forces([folder], kin, morph, steady_case(units=CFDUnits(), viscosity=mu, surface=surface))

    skin = at(0.0)
    assert skin.total_force.values[0, 0] == pytest.approx(drag, rel=0.01)
    assert skin.pressure_force.values[0, 0] / drag == pytest.approx(1 / 3, abs=0.01)
    assert skin.friction_force.values[0, 0] / drag == pytest.approx(2 / 3, abs=0.01)
    assert at(1e-4).total_force.values[0, 0] == pytest.approx(drag, rel=0.01)  # any enclosing surface


@pytest.fixture(scope="module")
def stokeslet_dumps(tmp_path_factory):
    root = tmp_path_factory.mktemp("stokeslets")
    out = {}
    for ca in (4, 8, 16):
        b = StokesletBody(cells_across=ca)
        out[ca] = (b, b.write_dump(root / f"c{ca}" / "visit_dump.00000"))
    return out


def _err(b, folder, surface=FINE, units=None):
    ff = extract_fluid_forces(
        [folder],
        b.kinematics([-1e-3, 1e-3]),
        b.morphology(),
        steady_case(units=units or CFDUnits(), viscosity=b.viscosity, surface=surface),
    )
    F, ex = ff.total_force.values[0], b.net_force()
    return np.linalg.norm(F - ex) / np.linalg.norm(ex), ff


def test_stokeslet_body_net_force_and_segments(stokeslet_dumps):
    b, folder = stokeslet_dumps[16]
    err, ff = _err(b, folder, SurfaceParameters())  # the workflow's default surface
    assert err < 0.01
    ds = np.diff(np.linspace(0, b.length, ff.sizes["s"] + 1))
    np.testing.assert_allclose(np.diff(ff.s_bounds.values, axis=1)[:, 0], ds, rtol=1e-12)  # the edges stored
    assert ff.s.attrs["bounds"] == "s_bounds"
    np.testing.assert_allclose(
        (ff.force_world.values[0] * ds[:, None]).sum(0),
        ff.total_force.values[0],
        atol=1e-12 * np.abs(ff.total_force.values).max(),
    )
    # the force distribution follows the line density's shape: peak near it, same sign
    fy = ff.force_world.values[0, :, 1]
    g = -b.line_density(ff.s.values)[:, 1]
    assert abs(ff.s.values[np.argmin(fy)] - ff.s.values[np.argmin(g)]) < 0.1 * b.length
    assert np.corrcoef(fy, g)[0, 1] > 0.95


def test_stokeslet_body_converges_with_grid_and_surface(stokeslet_dumps):
    errs = [_err(*stokeslet_dumps[ca])[0] for ca in (4, 8, 16)]
    assert errs[0] > 5 * errs[1] and errs[2] <= errs[1]
    b, folder = stokeslet_dumps[16]
    mesh_errs = [
        _err(b, folder, SurfaceParameters(2e-5, "m", ns, r, p))[0]
        for ns, r, p in ((40, 3, 24), (40, 6, 48), (80, 6, 96))
    ]
    assert mesh_errs[0] > mesh_errs[1] > mesh_errs[2]


def test_cfd_units_are_converted(tmp_path):
    b = StokesletBody(cells_across=8)
    si = b.write_dump(tmp_path / "si" / "visit_dump.00000")
    mm = b.write_dump(tmp_path / "mm" / "visit_dump.00000", units_length=1e-3, units_time=1e-3, units_mass=1e-6)
    e_si, f_si = _err(b, si, SurfaceParameters())
    e_mm, f_mm = _err(b, mm, SurfaceParameters(), CFDUnits(1e-3, 1e-3, 1e-6))
    np.testing.assert_allclose(f_mm.total_force.values, f_si.total_force.values, rtol=1e-5)
    assert e_mm == pytest.approx(e_si, rel=1e-4, abs=1e-9)  # the same error against the exact force
    np.testing.assert_allclose(f_mm.s.values, f_si.s.values, rtol=1e-12)  # s in metres from both


def test_dump_time_outside_kinematics_is_refused(stokeslet_dumps):
    b, folder = stokeslet_dumps[4]
    with pytest.raises(InputError, match="outside the kinematics"):
        extract_fluid_forces(
            [folder], b.kinematics([1.0, 2.0]), b.morphology(), steady_case(units=CFDUnits(), viscosity=b.viscosity)
        )


def test_surface_leaving_the_hierarchy_is_refused(stokeslet_dumps):
    b, folder = stokeslet_dumps[4]
    kin = b.kinematics([-1e-3, 1e-3])
    kin["centreline"] = kin.centreline + xr.DataArray([0.1, 0, 0], dims="component")
    with pytest.raises(InputError, match="outside every patch"):
        extract_fluid_forces([folder], kin, b.morphology(), steady_case(units=CFDUnits(), viscosity=b.viscosity))


@pytest.mark.parametrize("dim, cell", [(2, False), (2, True), (3, True)])
def test_sampling_is_exact_for_linear_fields_in_2d_and_3d_node_and_cell(tmp_path, dim, cell):
    # multilinear interpolation and second-order differences reproduce a linear field exactly,
    # across patch and level boundaries, for node- and cell-centred data
    a = np.array([0.3, -0.7, 0.2][:dim])

    def field(x):
        return (1.0 + x @ a)[:, None] * np.array([[1.0, -2.0]])

    lo, hi = np.zeros(dim), np.ones(dim)
    xlo, levels = uniform_hierarchy(lo, hi, [8] * dim, [(np.full(dim, 0.3), np.full(dim, 0.7))], ratio=2, split=3)
    folder = write_visit_dump(tmp_path / "visit_dump.00000", 0.0, 0, xlo, levels, {"V": (field, cell)})
    d = VisItDump.open(folder)
    assert d.dim == dim and d.variables["V"].cell_centred == cell and d.variables["V"].depth == 2
    pts = np.random.default_rng(0).uniform(0.1, 0.9, (400, dim))
    v, g, lev = Sampler(d, "V").sample(pts, gradient=True)
    np.testing.assert_allclose(v, field(pts), rtol=1e-6, atol=1e-6)
    np.testing.assert_allclose(g[:, 0], np.broadcast_to(a, (400, dim)), atol=1e-5)
    np.testing.assert_allclose(g[:, 1], np.broadcast_to(-2 * a, (400, dim)), atol=1e-5)
    assert set(lev) == {0, 1}


def test_inspect_dump_command(capsys):
    from fishbeam.cli import main

    assert main(["inspect-dump", str(REAL / "visit_dump.00200")]) == 0
    out = capsys.readouterr().out
    assert "iteration 200" in out and "Div U" in out and "0.015625" in out
    assert main(["inspect-dump", str(REAL), "--json"]) == 0
    info = __import__("json").loads(capsys.readouterr().out)
    assert [i["iteration"] for i in info] == list(range(0, 201, 40))
    lv = info[-1]["levels"]
    assert [L["patches"] for L in lv] == [2, 2, 2] and lv[2]["ratio_to_coarser"] == [4, 4, 4]
    assert main(["inspect-dump", "/nonexistent/folder"]) == 2


def test_offset_below_one_and_a_half_cells_warns(stokeslet_dumps):
    b, folder = stokeslet_dumps[16]  # finest cell 28 um
    with pytest.warns(UserWarning, match="finest cells"):
        ff = extract_fluid_forces(
            [folder],
            b.kinematics([-1e-3, 1e-3]),
            b.morphology(),
            steady_case(
                units=CFDUnits(), viscosity=b.viscosity, surface=SurfaceParameters(offset=2e-5, offset_unit="m")
            ),
        )
    assert ff.attrs["surface_offset_in_finest_cells"] == pytest.approx(2e-5 / (b.max_width / 16))


def test_interior_velocity_is_reported_and_a_stokeslet_interior_is_refused_with_the_control_volume(tmp_path):
    """The bundled larva's flow (regularised Stokeslets) does not move with the body inside it:
    every dump reports a misfit far above the immersed-boundary eel's (0.04-0.08 measured), and
    with the control volume switched on the gather refuses it, naming the override (issue 34:
    it warned, and M came out 32 times too large)."""
    from fishbeam.fluid.ibamr.gather import MAX_INTERIOR_MISFIT, gather_ibamr
    from fishbeam.fluid.ibamr.extraction import ibamr_chunk
    from fishbeam.body.frames import orientation_dataset
    from fishbeam.fluid.ibamr.reader import list_dumps
    from fishbeam.validation.reference.larva import LarvaTrial

    larva = LarvaTrial(cycles=0.15, cells_across=4.0, n_stokeslets=40)
    larva.write_dumps(tmp_path / "viz")
    dumps = list_dumps(tmp_path / "viz")
    kin = larva.kinematics()
    units = CFDUnits(larva.cfd_length_unit, larva.cfd_time_unit, larva.cfd_mass_unit)
    args = (dumps, kin, orientation_dataset(kin), larva.morphology())
    fluid = {"units": units, "fluid_density": 1000.0, "viscosity": larva.viscosity}
    surface = SurfaceParameters(2.0, "cells", 20, 4, 24)
    off = ibamr_chunk(*args, IBAMRCase(**fluid, surface=surface, control=ControlVolume(False)))
    assert off.sizes["time"] >= 3 and np.all(off.interior_velocity_misfit.values > 2 * MAX_INTERIOR_MISFIT)
    with warnings.catch_warnings():  # the correction off: nothing to warn about
        warnings.simplefilter("error", UserWarning)
        gather_ibamr([off])
    on = ibamr_chunk(*args, IBAMRCase(**fluid, surface=surface, control=ControlVolume(True, 0.5)))
    with pytest.raises(InputError, match="does not move with it.*control_volume column to false"):
        gather_ibamr([on])
    worst = float(on.interior_velocity_misfit.max())
    assert gather_ibamr([on], 1.01 * worst).sizes["time"] == on.sizes["time"]  # accepted when raised past it


@pytest.mark.parametrize(
    "density, viscosity, name", [(0.0, 1e-3, "fluid_density"), (1000.0, float("nan"), "viscosity")]
)
def test_a_case_with_a_fluid_that_cannot_be_is_refused(density, viscosity, name):
    with pytest.raises(InputError, match=f"{name} must be a positive number"):
        IBAMRCase(density, viscosity)


def test_a_sampler_used_again_gives_what_a_fresh_one_gives(tmp_path):
    """A sampler keeps the bricks it filled for earlier points; points sampled after others must
    get what a fresh sampler gives them. (A stencil window spanning bricks along several axes was
    skipped when its two extreme bricks had been looked at but a mixed corner brick had not, and
    its point fell to a coarser level: found when one pass sampled the bundled larva's surfaces
    at 3 and then 4 finest cells, and 0.04 % of the 4-cell faces left the finest level.)"""
    from fishbeam.body.frames import orientation_dataset
    from fishbeam.fluid.ibamr.extraction import finest_cell, ibamr_chunk, ibamr_chunks
    from fishbeam.validation.reference.larva import LarvaTrial

    larva = LarvaTrial(cycles=0.15, n_stokeslets=40)
    larva.write_dumps(tmp_path / "viz")
    dumps = list_dumps(tmp_path / "viz")
    kin, morph = larva.kinematics(), larva.morphology()
    units = CFDUnits(larva.cfd_length_unit, larva.cfd_time_unit, larva.cfd_mass_unit)
    case = IBAMRCase(1000.0, larva.viscosity, units=units, control=ControlVolume(False))
    args = (dumps, kin, orientation_dataset(kin), morph)
    finest = finest_cell(dumps, units)
    after = ibamr_chunks(*args, case, offsets=[3.0, 4.0], finest=finest)[4.0]
    alone = ibamr_chunk(*args, IBAMRCase(1000.0, larva.viscosity, units=units, control=ControlVolume(False),
                                        surface=SurfaceParameters(4.0)), finest=finest)  # fmt: skip
    for v in set(alone.variables) - {"patches_read", "bytes_read"}:
        np.testing.assert_array_equal(after[v].values, alone[v].values, err_msg=v)
