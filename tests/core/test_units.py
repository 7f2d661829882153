"""One unit vocabulary (``fishbeam.units``): the parser against the SI sizes it must give, and the
policy at the boundary of fishbeam's own files (any spelling of the SI unit, nothing rescaled)."""

import numpy as np
import pytest
import xarray as xr

from fishbeam.errors import InputError
from fishbeam.io import check_variable
from fishbeam.units import convert, parse, same_unit


@pytest.mark.parametrize(
    "unit, factor, dims",
    [
        ("m", 1.0, (1, 0, 0)),
        ("mm", 1e-3, (1, 0, 0)),
        ("um", 1e-6, (1, 0, 0)),
        ("ms", 1e-3, (0, 0, 1)),
        ("mN m-1", 1e-3, (0, 1, -2)),
        ("N/m", 1.0, (0, 1, -2)),
        ("g cm-3", 1e3, (-3, 1, 0)),
        ("kg m^-3", 1.0, (-3, 1, 0)),
        ("Pa s", 1.0, (-1, 1, -1)),
        ("Pa.s", 1.0, (-1, 1, -1)),
        ("N m", 1.0, (2, 1, -2)),
        ("Nm", 1.0, (2, 1, -2)),
        ("nm", 1e-9, (1, 0, 0)),
        ("m**4", 1.0, (4, 0, 0)),
        ("rad", 1.0, (0, 0, 0)),
        ("", 1.0, (0, 0, 0)),
    ],
)
def test_parse_gives_the_si_size_and_dimension(unit, factor, dims):
    f, d = parse(unit)
    assert f == pytest.approx(factor, rel=1e-15) and d == dims


def test_a_unit_that_cannot_be_parsed_is_named():
    with pytest.raises(ValueError, match="unknown unit 'furlong'"):
        parse("furlong")


@pytest.mark.parametrize("spelling, target", [("metres", "m"), ("N/m", "N m-1"), ("kg/m^3", "kg m-3"), ("Nm", "N m")])
def test_any_spelling_of_the_si_unit_is_the_same_unit(spelling, target):
    assert same_unit(spelling, target) == ""


def test_fishbeams_own_files_are_si_and_another_size_is_refused_naming_the_factor():
    ds = xr.Dataset({"s": ("s", np.linspace(0, 3.8, 5), {"units": "mm"})})
    assert "1 mm is 0.001 m" in same_unit("mm", "m")
    assert "not a unit of the same kind" in same_unit("s", "m")
    with pytest.raises(InputError, match=r"kin\.nc: variable 's' has units 'mm', expected 'm' \(1 mm is 0\.001 m"):
        check_variable(ds, "s", ("s",), units="m", source="kin.nc")


def test_a_precomputed_file_is_converted_not_refused():
    da = xr.DataArray(np.array([1.0, 2.0]), dims="s", attrs={"units": "mN m-1"})
    out = convert(da, "N m-1", "forces.nc", "force_world")
    np.testing.assert_allclose(out.values, [1e-3, 2e-3], rtol=1e-15)
    assert out.attrs["units"] == "N m-1" and out.attrs["converted_from"] == "mN m-1"
    with pytest.raises(InputError, match="forces.nc: variable 'force_world' has units 's'"):
        convert(da.assign_attrs(units="s"), "N m-1", "forces.nc", "force_world")
