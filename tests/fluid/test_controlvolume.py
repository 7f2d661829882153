"""The moving control volume: every term against a closed form, the accelerating sphere exactly,
and chunk independence."""

import numpy as np
import pytest
import xarray as xr

from fishbeam.fluid.ibamr import controlvolume as cv
from fishbeam.fluid.dataset import segment_edges, segment_lengths
from fishbeam.fluid.ibamr.gather import gather_ibamr
from fishbeam.fluid.ibamr.extraction import ControlVolume, IBAMRCase, SurfaceParameters, ibamr_chunk
from fishbeam.units import CFDUnits
from fishbeam.fluid.ibamr.reader import list_dumps
from fishbeam.io import InputError, save_dataset
from fishbeam.body.morphology import larva_morphology, make_morphology
from fishbeam.validation.reference.accelerated_spindle import AcceleratedSpindle
from fishbeam.validation.reference.accelerating_sphere import AcceleratingSphere
from fishbeam.fluid.ibamr.surface import body_surface

Z = np.array([0.0, 0.0, 1.0])


def _larva_surface(offset, amplitude=2e-4):
    m = larva_morphology()
    s = m.s.values
    cl = np.stack([s, amplitude * np.sin(2 * np.pi * s / s[-1]), 0 * s], 1)
    return (
        body_surface(
            cl, s, m.width.values, m.height.values, Z, 40, rings_per_segment=6, points_per_ring=48, offset=offset
        ),
        cl,
        s,
        m,
    )


@pytest.mark.parametrize("offset", [0.0, 2e-5, 1e-4])
def test_enclosed_quadrature_is_the_mesh_volume(offset):
    """Volume and first moments of the quadrature equal trimesh's polyhedral integrals."""
    surf, *_ = _larva_surface(offset)
    q = cv.enclosed_quadrature(surf, 2, 4, 2)
    vol = q["weights"].sum()
    assert vol == pytest.approx(surf.mesh.volume, rel=1e-9)
    centroid = (q["points"] * q["weights"][:, None]).sum(0) / vol
    np.testing.assert_allclose(centroid[:2], surf.mesh.center_mass[:2], rtol=0, atol=1e-9 * 3.8e-3)
    assert q["min_jacobian_ratio"] > -1e-9


def test_offset_surface_is_at_the_offset_from_a_sphere():
    """Rolled end caps: the offset surface of a sphere is the sphere of radius a + d."""
    a, d = 1.0, 0.2
    s = np.linspace(0, 2 * a, 201)
    w = 2 * np.sqrt(np.maximum(s * (2 * a - s), 0))
    surf = body_surface(
        np.stack([s - a, 0 * s, 0 * s], 1), s, w, w, Z, 20, rings_per_segment=6, points_per_ring=48, offset=d
    )
    r = np.linalg.norm(surf.mesh.vertices, axis=1)
    assert r.min() > (a + d) * (1 - 1e-3) and r.max() < (a + d) * (1 + 1e-9)
    assert surf.mesh.is_watertight


@pytest.mark.parametrize("offset, axis", [(0.03, None), (0.047, (0.2, 1.0, 0.0))])
def test_offset_surface_stays_at_the_offset_around_a_tail_edge_and_a_snout(offset, axis):
    """IBAMR's eel: a snout whose section vanishes and a tail that tapers to a vertical edge, where
    sections are thin ellipses. Every vertex and every face centre of the offset surface lies at the
    offset from the skin (distances to a dense sampling of a fine skin mesh); with vertex normals of
    the skin mesh and rings uniform in the ellipse angle, chords across the thin sections' rims came
    to 0.68 of the offset."""
    from scipy.spatial import cKDTree

    from fishbeam.adapters.eel3d import half_height, half_width

    s = np.linspace(0, 1, 65)
    w, h = 2 * half_width(s), 2 * half_height(s)
    cl = np.stack([s, 0.08 * s * np.sin(2 * np.pi * s), 0 * s], 1)
    axis = None if axis is None else np.array(axis)
    skin = body_surface(
        cl, s, w, h, Z, 40, rings_per_segment=24, points_per_ring=384, offset=0.0, section_axis=axis
    ).mesh
    tree = cKDTree(np.concatenate([skin.sample(300000), skin.vertices]))
    mesh = body_surface(
        cl, s, w, h, Z, 40, rings_per_segment=6, points_per_ring=48, offset=offset, section_axis=axis
    ).mesh
    at_vertices, _ = tree.query(mesh.vertices)
    at_faces, _ = tree.query(mesh.triangles_center)
    assert mesh.is_watertight
    assert at_vertices.min() > 0.98 * offset and at_vertices.max() < 1.005 * offset
    assert at_faces.min() > 0.94 * offset


def test_enclosed_momentum_of_a_linear_field():
    """int rho (U0 + G x) dV = rho (U0 V + G int x dV), with V and int x from trimesh; the
    transport term of reference points moving at a uniform velocity is that velocity's part
    across the centreline dotted with P x n, per segment (the part along it drops out)."""
    surf, cl, s, _ = _larva_surface(1e-4)
    q = cv.enclosed_quadrature(surf, 2, 4, 2)
    U0, G, rho = np.array([0.1, -0.2, 0.05]), np.array([[1.0, 2.0, 0.0], [0.0, -1.0, 3.0], [0.5, 0.0, 0.0]]), 1000.0
    u = U0 + q["points"] @ G.T
    station = (
        lambda x: np.interp(x, s, cl[:, 0])[:, None] * [1, 0, 0] + np.interp(x, s, cl[:, 1])[:, None] * [0, 1, 0],
        lambda x: np.tile([0.3, -0.2, 0.0], (len(x), 1)),  # along the (x) centreline and across it
        lambda x: np.tile([1.0, 0, 0], (len(x), 1)),
    )
    P, L, T = cv.enclosed_momentum(q, u, rho=rho, stations=station, normal=Z, n_seg=40)
    V, xbar = surf.mesh.volume, surf.mesh.center_mass
    # the quadrature spans bilinear quads, the mesh their two triangles: equal to ~1e-8
    np.testing.assert_allclose(P.sum(0), rho * (U0 * V + G @ xbar * V), rtol=1e-7)
    np.testing.assert_allclose(T, np.cross(P, Z) @ [0.0, -0.2, 0.0], rtol=1e-12, atol=1e-15 * np.abs(P).max())
    assert np.abs(T).max() > 0.1 * 0.2 * np.abs(P).max()  # not zero: the stations move across the centreline


def test_angular_momentum_of_a_rotating_straight_body():
    """u = w z x x on a straight body: L = rho w int y^2 dV (trimesh's inertia tensor), and the
    body's own rho I w for the same rotation."""
    n = 81
    s = np.linspace(0, 1.0, n)
    width, height = np.full(n, 0.2), np.full(n, 0.1)
    cl = np.stack([s, 0 * s, 0 * s], 1)
    surf = body_surface(cl, s, width, height, Z, 10, rings_per_segment=4, points_per_ring=64, offset=0.0)
    q = cv.enclosed_quadrature(surf, 2, 4, 2)
    w, rho = 0.7, 2.0
    x = q["points"]
    u = w * np.stack([-x[:, 1], x[:, 0], 0 * x[:, 0]], 1)
    station = (
        lambda v: np.stack([v, 0 * v, 0 * v], 1),
        lambda v: w * np.stack([0 * v, v, 0 * v], 1),
        lambda v: np.tile([1.0, 0, 0], (len(v), 1)),
    )
    _, L, _ = cv.enclosed_momentum(q, u, rho=rho, stations=station, normal=Z, n_seg=10)
    I = surf.mesh.moment_inertia  # about the centre of mass, unit density
    int_y2 = 0.5 * (I[0, 0] + I[2, 2] - I[1, 1])
    assert L.sum() == pytest.approx(rho * w * int_y2, rel=1e-9)
    morph = make_morphology(s, width, height, rho)
    vel = w * np.stack([0 * s, s, 0 * s], 1)
    P_b, L_b, T_b = cv.body_momentum(
        cl,
        vel,
        s,
        (morph.density * morph.area).values,
        (morph.density * morph.second_moment).values,
        Z,
        edges=surf.segment_edges,
    )
    assert L_b.sum() == pytest.approx(rho * w * np.pi * 0.2**3 * 0.1 / 64, rel=1e-9)
    np.testing.assert_allclose(P_b.sum(0), [0, rho * np.pi * 0.2 * 0.1 / 4 * w * 0.5, 0], rtol=1e-9, atol=1e-15)
    # the section moves perpendicular to the centreline, so v_perp x v = 0
    np.testing.assert_allclose(T_b, 0, atol=1e-15)


def test_momentum_flux_of_a_stretching_flow_through_a_moving_surface():
    """u = (a x, 0, 0): oint rho u ((u - U) . n) dA = rho (2 a^2 int x dV - U_x a V) e_x."""
    surf, *_ = _larva_surface(1e-4)
    a, rho, U = 3.0, 1000.0, np.array([0.2, 0.1, 0.0])
    c = surf.mesh.triangles_center
    u = np.stack([a * c[:, 0], 0 * c[:, 0], 0 * c[:, 0]], 1)
    flux, _ = cv.momentum_flux(surf, u, np.tile(U, (len(c), 1)), rho)
    V, xbar = surf.mesh.volume, surf.mesh.center_mass
    exact = rho * (2 * a**2 * xbar[0] * V - U[0] * a * V)
    # face-centre rule on a linear-in-x integrand: second order in the mesh size
    assert flux.sum(0)[0] == pytest.approx(exact, rel=2e-3)
    np.testing.assert_allclose(flux.sum(0)[1:], 0, atol=1e-12 * abs(exact))


def test_surface_velocity_of_rigid_motions():
    surf, cl, s, m = _larva_surface(5e-5)
    U, w = np.array([0.01, -0.02, 0.003]), 3.0

    def rot(t):
        c, sn = np.cos(w * t), np.sin(w * t)
        return np.array([[c, -sn, 0], [sn, c, 0], [0, 0, 1]])

    def build(t):
        x = cl @ rot(t).T + U * t
        return body_surface(
            x, s, m.width.values, m.height.values, Z, 40, rings_per_segment=6, points_per_ring=48, offset=5e-5
        )

    v = cv.surface_velocity(build, 0.0, 1e-6)
    x = build(0.0).mesh.triangles_center
    np.testing.assert_allclose(v, U + w * np.stack([-x[:, 1], x[:, 0], 0 * x[:, 0]], 1), rtol=0, atol=1e-8)


def test_time_rate_is_second_order_on_uneven_dumps():
    t = np.array([0.0, 0.1, 0.3, 0.35, 0.6])
    r, schemes = cv.time_rate(np.stack([t**2, 1 - 3 * t], 1), t)
    np.testing.assert_allclose(r, np.stack([2 * t, -3 * np.ones_like(t)], 1), atol=1e-12)
    assert schemes == ["forward3", "central3", "central3", "central3", "backward3"]
    errs = []
    for n in (11, 21, 41):
        tt = np.linspace(0, 1, n) ** 1.2
        errs.append(np.abs(cv.time_rate(np.sin(3 * tt), tt)[0] - 3 * np.cos(3 * tt)).max())
    orders = np.log2(np.array(errs[:-1]) / np.array(errs[1:]))
    assert np.all(orders > 1.8)
    r2, s2 = cv.time_rate(np.array([1.0, 3.0]), np.array([0.0, 0.5]))
    np.testing.assert_allclose(r2, 4.0)
    assert s2 == ["forward2", "backward2"]
    with pytest.raises(ValueError, match="at least 2 dumps"):
        cv.time_rate(np.array([1.0]), np.array([0.0]))


def test_segment_integrals_partition_the_body():
    s = np.linspace(0, 2.0, 17)
    f = 1 + s**2
    edges = np.linspace(0, 2.0, 6)
    out = cv.segment_integrals(f, s, edges)
    assert out.sum() == pytest.approx(np.trapezoid(f, s), rel=1e-14)
    lin = cv.segment_integrals(3 * s, s, edges)  # exact for a linear function
    np.testing.assert_allclose(lin, 1.5 * (edges[1:] ** 2 - edges[:-1] ** 2), rtol=1e-13)


@pytest.fixture(scope="module")
def sphere(tmp_path_factory):
    sp = AcceleratingSphere()
    times = np.array([0.0, 0.2, 0.4])
    folder = tmp_path_factory.mktemp("sphere") / "viz"
    sp.write_dumps(folder, times)
    kin = sp.kinematics(np.linspace(-0.05, 0.45, 51))
    return sp, times, folder, kin, sp.frame(kin.time.values), sp.morphology()


def _sphere_case(sp, surface, control):
    """The accelerating sphere's fluid with ``surface`` and ``control``, in SI units."""
    return IBAMRCase(units=CFDUnits(), fluid_density=sp.rho, viscosity=sp.mu, surface=surface, control=control)


@pytest.mark.parametrize("cells", [1.5, 2.5, 4.0])
def test_accelerating_sphere_force_on_the_body_is_exact(sphere, cells):
    """Potential flow around a sphere accelerating through fluid at rest, with a co-moving shell:
    the corrected force is the exact force on the body within 0.5 %; the raw traction is the
    added-mass force and misses by the shell's momentum rate (see the reference module)."""
    sp, times, folder, kin, frame, morph = sphere
    case = _sphere_case(sp, SurfaceParameters(cells, "cells", 20, 6, 48), ControlVolume(True, 2.0))
    ff = gather_ibamr([ibamr_chunk(list_dumps(folder), kin, frame, morph, case)])
    exact = np.array([sp.exact_force(t) for t in times])
    peak = np.abs(exact).max()
    assert np.abs(ff.total_force.values[:, 0] - exact).max() / peak < 5e-3
    raw = ff.total_surface_traction.values[:, 0]
    traction = np.array([sp.exact_traction(t) for t in times])
    assert np.abs(raw - traction).max() / peak < 1e-3
    shell_rate = np.array([sp.rho * (sp.effective_volume() - 4 / 3 * np.pi) * sp.acceleration(t) for t in times])
    np.testing.assert_allclose(raw - exact, shell_rate, rtol=0, atol=5e-3 * peak)
    assert np.abs(ff.total_force.values[:, 1:]).max() < 1e-9 * peak
    assert list(ff.rate_scheme.values) == ["forward3", "central3", "backward3"]


def test_chunking_gives_byte_identical_output(sphere, tmp_path):
    sp, times, folder, kin, frame, morph = sphere
    dumps = list_dumps(folder)
    sizes = []
    for n in (1, 2, 4):  # 4 chunks of 3 dumps: one chunk holds none, as in the workflow
        parts = np.array_split(np.arange(len(dumps)), n)
        chunks = []
        for part in parts:
            if not part.size:
                chunks.append(xr.Dataset())
                continue
            case = _sphere_case(sp, SurfaceParameters(2.0, "cells", 10, 4, 24), ControlVolume(True, 1.0))
            ch = ibamr_chunk([dumps[i] for i in part], kin, frame, morph, case, finest=sp.cell)
            p = tmp_path / f"c{n}_{len(chunks)}.nc"
            save_dataset(ch, p, "fluid_forces_chunk", {})
            with xr.open_dataset(p) as ds:
                chunks.append(ds.load())
        out = tmp_path / f"gathered{n}.nc"
        save_dataset(gather_ibamr(chunks), out, "fluid_forces", {})
        sizes.append(out.read_bytes())
    assert sizes[0] == sizes[1] == sizes[2]


def test_balance_of_a_known_field_around_the_real_eel_motion(tmp_path):
    """The eel's surface moving and deforming as in IBAMR's run, in the steady field u = U0 + G x
    with p = 0: the balance does not close, by exactly -int rho (u . grad) u dV = -G P_inside.
    This checks the flux through the moving surface against the time derivative of the moving
    volume's momentum across the real dump spacing (0.04), a closed form for both together. As in
    IBAMR's run, the step-0 dump is the fluid at rest while the eel already moves: it is flagged,
    and the gather leaves it out of the forces and of every time derivative."""
    from conftest import eel_run

    from fishbeam.body.frames import head_frame
    from fishbeam.validation.reference.dumps import uniform_hierarchy, write_dumps

    kin, morph, _ = eel_run()
    frame = head_frame(kin, morph)
    times = np.array([0.0, 0.04, 0.08, 0.12, 0.16, 0.2])
    xlo, levels = uniform_hierarchy(
        [5.0, -0.5, -0.25], [7.0, 0.5, 0.25], [32, 16, 8], [([5.3, -0.25, -0.2], [6.7, 0.25, 0.2])], ratio=4
    )
    G = np.array([[0.3, -0.5, 0.1], [0.4, 0.2, -0.2], [0.0, 0.3, -0.5]])  # traceless: divergence-free
    U0, c0 = np.array([0.05, -0.02, 0.01]), np.array([6.0, 0.0, 0.0])
    zero = (lambda x: np.zeros((len(x), 1)), False)
    write_dumps(
        tmp_path / "viz",
        times,
        (times * 1000).astype(int),
        xlo,
        lambda i: levels,
        # step 0 at rest while the eel already moves (IBAMR's impulsive start), then the field
        lambda i: {"P": zero, "U": (lambda x: (U0 + (x - c0) @ G.T) * (i > 0), False)},
    )
    case = IBAMRCase(
        units=CFDUnits(nondimensional=True),
        fluid_density=1.0,
        viscosity=1e-12,
        surface=SurfaceParameters(2.0, "cells"),
        control=ControlVolume(True, 2.0),
    )
    ch = ibamr_chunk(list_dumps(tmp_path / "viz"), kin, frame, morph, case, finest=0.015625)
    # the method's whole-field algorithm gives every term the same, bit for bit
    whole = ibamr_chunk(list_dumps(tmp_path / "viz"), kin, frame, morph, case, finest=0.015625, read_all=True)
    for name, v in ch.data_vars.items():
        if v.dtype.kind == "f":
            np.testing.assert_array_equal(whole[name].values, v.values, err_msg=name)
    assert list(ch.impulsive_start.values) == [1, 0, 0, 0, 0, 0]
    # a prescribed linear field, not an interior that follows the eel: accepted as such (issue 34 refuses it by default)
    ff = gather_ibamr([ch], np.inf)  # the dump at rest is neither a force time nor a stencil neighbour
    np.testing.assert_array_equal(ff.time.values, ch.time.values[1:])
    assert list(ff.rate_scheme.values) == ["forward3", "central3", "central3", "central3", "backward3"]
    assert ff.attrs["dumps_excluded"].startswith("t = 0:")
    with pytest.raises(InputError, match="impulsive start"):  # one dump left: nothing to differentiate
        gather_ibamr([ch.isel(time=[0, 1])], np.inf)
    ch, times = ch.isel(time=slice(1, None)), times[1:]
    seg = segment_lengths(ch)[None, :, None]  # per segment, from the stored edges

    def total(v):
        return (v * seg).sum(1)

    P_in = total(ch.enclosed_momentum.values)
    closure = total(ch.surface_force.values - ch.momentum_flux.values) - cv.time_rate(P_in, times)[0]
    P_b = total(ch.body_momentum.values)
    rate = cv.time_rate(P_in - P_b, times)[0]
    np.testing.assert_allclose(total(ff.momentum_rate.values), rate, rtol=1e-9, atol=1e-12 * np.abs(rate).max())
    exact = -(P_in @ G.T)
    flux = np.abs(total(ch.momentum_flux.values)).max()
    err = np.linalg.norm(closure - exact, axis=1) / np.linalg.norm(exact, axis=1)
    assert err[1:-1].max() < 0.03 and err.max() < 0.06  # second order inside, one-sided at the ends
    assert flux > 10 * np.abs(closure - exact).max()  # the terms themselves are far larger


@pytest.fixture(scope="module")
def accelerated(tmp_path_factory):
    flow = AcceleratedSpindle()
    times = np.array([0.0, 0.05, 0.1])
    root = tmp_path_factory.mktemp("accelerated")
    flow.write(root / "viz", times)
    flow.write(root / "shifted", times, p_shift=250.0)
    kin = flow.kinematics(np.linspace(-0.05, 0.15, 41))
    morph = flow.morphology()
    frame = AcceleratingSphere().frame(kin.time.values)
    return flow, times, root, kin, morph, frame


def _accelerated_forces(accelerated, folder, reference):
    from fishbeam.fluid.ibamr.extraction import PressureReference

    flow, times, root, kin, morph, frame = accelerated
    ch = ibamr_chunk(
        list_dumps(root / folder),
        kin,
        frame,
        morph,
        IBAMRCase(
            units=CFDUnits(nondimensional=True),
            fluid_density=flow.rho,
            viscosity=1e-6,
            surface=SurfaceParameters(3.0, "cells", 20, 6, 48),
            control=ControlVolume(True, 1.5),
            pressure_reference=PressureReference(*reference),
        ),
        finest=flow.cell,
    )
    return ch, gather_ibamr([ch])


@pytest.mark.parametrize("reference", [("far_field",), ("value", 3.0), ("none",)])
def test_segment_balances_are_closed_in_a_uniformly_accelerating_flow(accelerated, reference):
    """Per segment, the corrected force is the closed form (section-change term included) within
    2 % of its peak at every segment, ends included, whatever pressure constant is used (the
    exact answer is computed with the same constant); without the annular faces it is not."""
    flow, times = accelerated[:2]
    ch, ff = _accelerated_forces(accelerated, "viz", reference)
    edges = segment_edges(ff)
    np.testing.assert_allclose(edges, np.linspace(0.0, edges[-1], ff.sizes["s"] + 1), rtol=1e-12)  # uniform
    seg = np.diff(edges)
    p_ref = ch.pressure_reference.values
    if reference[0] == "far_field":  # the median over the box's faces: the pressure at its centre
        np.testing.assert_allclose(p_ref, flow.p0 - flow.rho * flow.a @ [0.5, 0.0, 0.0], rtol=1e-12)
    for k, t in enumerate(ff.time.values):
        exact = flow.segment_forces(edges, t, p_ref[k]) / seg[:, None]
        peak = np.abs(exact).max()
        got = ff.force_world.values[k]
        assert np.abs(got - exact).max() / peak < 0.02, np.abs(got - exact).max() / peak
        open_balance = got - ch.annulus_force.values[k]
        assert np.abs(open_balance - exact).max() / peak > 0.1  # the annular faces matter per segment
        # exchanged between segments: nothing over the whole body
        total = (ch.annulus_force.values[k] * seg[:, None]).sum(0)
        assert np.abs(total).max() < 1e-12 * peak * flow.length
        volume = float(np.trapezoid(np.pi / 4 * flow.width * flow.height, flow.s))
        np.testing.assert_allclose(ff.total_force.values[k], flow.rho * volume * flow.a, rtol=0, atol=2e-3 * peak)


def test_a_constant_added_to_the_pressure_changes_nothing(accelerated):
    """With the far-field reference, every output of the stage is the same to round-off when
    the dumps' pressure carries another constant (IBAMR's is arbitrary; dumps in double precision,
    so that the constant does not change the float32 rounding of the pressure)."""
    _, ff = _accelerated_forces(accelerated, "viz", ("far_field",))
    _, shifted = _accelerated_forces(accelerated, "shifted", ("far_field",))
    for name, var in ff.data_vars.items():
        if var.dtype.kind != "f" or name == "pressure_reference":
            continue
        scale = max(float(np.abs(var.values).max()), 1e-300)
        np.testing.assert_allclose(shifted[name].values, var.values, rtol=0, atol=1e-9 * scale, err_msg=name)
    np.testing.assert_allclose(shifted.pressure_reference.values - ff.pressure_reference.values, 250.0, rtol=1e-12)


def test_flow_route_gives_the_internal_forces_of_a_body_carried_by_the_flow(accelerated):
    """The flow route (fishbeam.fluid.ibamr.flowroute) on the same flow: the body needs no force to follow
    it (f = rho Du/Dt + grad p - mu lap u vanishes at every grid point, to round-off), and what it
    transmits across each section is the pressure there: N = p A, Q = 0, and M the couple of the
    pressure's variation across the section, all exact."""
    from fishbeam.fluid.ibamr.flowroute import flow_internal_forces

    flow, times, root, kin, morph, frame = accelerated
    stations = np.linspace(0.0, flow.length, 21)
    fl = flow_internal_forces(
        list_dumps(root / "viz"),
        kin,
        frame,
        morph,
        case=IBAMRCase(flow.rho, 1e-6, units=CFDUnits(nondimensional=True)),
        stations=stations,
    )
    assert fl.sizes["time"] == 3 and fl.region_points.values.min() > 1000
    for k, t in enumerate(fl.time.values):
        p_ref = flow.p0 - flow.rho * flow.a @ [0.5, 0.0, 0.0]  # the far field, as in the fluid stage
        N, Q, M = flow.internal_forces(stations, t, p_ref)
        peak = np.abs(N).max()
        np.testing.assert_allclose(fl.normal_force.values[k], N, rtol=0, atol=1e-9 * peak)
        np.testing.assert_allclose(fl.shear_force.values[k], Q, rtol=0, atol=1e-9 * peak)
        np.testing.assert_allclose(fl.bending_moment.values[k], M, rtol=0, atol=1e-9 * np.abs(M).max())
        assert np.abs(fl.net_body_force.values[k]).max() < 1e-9 * peak
