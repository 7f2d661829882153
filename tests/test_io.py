"""Dataset conventions: clear errors for bad input, deterministic atomic output, provenance."""

import numpy as np
import pytest
import xarray as xr

from fishbeam.io import InputError, attrs, open_checked, save_dataset, stage_parameters
from fishbeam.morphology import make_morphology, open_morphology
from fishbeam.stages import open_kinematics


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
    with pytest.raises(InputError, match=r"junk.nc: cannot be read as NetCDF"):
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
    from fishbeam.loads import _interp_s, overlap

    rng = np.random.default_rng(0)
    s_src, s_dst = np.sort(rng.uniform(0, 1, 9)), np.linspace(-0.1, 1.1, 37)
    v = rng.normal(size=(5, 9, 3))
    ref = np.stack([[np.interp(s_dst, s_src, v[t, :, c]) for c in range(3)] for t in range(5)]).transpose(0, 2, 1)
    np.testing.assert_allclose(_interp_s(v, s_src, s_dst), ref, rtol=0, atol=1e-14)
    assert overlap(np.linspace(0, 1, 11), np.array([0.3, 0.7])).sum() == 5
    with pytest.raises(InputError, match="time grids do not overlap"):
        overlap(np.linspace(0, 1, 11), np.array([2.0, 3.0]))
