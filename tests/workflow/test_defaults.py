"""Each default is written once (``workflow/scripts/_defaults.py``, which takes the library's own
where the library has the setting): ``config/config.yaml``, the schema's ``default:`` entries and
``config/README.md``'s default column are generated from it and must be current."""

import dataclasses
import importlib
import inspect
import sys

import pytest
import yaml
from conftest import ROOT

sys.path.insert(0, str(ROOT / "workflow" / "scripts"))
import _defaults  # noqa: E402

from fishbeam.adapters.trackers import clean, import_kinematics  # noqa: E402
from fishbeam.body.frames import head_frame, orientation  # noqa: E402
from fishbeam.fluid.ibamr.case import IBAMRCase, SurfaceParameters  # noqa: E402
from fishbeam.fluid.ibamr.surface import body_surface  # noqa: E402
from fishbeam.fluid.reduced_order import reduced_fluid_forces  # noqa: E402
from fishbeam.mechanics.inverse import reconstruct  # noqa: E402
from fishbeam.mechanics.power import power_terms  # noqa: E402
from fishbeam.stages.frames import fictitious  # noqa: E402
from fishbeam.stages.inverse import internal_forces  # noqa: E402
from fishbeam.stages.power import power  # noqa: E402


def test_the_generated_files_are_current():
    stale = _defaults.stale()
    assert not stale, f"stale: {sorted(stale)}; run python workflow/scripts/_defaults.py"


def test_the_config_file_reads_back_as_the_defaults():
    assert yaml.safe_load((ROOT / "config/config.yaml").read_text()) == _defaults.DEFAULTS


def test_the_schema_gives_every_key_its_default():
    schema = yaml.safe_load((ROOT / "workflow/schemas/config.schema.yaml").read_text())
    for path, value in _defaults.leaves():
        node = schema
        for k in path:
            node = node["properties"][str(k)]
        assert node["default"] == value, path


def test_a_changed_library_default_reaches_the_generated_files():
    """The table reads the library when it is made: a library default edited is what the
    generated files get (the table made anew from the edited library, then restored)."""
    field = SurfaceParameters.__dataclass_fields__["offset"]
    old = field.default
    text = (ROOT / "config/config.yaml").read_text()
    assert "\n  offset: 3.0 " in _defaults.config_yaml(text)
    try:
        field.default = 2.5
        importlib.reload(_defaults)
        assert _defaults.DEFAULTS["fluid"]["offset"] == 2.5
        assert "\n  offset: 2.5 " in _defaults.config_yaml(text)
        assert set(_defaults.stale()) == set(_defaults.GENERATED)  # every generated file says 3.0
    finally:
        field.default = old
        importlib.reload(_defaults)
    assert not _defaults.stale()


@pytest.mark.parametrize("value", [0.05, 1e6, 2.5e-4, 3.8e-3, 2.0e4, 41, True, "far_field", [2.0, 4.0], {2.0: 0.4}])
def test_values_are_written_as_yaml_that_reads_back_as_themselves(value):
    assert yaml.safe_load(_defaults.fmt(value)) == value


def _default(owner, name):
    if dataclasses.is_dataclass(owner):
        return owner.__dataclass_fields__[name].default
    return inspect.signature(owner).parameters[name].default


def test_library_functions_that_take_the_same_setting_share_its_default():
    """Where several library functions take one setting, each default is the table's (they name one
    constant, not a copy)."""
    d = _defaults.DEFAULTS
    fr, inv, fl = d["frames"], d["inverse"], d["fluid"]
    cases = [
        (head_frame, "head_fraction", fr["head_fraction"]),
        (orientation, "head_fraction", fr["head_fraction"]),
        (fictitious, "head_fraction", fr["head_fraction"]),
        (head_frame, "plane", fr["plane"]),
        (fictitious, "plane", fr["plane"]),
        (head_frame, "derivative_scheme", fr["derivative_scheme"]),
        (fictitious, "derivative_scheme", fr["derivative_scheme"]),
        (power, "derivative_scheme", fr["derivative_scheme"]),
        (power_terms, "derivative_scheme", fr["derivative_scheme"]),
        (reduced_fluid_forces, "derivative_scheme", fr["derivative_scheme"]),
        (power, "smoothing", fr["smoothing"]),
        (fictitious, "smoothing", fr["smoothing"]),
        (reconstruct, "n_control", inv["n_control"]),
        (internal_forces, "n_control", inv["n_control"]),
        (reconstruct, "degree", inv["spline_degree"]),
        (internal_forces, "spline_degree", inv["spline_degree"]),
        (internal_forces, "solver", inv["solver"]),
        (internal_forces, "max_fit_condition", d["checks"]["max_fit_condition"]),
        (reconstruct, "max_condition", d["checks"]["max_fit_condition"]),
        (fictitious, "max_smoothing_fraction", d["checks"]["max_smoothing_fraction"]),
        (head_frame, "max_smoothing_fraction", d["checks"]["max_smoothing_fraction"]),
        (clean, "max_smoothing_fraction", d["checks"]["max_smoothing_fraction"]),
        (import_kinematics, "max_smoothing_fraction", d["checks"]["max_smoothing_fraction"]),
        (body_surface, "n_segments", fl["n_segments"]),
        (body_surface, "rings_per_segment", fl["rings_per_segment"]),
        (body_surface, "points_per_ring", fl["points_per_ring"]),
        (IBAMRCase, "surface", SurfaceParameters()),
    ]
    wrong = [(getattr(o, "__name__", o), n, _default(o, n), v) for o, n, v in cases if _default(o, n) != v]
    assert not wrong, wrong
