"""Adapters of outside formats into fishbeam's files: what other programs write, read as they
write it, and turned into ``kinematics.nc`` and ``morphology.nc``.

- ``tracker_files``: tracker files (DeepLabCut, SLEAP, CSV, NumPy) read as their programs write them
- ``trackers``: their keypoints to kinematics.nc: cleaned, gaps filled, a midline resampled
- ``eel3d``: kinematics and morphology of IBAMR's eel3d example from its definitions and tables
  (``eel3d_definition``: the example's closed-form body; ``eel3d_files``: the run's tables)

They sit above :mod:`fishbeam.body` and :mod:`fishbeam.fluid` (eel3d reads a dump's grid) and
below everything that uses them (the command line, the workflow's import rules, validation).
Nothing is imported here.
"""
