"""Plausible inputs only (issue 34): bodies, fluids, fits and midlines that cannot be right are
refused with the numbers and the config key that accepts a deliberate exception; what the plane
model cannot see is warned about; outputs that cannot be written are named with the cause.

Each case is one of the issue's rows: the bundled larva's inputs with one thing changed. Every
test fails on 543c4f2, where the case ran through with exit 0 (or a traceback)."""

import subprocess
import sys
import warnings

import numpy as np
import pytest
import xarray as xr

from fishbeam.body.frames import head_frame
from fishbeam.body.kinematics import check_time_steps
from fishbeam.body.morphology import make_morphology
from fishbeam.body.plausibility import Plausibility, check_tracking_noise, motion_descriptors
from fishbeam.io import InputError, OutputError, attrs, save_dataset
from fishbeam.mechanics.inverse import reconstruct
from fishbeam.mechanics.splines import ControlSpline
from fishbeam.stages.frames import fictitious
from fishbeam.stages.inverse import internal_forces
from fishbeam.stages.trial import TrialChecks, open_trial
from fishbeam.validation.reference.larva import LarvaTrial

LARVA = LarvaTrial(n_s=41)


@pytest.fixture(scope="module")
def larva_files(tmp_path_factory):
    """The bundled larva's kinematics (1.2 beats at 50 Hz) and morphology, as files."""
    d = tmp_path_factory.mktemp("larva")
    save_dataset(LARVA.kinematics(), d / "kinematics.nc", "test")
    save_dataset(LARVA.morphology(), d / "morphology.nc", "test")
    return d / "kinematics.nc", d / "morphology.nc"


def _edited(path, out, edit):
    ds = xr.load_dataset(path)
    ds = edit(ds)
    save_dataset(ds, out, "test")
    return out


def test_the_bundled_larva_is_plausible(larva_files):
    kin, morph = open_trial(*larva_files, fluid=(1000.0, 0.8301e-3))
    d = motion_descriptors(kin)
    assert d["beat_frequency"] == pytest.approx(50.0, rel=0.03)  # 49.3 Hz from 1.2 beats
    assert d["motion_period"] == pytest.approx(0.02, rel=0.05)


@pytest.mark.parametrize(
    "name, factor, match",
    [
        ("width", 1000.0, "variable 'width'.*checks.section_fraction_range"),  # mm labelled m
        ("height", 1000.0, "variable 'height'.*checks.section_fraction_range"),
        ("width", 10.0, "variable 'width'.*checks.section_fraction_range"),  # x10: 1.2 of the length
        ("area", 1e6, "variable 'area'.*checks.section_ellipse_factor"),  # mm2 labelled m2
        ("second_moment", 1e12, "variable 'second_moment'.*checks.section_ellipse_factor"),
        ("density", 1e-3, "density is 1 kg m-3.*checks.body_density_range"),  # 1 kg m-3
    ],
)
def test_a_morphology_that_is_no_fish_is_refused(larva_files, tmp_path, name, factor, match):
    def edit(ds):
        ds[name] = ds[name] * factor
        return ds

    bad = _edited(larva_files[1], tmp_path / "morphology.nc", edit)
    with pytest.raises(InputError, match=match) as err:
        open_trial(larva_files[0], bad)
    assert str(bad) in str(err.value)


def test_a_deliberate_exception_is_accepted_by_its_config_key(larva_files, tmp_path):
    def wide(ds):
        ds["width"] = ds["width"] * 10.0
        return ds.drop_vars(["area", "second_moment"])  # from the ellipse of the new width

    bad = _edited(larva_files[1], tmp_path / "morphology.nc", wide)
    checks = TrialChecks.from_config({"section_fraction_range": [0.005, 2.0]})
    open_trial(larva_files[0], bad, checks)


@pytest.mark.parametrize(
    "fluid, match",
    [
        ((1000.0, 0.8301), "viscosity is 0.8301 Pa s.*checks.viscosity_range"),  # x1000
        ((1.0, 0.8301e-3), "fluid_density is 1 kg m-3.*checks.fluid_density_range"),
        ((1000.0, 0.8301e-6), "viscosity.*checks.viscosity_range"),  # kinematic, m2 s-1
    ],
)
def test_a_fluid_that_is_not_water_is_refused(larva_files, fluid, match):
    with pytest.raises(InputError, match=match):
        open_trial(*larva_files, fluid=fluid)


def test_a_nondimensional_run_is_judged_by_its_ratios(larva_files, tmp_path):
    def unit_density(ds):
        ds["density"] = ds["density"] / 1000.0
        return ds

    nd = _edited(larva_files[1], tmp_path / "morphology.nc", unit_density)
    open_trial(larva_files[0], nd, nondimensional=True, fluid=(1.0, 1.4e-4))  # eel3d's: rho 1
    with pytest.raises(InputError, match="checks.density_ratio_range"):
        open_trial(larva_files[0], nd, nondimensional=True, fluid=(1000.0, 1.4e-4))


def test_kinematics_times_in_ms_labelled_s_are_refused(larva_files, tmp_path):
    def ms(ds):
        return ds.assign_coords(time=("time", ds.time.values * 1000.0, ds.time.attrs))

    bad = _edited(larva_files[0], tmp_path / "kinematics.nc", ms)
    with pytest.raises(InputError, match=r"tail beats at 0.049\d* Hz.*checks.beat_frequency_range"):
        open_trial(bad, larva_files[1])
    open_trial(bad, larva_files[1], nondimensional=True)  # no physical time to judge


def test_a_body_faster_than_a_fish_is_refused(larva_files, tmp_path):
    def fast(ds):
        return ds.assign_coords(time=("time", ds.time.values / 50.0, ds.time.attrs))

    bad = _edited(larva_files[0], tmp_path / "kinematics.nc", fast)
    with pytest.raises(InputError, match="tail beats at 2464 Hz"):
        open_trial(bad, larva_files[1])
    checks = TrialChecks.from_config({"beat_frequency_range": [0.2, 5000.0]})
    with pytest.raises(InputError, match="body lengths per second.*checks.max_speed_lengths"):
        open_trial(bad, larva_files[1], checks)


def test_tracking_noise_larger_than_the_motion_is_refused(larva_files):
    kin, _ = open_trial(*larva_files)
    limits = Plausibility()
    check_tracking_noise(5e-6, kin, limits, "trial")  # the configured 5 um
    with pytest.raises(InputError, match=r"tracking noise sd 0.001 m is 0.9\d* times the tail's lateral amplitude"):
        check_tracking_noise(1e-3, kin, limits, "trial")


# -- fits the data can support -------------------------------------------------------------
@pytest.fixture(scope="module")
def larva_frame(larva_files):
    kin, morph = open_trial(*larva_files)
    fr = fictitious(kin, morph)
    truth = LARVA.true_fluid_forces()
    return fr, truth, morph


@pytest.mark.parametrize("n_control", [120, 300])
def test_more_control_points_than_the_nodes_fix_are_refused(larva_frame, n_control):
    fr, fluid, morph = larva_frame
    with pytest.raises(InputError, match=f"{n_control} control points .* on 41 nodes"):
        internal_forces(fr, fluid, morph, n_control=n_control)


def test_an_ill_conditioned_fit_is_refused_and_a_good_one_records_its_condition(larva_frame):
    fr, fluid, morph = larva_frame
    out = internal_forces(fr, fluid, morph)
    assert 5 < float(out.fit_condition.max()) < 100  # 12 points on 41 nodes: about 23
    with pytest.raises(InputError, match="checks.max_fit_condition"):
        internal_forces(fr, fluid, morph, max_fit_condition=10.0)


def test_free_ends_are_refused_as_a_singular_fit(larva_frame):
    """With free ends the balances give only the s-derivatives of N, Q and M: a constant force and
    moment stay unknown. The fit is singular (its smallest singular value is round-off)."""
    fr, fluid, morph = larva_frame
    with pytest.raises(InputError, match="free ends .* constant force and moment"):
        internal_forces(fr, fluid, morph, fixed_ends=False)


# -- the body out of its plane -------------------------------------------------------------
def _tilted_rod(phi, n=41, length=3.8e-3, nt=5):
    """A straight rod at rest along (cos phi, 0, sin phi) of its head frame (x along the head, z
    the plane normal): kinematics with the head frame given, and its morphology."""
    s = np.linspace(0.0, length, n)
    t = np.arange(nt) * 1e-3
    X = s[:, None] * np.array([np.cos(phi), 0.0, np.sin(phi)])
    kin = xr.Dataset(
        {
            "centreline": (("time", "s", "component"), np.broadcast_to(X, (nt, n, 3)).copy(), attrs("m", "c")),
            "head_orientation": (("time", "component", "axis"), np.broadcast_to(np.eye(3), (nt, 3, 3)).copy()),
        },
        coords={"time": ("time", t, attrs("s", "t")), "s": ("s", s, attrs("m", "s")), "component": ["x", "y", "z"]},
    )
    morph = make_morphology(s, np.full(n, 4e-4), np.full(n, 5e-4), 1000.0)
    return kin, morph


@pytest.mark.parametrize("phi", [0.3, 0.6])
def test_s16_takes_the_projected_tangents_true_length(phi):
    """A rod leaning out of its deformation plane by phi, at rest under loads that balance known
    internal forces: the loads are made from the 3-D rod's own balance (dF/ds + f = 0 and
    dH/ds + r_s x F + m = 0, with r_s the 3-D unit tangent), so the planar inverse must recover
    the moment about the plane normal and the lateral shear exactly. With the projected tangent
    taken as unit length (the method's S16, as fishbeam had it), the moment is off by the missing
    (1 - cos phi) Q lever."""
    kin, morph = _tilted_rod(phi)
    fr = head_frame(kin, morph)
    s, L = kin.s.values, float(kin.s[-1])
    assert np.allclose(fr.tangent_projection.values, np.cos(phi), rtol=1e-12)
    spline = ControlSpline(L, 12, 5, True)
    rng = np.random.default_rng(3)
    cN, cQ, cM = rng.normal(size=(3, spline.free.size)) * np.array([[1e-5], [1e-5], [1e-8]])
    B, dB = spline.basis(s), spline.basis(s, 1)
    N, Q, M = B @ cN, B @ cQ, B @ cM
    dN, dQ, dM = dB @ cN, dB @ cQ, dB @ cM
    F3 = np.stack([-N, -Q, np.zeros_like(N)], -1)  # theta = 0: F = (-N cos, -N sin - Q cos)
    dF3 = np.stack([-dN, -dQ, np.zeros_like(N)], -1)
    tangent = np.broadcast_to([np.cos(phi), 0.0, np.sin(phi)], F3.shape)
    f3 = -dF3
    m_z = -(-dM + np.cross(tangent, F3)[:, 2])  # H_z = -M (counter-clockwise M)
    nt = kin.sizes["time"]
    force = np.broadcast_to(f3[:, :2], (nt,) + f3[:, :2].shape).copy()
    moment = np.broadcast_to(m_z, (nt, s.size)).copy()
    out = reconstruct(fr, morph, force, moment)
    peak = np.abs(M).max()
    assert np.abs(out.bending_moment.values - M).max() < 1e-9 * peak
    assert np.abs(out.shear_force.values - Q).max() < 1e-9 * np.abs(Q).max()
    unit = reconstruct(fr.assign(tangent_projection=fr.tangent_projection * 0 + 1.0), morph, force, moment)
    assert np.abs(unit.bending_moment.values - M).max() > 1e-3 * (1 - np.cos(phi)) * peak


def test_a_centreline_out_of_its_plane_is_warned_about():
    kin, morph = _tilted_rod(0.0)
    larva = LARVA.kinematics()
    P = larva.centreline.values.copy()
    n = LARVA.plane[:, 2]  # the swimming plane's normal (its rotation's third column)
    s = larva.s.values
    bend = 0.1 * s[-1] * (s / s[-1]) ** 2  # the tail 10 % of l out of the swimming plane
    wave = np.sin(2 * np.pi * LARVA.frequency * larva.time.values)[:, None]
    P += (bend[None, :] * wave)[..., None] * n
    out = larva.copy()
    out["centreline"] = (out.centreline.dims, P, out.centreline.attrs)
    lm = LARVA.morphology()
    with pytest.warns(UserWarning, match=r"leaves its deformation plane by up to \d.* % of the body length"):
        fr = fictitious(out, lm)
    assert float(fr.tangent_projection.min()) < 0.999
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        fictitious(larva, lm)  # the bundled larva, in its tilted plane: no warning


def test_a_fluid_force_out_of_the_plane_is_kept_and_warned_about(larva_frame):
    fr, fluid, morph = larva_frame
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        base = internal_forces(fr, fluid, morph)
    assert float(np.abs(base.fluid_force_normal).max()) < 1e-9 * float(np.abs(base.fluid_force).max())
    normal = fr.head_orientation.values[0][:, 2]  # the larva's plane is fixed: its normal in the world
    push = 0.2 * np.abs(fluid.force_world).max().item()
    tilted = fluid.copy()
    tilted["force_world"] = fluid.force_world + push * xr.DataArray(normal, dims=fluid.force_world.dims[-1])
    with pytest.warns(UserWarning, match="normal to the deformation plane is .* % of the in-plane one"):
        out = internal_forces(fr, tilted, morph)
    assert float(np.abs(out.fluid_force_normal).max()) == pytest.approx(push, rel=1e-6)


def test_fluid_forces_over_part_of_the_kinematics_are_warned_about(larva_frame):
    fr, fluid, morph = larva_frame
    half = fluid.isel(time=slice(0, fluid.sizes["time"] // 2 + 1))
    with pytest.warns(UserWarning, match="cover 121 of the 241 kinematics times"):
        out = internal_forces(fr, half, morph)
    assert out.sizes["time"] == 121


# -- time steps ----------------------------------------------------------------------------
def _with_times(t):
    return xr.Dataset(coords={"time": ("time", np.asarray(t, float), attrs("s", "t"))})


def test_smoothly_varying_time_steps_pass_and_holes_and_repeats_are_refused():
    rng = np.random.default_rng(0)
    # a CFL-limited run: steps below dt_max varying by 3 % over the record, smoothly
    dt = 1e-3 * (1 - 0.03 * np.sin(np.linspace(0, 3, 200)) ** 2)
    t = np.concatenate([[0.0], np.cumsum(dt)])
    assert check_time_steps(_with_times(t), 0.01, "k").startswith("uneven, varying smoothly")
    assert check_time_steps(_with_times(np.arange(50) * 1e-3), 0.01, "k") == "evenly spaced"
    hole = np.delete(t, 57)
    with pytest.raises(InputError, match="hole or a repeated frame: .* step of 0.001966 s against 0.000983 s of its"):
        check_time_steps(_with_times(hole), 0.01, "k")
    dup = np.sort(np.concatenate([t, [t[80] + 1e-7]]))
    with pytest.raises(InputError, match="hole or a repeated frame"):
        check_time_steps(_with_times(dup), 0.01, "k")
    jitter = t + rng.normal(0, 1e-6, t.size)  # tracker jitter of 0.1 % of a step passes
    check_time_steps(_with_times(np.sort(jitter)), 0.01, "k")


def test_the_derivatives_are_exact_for_uneven_steps():
    """The central scheme on uneven steps: exact first and second derivatives of a quadratic at
    every interior sample and second order at the ends (what lets uneven CFD steps through)."""
    from fishbeam.body.derivatives import time_derivatives

    dt = 1e-3 * (1 + 0.3 * np.sin(np.linspace(0, 5, 80)))
    t = np.concatenate([[0.0], np.cumsum(dt)])
    x = 2.0 + 3.0 * t - 40.0 * t**2
    d1, d2 = time_derivatives(x, t, "central")
    assert np.allclose(d1, 3.0 - 80.0 * t, rtol=0, atol=1e-10)
    assert np.allclose(d2[1:-1], -80.0, rtol=0, atol=1e-6)


# -- IBAMR dumps ---------------------------------------------------------------------------
def test_a_body_exactly_the_minimum_long_is_accepted():
    from fishbeam.fluid.ibamr.extraction import GridChecks

    finest = 3.8e-3 / 20 * (1 + 1e-16)  # 20 cells, and the rounding of length / cell below it
    GridChecks().body(3.8e-3, 4.5e-4, finest, 3 * finest, "dumps")
    with pytest.raises(InputError, match="19.9"):
        GridChecks().body(3.8e-3, 4.5e-4, 3.8e-3 / 19.9, 0.0, "dumps")


def test_an_offset_beyond_the_studies_says_what_it_costs_with_the_control_volume_on_or_off():
    from fishbeam.fluid.ibamr.extraction import GridChecks

    cell = 1e-5
    with pytest.warns(UserWarning, match="holds fluid that does not move with the body"):
        GridChecks().body(3.8e-3, 4.5e-4, cell, 50 * cell, "dumps", control_volume=True)
    with pytest.warns(UserWarning) as got:
        GridChecks().body(3.8e-3, 4.5e-4, cell, 50 * cell, "dumps", control_volume=False)
    assert "control volume" not in str(got[0].message) and "farther from the skin" in str(got[0].message)


def test_two_dumps_with_the_same_time_are_named():
    from fishbeam.fluid.ibamr.chunk import chunk_dataset

    rows = [{"time": 0.1, "dump": "viz/visit_dump.00040"}, {"time": 0.1, "dump": "viz/visit_dump.00041"}]
    with pytest.raises(InputError, match="visit_dump.00040 and viz/visit_dump.00041 have the same time"):
        chunk_dataset(rows, None, 0.0, 1.0, None, units=None, counts=None)


# -- writing -------------------------------------------------------------------------------
@pytest.fixture()
def small_disk(tmp_path):
    """A 256 kB file system (a tmpfs mounted for the test: the CI runs as root)."""
    mnt = tmp_path / "disk"
    mnt.mkdir()
    r = subprocess.run(["mount", "-t", "tmpfs", "-o", "size=256k", "tmpfs", str(mnt)], capture_output=True)
    if r.returncode:
        pytest.skip(f"cannot mount a tmpfs here: {r.stderr.decode().strip()}")
    yield mnt
    subprocess.run(["umount", "-l", str(mnt)], check=True)


def test_a_full_disk_is_named_and_leaves_nothing(small_disk):
    big = xr.Dataset({"x": (("a",), np.random.default_rng(0).normal(size=200_000), attrs("1", "noise"))})
    with pytest.raises(OutputError, match=r"power.nc: cannot be written: the disk is full"):
        save_dataset(big, small_disk / "power.nc", "test")
    assert not list(small_disk.iterdir())


def test_a_read_only_folder_is_named(tmp_path):
    """A results folder on a read-only file system (a tmpfs mounted read-only: even root cannot
    write there): the file and the cause, no traceback of tempfile's."""
    mnt = tmp_path / "ro"
    mnt.mkdir()
    r = subprocess.run(["mount", "-t", "tmpfs", "-o", "ro,size=64k", "tmpfs", str(mnt)], capture_output=True)
    if r.returncode:
        pytest.skip(f"cannot mount a tmpfs here: {r.stderr.decode().strip()}")
    try:
        with pytest.raises(OutputError, match=r"ro/power.nc: cannot be written: the folder .*ro is not writable"):
            save_dataset(xr.Dataset({"x": ("a", [1.0])}), mnt / "power.nc", "test")
    finally:
        subprocess.run(["umount", "-l", str(mnt)], check=True)


def test_an_output_that_is_a_folder_is_named(tmp_path):
    with pytest.raises(OutputError, match="is a folder"):
        save_dataset(xr.Dataset({"x": ("a", [1.0])}), tmp_path, "test")


def test_the_command_line_refuses_to_overwrite_its_input_and_writes_no_folder(tmp_path):
    tracks = tmp_path / "tracks.npy"
    np.save(tracks, np.zeros((10, 8, 2)))
    before = tracks.read_bytes()
    for out, match in ((tracks, "is the input file itself"), (tmp_path, "is a folder")):
        r = subprocess.run(
            [sys.executable, "-m", "fishbeam.cli", "import-kinematics", str(tracks), "--format", "npy", "--fps", "100"]
            + ["-o", str(out)],
            capture_output=True,
            text=True,
        )
        assert r.returncode == 2 and match in r.stderr and "Traceback" not in r.stderr, r.stderr
    assert tracks.read_bytes() == before
