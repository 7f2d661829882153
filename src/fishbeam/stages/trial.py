"""The trial stage's inputs: kinematics and morphology, each checked on its own and together."""

from __future__ import annotations

from ..kinematics import check_arc_length, open_kinematics
from ..morphology import check_against_body, open_morphology


def open_trial(kinematics_path, morphology_path, arc_length_tolerance=0.05, extent_tolerance=0.02):
    """A trial's kinematics and morphology, each checked on its own and against each other:
    the centreline's length matches its ``s``, and the morphology spans the same body."""
    kin, morph = open_kinematics(kinematics_path), open_morphology(morphology_path)
    check_arc_length(kin, arc_length_tolerance, str(kinematics_path))
    check_against_body(morph, float(kin.s.values[-1]), extent_tolerance, str(morphology_path), str(kinematics_path))
    return kin, morph
