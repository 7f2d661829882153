"""The library's defaults are the workflow's: a user calling fishbeam from Python with no
arguments gets the numbers `snakemake` gives (config/config.yaml is the one statement of them)."""

import dataclasses
import inspect

import yaml
from conftest import ROOT

from fishbeam.body.plausibility import Plausibility
from fishbeam.adapters.trackers import ImportSettings
from fishbeam.fluid.ibamr.extraction import ControlVolume, GridChecks, IBAMRCase, PressureReference, SurfaceParameters
from fishbeam.fluid.ibamr.surface import body_surface
from fishbeam.fluid.precomputed import precomputed
from fishbeam.fluid.reduced_order import ResistiveCoefficients
from fishbeam.mechanics.inverse import reconstruct
from fishbeam.mechanics.uncertainty import TrackingNoise
from fishbeam.stages import fluid as fluid_stage
from fishbeam.stages import frames as frames_stage
from fishbeam.stages import inverse as inverse_stage
from fishbeam.stages import power as power_stage
from fishbeam.stages.trial import TrialChecks
from fishbeam.validation.reference.swimmer import SwimmerParameters

CONFIG = yaml.safe_load((ROOT / "config/config.yaml").read_text())


def defaults(obj):
    """Parameter name -> default of a function, or field name -> default of a dataclass."""
    if dataclasses.is_dataclass(obj):
        return {f.name: f.default for f in dataclasses.fields(obj) if f.default is not dataclasses.MISSING}
    return {k: p.default for k, p in inspect.signature(obj).parameters.items() if p.default is not p.empty}


def same(lib: dict, cfg: dict, names=None):
    """The entries of ``lib`` named in ``names`` (lib name -> config name; all of cfg's keys by
    default) equal the config's."""
    names = names or {k: k for k in cfg}
    wrong = {a: (lib.get(a, "<none>"), cfg[b]) for a, b in names.items() if lib.get(a, "<none>") != cfg[b]}
    assert not wrong, f"library default != config (library, config): {wrong}"


def test_fluid_extraction_defaults_are_the_config():
    f = CONFIG["fluid"]
    surface = {k: f[k] for k in ("offset", "offset_unit", "n_segments", "rings_per_segment", "points_per_ring")}
    same(defaults(SurfaceParameters), surface)
    same(defaults(body_surface), surface, {k: k for k in ("n_segments", "rings_per_segment", "points_per_ring")})
    cv = f["control_volume"]
    same(defaults(ControlVolume), cv)
    assert PressureReference().kind == f["pressure_reference"]
    case = defaults(IBAMRCase)
    same(case, {"pressure": f["pressure_variable"], "velocity": f["velocity_variable"]})
    assert case["surface"] == SurfaceParameters() and case["control"] == ControlVolume()
    assert case["pressure_reference"] == PressureReference() and case["checks"] == GridChecks()


def test_acceptance_checks_are_the_config():
    c = CONFIG["checks"]
    own = [k.name for k in dataclasses.fields(TrialChecks) if k.name != "plausible"]
    same(defaults(TrialChecks), c, {k: k for k in own})
    assert TrialChecks().plausible == Plausibility()
    lists = {k: list(v) if isinstance(v, tuple) else v for k, v in defaults(Plausibility).items()}
    same(lists, c, {k.name: k.name for k in dataclasses.fields(Plausibility)})
    same(defaults(fluid_stage.fluid_forces), c, {"max_interior_misfit": "max_interior_misfit"})
    same(defaults(inverse_stage.internal_forces), c, {"max_fit_condition": "max_fit_condition"})
    same(defaults(frames_stage.fictitious), c, {"max_smoothing_fraction": "max_smoothing_fraction"})
    same(defaults(GridChecks), c, {k.name: k.name for k in dataclasses.fields(GridChecks)})
    tol = {"coverage_tolerance": c["fluid_coverage_tolerance"]}
    same(defaults(precomputed), tol)
    same(defaults(fluid_stage.fluid_forces), tol)


def test_frames_inverse_and_power_defaults_are_the_config():
    fr, inv = CONFIG["frames"], CONFIG["inverse"]
    same(defaults(frames_stage.fictitious), fr)
    same(defaults(power_stage.power), fr, {"derivative_scheme": "derivative_scheme", "smoothing": "smoothing"})
    same(defaults(fluid_stage.fluid_forces), fr, {"derivative_scheme": "derivative_scheme"})
    same(defaults(inverse_stage.internal_forces), inv)
    same(
        defaults(reconstruct),
        inv,
        {"n_control": "n_control", "degree": "spline_degree", "fixed_ends": "fixed_ends", "solver": "solver"},
    )


def test_reduced_order_defaults_are_the_config():
    r = CONFIG["reduced_order"]
    same(
        defaults(ResistiveCoefficients), r, {"model": "resistive_model", **{k: k for k in r if k != "resistive_model"}}
    )


def test_tracker_import_and_uncertainty_defaults_are_the_config():
    lib = {k: list(v) if isinstance(v, tuple) else v for k, v in defaults(ImportSettings).items()}
    same(lib, CONFIG["import_kinematics"])
    t = CONFIG["uncertainty"]["tracking"]
    same(defaults(TrackingNoise), t, {"keypoints": "keypoints", "correlation_time": "correlation_time"})
    assert list(defaults(TrackingNoise)["components"]) == t["components"]


def test_reference_swimmer_defaults_are_the_config():
    sw = CONFIG["validation"]["swimmer"]
    same(defaults(SwimmerParameters), sw, {k: k for k in sw if k not in ("derivative_scheme", "bars_percent")})
