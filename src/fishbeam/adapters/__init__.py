"""Adapters of outside formats into fishbeam's files: what other programs write, read as they
write it, and turned into ``kinematics.nc`` and ``morphology.nc``.

- ``trackers``: tracker keypoints (DeepLabCut, SLEAP, CSV, NumPy) to kinematics.nc
- ``eel3d``: kinematics and morphology of IBAMR's eel3d example from its definitions and tables

They sit above :mod:`fishbeam.body` and :mod:`fishbeam.fluid` (eel3d reads a dump's grid) and
below everything that uses them (the command line, the workflow's import rules, validation).
Nothing is imported here.
"""
