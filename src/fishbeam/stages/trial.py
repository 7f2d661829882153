"""The trial stage's inputs: kinematics and morphology, each checked on its own and together."""

from __future__ import annotations

from dataclasses import dataclass, fields

from fishbeam.body.kinematics import check_arc_length, check_time_steps, open_kinematics
from fishbeam.body.morphology import check_against_body, open_morphology


@dataclass(frozen=True)
class TrialChecks:
    """Consistency checks of a trial's files (the config's ``checks:``; relative tolerances).

    arc_length_tolerance : the centreline's own length against its ``s`` coordinate
    morphology_extent_tolerance : the morphology's ``s`` range against the body's length
    time_step_tolerance : every time step of the kinematics against their median (a hole or a
        duplicated frame in the record is refused, naming the times)
    """

    arc_length_tolerance: float = 0.05
    morphology_extent_tolerance: float = 0.02
    time_step_tolerance: float = 0.01

    @classmethod
    def from_config(cls, checks: dict) -> "TrialChecks":
        """From the config's ``checks:`` mapping (keys of other checks are ignored)."""
        return cls(**{f.name: float(checks[f.name]) for f in fields(cls) if f.name in checks})


def open_kinematics_checked(path, checks: TrialChecks = TrialChecks()):
    """A trial's kinematics, checked on its own (arc length, uniform time steps)."""
    kin = open_kinematics(path)
    check_arc_length(kin, checks.arc_length_tolerance, str(path))
    check_time_steps(kin, checks.time_step_tolerance, str(path))
    return kin


def open_trial(kinematics_path, morphology_path, checks: TrialChecks = TrialChecks()):
    """A trial's kinematics and morphology, each checked on its own and against each other:
    the centreline's length matches its ``s``, its times are evenly spaced, and the morphology
    spans the same body."""
    kin, morph = open_kinematics_checked(kinematics_path, checks), open_morphology(morphology_path)
    check_against_body(
        morph, float(kin.s.values[-1]), checks.morphology_extent_tolerance, str(morphology_path), str(kinematics_path)
    )
    return kin, morph
