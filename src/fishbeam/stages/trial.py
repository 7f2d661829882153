"""The trial stage's inputs: kinematics and morphology, each checked on its own and together."""

from __future__ import annotations

from dataclasses import dataclass, field, fields

from fishbeam.body.kinematics import check_arc_length, check_time_steps, open_kinematics
from fishbeam.body.morphology import check_against_body, open_morphology
from fishbeam.body.plausibility import Plausibility, check_materials, check_morphology, check_motion


@dataclass(frozen=True)
class TrialChecks:
    """Consistency checks of a trial's files (the config's ``checks:``; relative tolerances).

    Attributes
    ----------
    arc_length_tolerance : the centreline's own length against its ``s`` coordinate
    morphology_extent_tolerance : the morphology's ``s`` range against the body's length
    time_step_tolerance : every time step of the kinematics against their median (within it: evenly
        spaced)
    time_step_jump_tolerance : where the steps vary, every step against its neighbours' (a hole or
        a duplicated frame in the record is refused, naming the times; a CFL-limited CFD run's
        smoothly varying steps are accepted)
    """

    arc_length_tolerance: float = 0.05
    morphology_extent_tolerance: float = 0.02
    time_step_tolerance: float = 0.01
    time_step_jump_tolerance: float = 0.25
    plausible: Plausibility = field(default_factory=Plausibility)

    @classmethod
    def from_config(cls, checks: dict) -> "TrialChecks":
        """From the config's ``checks:`` mapping (keys of other checks are ignored)."""
        own = {f.name: float(checks[f.name]) for f in fields(cls) if f.name in checks}
        return cls(**own, plausible=Plausibility.from_config(checks))


def open_kinematics_checked(path, checks: TrialChecks = TrialChecks(), *, nondimensional=False):
    """A trial's kinematics, checked on its own (arc length, time steps, a motion a fish can make:
    :func:`fishbeam.body.plausibility.check_motion`)."""
    kin = open_kinematics(path)
    check_arc_length(kin, checks.arc_length_tolerance, str(path))
    kin.attrs["time_steps"] = check_time_steps(
        kin, checks.time_step_tolerance, str(path), checks.time_step_jump_tolerance
    )
    check_motion(kin, checks.plausible, nondimensional=nondimensional, source=str(path))
    return kin


def open_trial(
    kinematics_path, morphology_path, checks: TrialChecks = TrialChecks(), *, nondimensional=False, fluid=None
):
    """A trial's kinematics and morphology, each checked on its own and against each other:
    the centreline's length matches its ``s``, its times are evenly spaced, its motion is a
    fish's, the morphology spans the same body with sections of a fish's size and a tissue's
    density, and (``fluid``: the trial's fluid density [kg m-3] and viscosity [Pa s], where the
    stage uses them) the fluid is water-like (:mod:`fishbeam.body.plausibility`)."""
    kin = open_kinematics_checked(kinematics_path, checks, nondimensional=nondimensional)
    morph = open_morphology(morphology_path)
    length = float(kin.s.values[-1])
    check_against_body(morph, length, checks.morphology_extent_tolerance, str(morphology_path), str(kinematics_path))
    check_morphology(morph, length, checks.plausible, str(morphology_path))
    density, viscosity = fluid if fluid is not None else (None, None)
    where = f"{morphology_path}" + (" and the manifest's fluid_density, viscosity" if fluid is not None else "")
    check_materials(
        morph.density.values, density, viscosity, checks.plausible, nondimensional=nondimensional, source=where
    )
    return kin, morph
