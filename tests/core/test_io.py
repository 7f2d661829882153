"""Dataset conventions: clear errors for bad input, deterministic atomic output, provenance."""

import numpy as np
import pytest
import xarray as xr

from fishbeam.io import InputError, attrs, open_checked, save_dataset, stage_parameters
from fishbeam.body.morphology import make_morphology, open_morphology
from fishbeam.body.kinematics import open_kinematics


def _kin(values=None, units="m"):
    t, s = np.linspace(0, 1, 5), np.linspace(0, 1e-3, 4)
    c = np.zeros((5, 4, 3)) if values is None else values
    c[..., 0] += s
    return xr.Dataset(
        {"centreline": (("time", "s", "component"), c, {"units": units})},
        coords={
            "time": ("time", t, attrs("s", "time")),
            "s": ("s", s, attrs("m", "arc length")),
            "component": ["x", "y", "z"],
        },
    )


def test_bad_inputs_name_file_variable_and_problem(tmp_path):
    p = tmp_path / "kinematics.nc"
    with pytest.raises(InputError, match=r"kinematics.nc: file does not exist"):
        open_kinematics(p)
    _kin(units="mm").to_netcdf(p)
    with pytest.raises(InputError, match=r"kinematics.nc: variable 'centreline' has units 'mm', expected 'm'"):
        open_kinematics(p)
    bad = np.zeros((5, 4, 3))
    bad[2, 1, 1] = np.nan
    _kin(bad).to_netcdf(p)
    with pytest.raises(InputError, match=r"'centreline' has 1 NaN/inf values \(first at time=2, s=1, component=1\)"):
        open_kinematics(p)
    _kin().drop_vars("centreline").assign(other=("time", np.zeros(5))).to_netcdf(p)
    with pytest.raises(InputError, match=r"variable 'centreline' is missing"):
        open_kinematics(p)
    (tmp_path / "junk.nc").write_bytes(b"not a netcdf file")
    with pytest.raises(InputError, match=r"junk.nc: is not a NetCDF file"):
        open_checked(tmp_path / "junk.nc", {})
    ds = _kin()
    ds = ds.assign_coords(time=("time", [0, 1, 1, 2, 3], attrs("s", "time")))
    ds.to_netcdf(p)
    with pytest.raises(InputError, match=r"coordinate 'time' is not strictly increasing"):
        open_kinematics(p)
    m = make_morphology(np.linspace(0, 1e-3, 4), [1e-4, -1e-4, 1e-4, 1e-4], np.full(4, 1e-4), 1000.0)
    m.to_netcdf(tmp_path / "morphology.nc")
    with pytest.raises(InputError, match=r"morphology.nc: variable 'width' has negative values"):
        open_morphology(tmp_path / "morphology.nc")


def test_saved_files_are_deterministic_with_provenance(tmp_path):
    ds = _kin()
    params = {"offset": 2e-5, "scheme": "central", "grid": [1, 2]}
    a = save_dataset(ds, tmp_path / "a.nc", "stage_x", params)
    b = save_dataset(ds, tmp_path / "b.nc", "stage_x", params)
    assert a.read_bytes() == b.read_bytes()  # Snakemake's checksums then see no change
    with xr.open_dataset(a) as back:
        assert back.attrs["fishbeam_stage"] == "stage_x" and "fishbeam_version" in back.attrs
        assert stage_parameters(back) == params


def test_failed_write_leaves_nothing_behind(tmp_path):
    ds = _kin().assign(bad=("time", np.array([object()] * 5)))  # netCDF4 cannot write objects
    with pytest.raises(ValueError):
        save_dataset(ds, tmp_path / "out.nc", "stage_x")
    assert list(tmp_path.iterdir()) == []


def test_resampling_matches_np_interp_and_refuses_disjoint_times():
    from fishbeam.fluid.regrid import _interp_s, overlap

    rng = np.random.default_rng(0)
    s_src, s_dst = np.sort(rng.uniform(0, 1, 9)), np.linspace(-0.1, 1.1, 37)
    v = rng.normal(size=(5, 9, 3))
    ref = np.stack([[np.interp(s_dst, s_src, v[t, :, c]) for c in range(3)] for t in range(5)]).transpose(0, 2, 1)
    np.testing.assert_allclose(_interp_s(v, s_src, s_dst), ref, rtol=0, atol=1e-14)
    assert overlap(np.linspace(0, 1, 11), np.array([0.3, 0.7])).sum() == 5
    with pytest.raises(InputError, match="time grids do not overlap"):
        overlap(np.linspace(0, 1, 11), np.array([2.0, 3.0]))


# -- inputs that used to be accepted silently (issue: every bad input refused loudly) ---------
def _forces_file(path, s_scale=1.0, t_scale=1.0, s_units="m", t_units="s", times=None):
    t = np.linspace(0.1, 0.4, 4) if times is None else np.asarray(times)
    s = np.linspace(0, 1e-3, 5)
    f = np.ones((t.size, s.size, 3)) * np.array([1.0, 2.0, 3.0])
    ds = xr.Dataset(
        {
            "force_world": (("time", "s", "component"), f, {"units": "N m-1"}),
            "moment": (("time", "s"), np.zeros((t.size, s.size)), {"units": "N"}),
        },
        coords={
            "time": ("time", t * t_scale, {"units": t_units}),
            "s": ("s", s * s_scale, {"units": s_units}),
            "component": ["x", "y", "z"],
        },
    )
    ds.to_netcdf(path)
    return path


def test_precomputed_file_units_are_converted_and_checked(tmp_path):
    from fishbeam.fluid.precomputed import precomputed

    kin = _kin()
    si = precomputed(_forces_file(tmp_path / "si.nc"), kin)
    mm = precomputed(_forces_file(tmp_path / "mm.nc", s_scale=1e3, t_scale=1e3, s_units="mm", t_units="ms"), kin)
    np.testing.assert_allclose(mm.s.values, si.s.values, rtol=1e-12)
    np.testing.assert_allclose(mm.time.values, si.time.values, rtol=1e-12)
    np.testing.assert_allclose(mm.force_world.values, si.force_world.values)
    with pytest.raises(InputError, match=r"bad.nc: variable 's' has units 'kg', expected 'm'"):
        precomputed(_forces_file(tmp_path / "bad.nc", s_units="kg"), kin)
    with pytest.raises(InputError, match=r"shuffled.nc: coordinate 'time' is not strictly increasing \(at index 2"):
        precomputed(_forces_file(tmp_path / "shuffled.nc", times=[0.1, 0.3, 0.2, 0.4]), kin)
    # s in mm labelled as m: a body 1000 times too long is refused, not used
    with pytest.raises(InputError, match=r"mislabelled.nc: coordinate 's' spans .* outside the body"):
        precomputed(_forces_file(tmp_path / "mislabelled.nc", s_scale=1e3), kin)
    # forces on half the body only: refused (they would be the end value on the other half)
    half = _forces_file(tmp_path / "half.nc", s_scale=float(kin.s[-1]) / 2e-3)
    with pytest.raises(InputError, match=r"half.nc: coordinate 's' spans 0 .. .*0 .. 0.5 of the body.*short of an end"):
        precomputed(half, kin)
    precomputed(half, kin, coverage_tolerance=0.5)  # unless the tolerance allows it
    whole = (tmp_path / "si.nc").read_bytes()
    (tmp_path / "cut.nc").write_bytes(whole[: len(whole) // 2])
    with pytest.raises(InputError, match=r"cut.nc: cannot be read as NetCDF, truncated or corrupt"):
        precomputed(tmp_path / "cut.nc", kin)


def test_empty_and_text_files_are_named_for_what_they_are(tmp_path):
    (tmp_path / "empty.nc").write_bytes(b"")
    with pytest.raises(InputError, match=r"empty.nc: the file is empty \(0 bytes\)"):
        open_kinematics(tmp_path / "empty.nc")
    (tmp_path / "text.nc").write_text("time,s,x\n0,0,0\n")
    with pytest.raises(InputError, match=r"text.nc: is not a NetCDF file"):
        open_kinematics(tmp_path / "text.nc")


def test_files_that_disagree_with_each_other_are_refused(tmp_path):
    from fishbeam.stages.trial import open_trial

    s = np.linspace(0, 1e-3, 4)
    _kin().to_netcdf(tmp_path / "k.nc")
    make_morphology(s, np.full(4, 1e-4), np.full(4, 1e-4), 1000.0).to_netcdf(tmp_path / "m.nc")
    open_trial(tmp_path / "k.nc", tmp_path / "m.nc")  # consistent
    long = _kin()
    long["centreline"] = long.centreline * 1000  # metres mistaken for millimetres
    long.to_netcdf(tmp_path / "long.nc")
    with pytest.raises(InputError, match=r"long.nc: variable 'centreline' is 1 m long .*\(1000 x"):
        open_trial(tmp_path / "long.nc", tmp_path / "m.nc")
    make_morphology(2 * s, np.full(4, 1e-4), np.full(4, 1e-4), 1000.0).to_netcdf(tmp_path / "m2.nc")
    with pytest.raises(InputError, match=r"m2.nc: coordinate 's' spans 0 .. 0.002 m but the body of .*k.nc is 0.001 m"):
        open_trial(tmp_path / "k.nc", tmp_path / "m2.nc")
    make_morphology(s, np.zeros(4), np.full(4, 1e-4), 1000.0).to_netcdf(tmp_path / "m0.nc")
    with pytest.raises(InputError, match=r"m0.nc: variable 'width' is 0 at s = 0.000333333 m"):
        open_trial(tmp_path / "k.nc", tmp_path / "m0.nc")
    # a section may vanish at the ends (a pointed snout, a tail tip)
    make_morphology(s, [0, 1e-4, 1e-4, 0], [0, 1e-4, 1e-4, 0], 1000.0).to_netcdf(tmp_path / "pointed.nc")
    open_trial(tmp_path / "k.nc", tmp_path / "pointed.nc")


def test_outputs_have_the_umask_permissions(tmp_path):
    import os

    from fishbeam import plots

    old = os.umask(0o022)
    try:
        nc = save_dataset(_kin(), tmp_path / "a.nc", "x")
        import matplotlib.pyplot as plt

        plots.save(plt.figure(), tmp_path / "f.png")
        os.umask(0o027)
        js = __import__("fishbeam.io", fromlist=["write_json"]).write_json({"a": 1}, tmp_path / "s.json")
    finally:
        os.umask(old)
    assert oct(nc.stat().st_mode & 0o777) == "0o644"
    assert oct((tmp_path / "f.png").stat().st_mode & 0o777) == "0o644"
    assert oct((tmp_path / "f.pdf").stat().st_mode & 0o777) == "0o644"
    assert oct(js.stat().st_mode & 0o777) == "0o640"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.nc", "f.pdf", "f.png", "s.json"]  # no temporaries


def test_kinematics_with_a_hole_in_time_are_refused(tmp_path):
    """A 20 ms block missing from a 1 ms record (the times themselves right): refused, naming
    the times, instead of differentiating across the hole."""
    from fishbeam.stages.trial import TrialChecks, open_kinematics_checked

    t = np.round(np.concatenate([np.arange(0, 50), np.arange(70, 120)]) * 1e-3, 9)
    s = np.linspace(0, 1e-3, 4)
    c = np.zeros((t.size, s.size, 3))
    c[..., 0] = s
    kin = xr.Dataset(
        {"centreline": (("time", "s", "component"), c, {"units": "m"})},
        coords={
            "time": ("time", t, attrs("s", "time")),
            "s": ("s", s, attrs("m", "arc length")),
            "component": ["x", "y", "z"],
        },
    )
    kin.to_netcdf(tmp_path / "hole.nc")
    with pytest.raises(
        InputError, match=r"hole.nc: coordinate 'time' has a hole or a repeated frame: 0.049 s is followed by 0.07 s"
    ):
        open_kinematics_checked(tmp_path / "hole.nc")
    kin.isel(time=slice(0, 50)).to_netcdf(tmp_path / "even.nc")
    open_kinematics_checked(tmp_path / "even.nc")
    open_kinematics_checked(tmp_path / "hole.nc", TrialChecks(time_step_tolerance=25.0))  # allowed by the config
