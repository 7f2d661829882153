"""The fish: kinematics, morphology, the head frame and its fictitious forces, plausibility.

- ``kinematics``: opening kinematics.nc; the centreline and head frame between samples
- ``morphology``: cross-section area, second moment, density
- ``frames``: head frame, its motion, fictitious forces S13-S15
- ``derivatives``: time derivatives of sampled kinematics
- ``signals``: small signal helpers (dominant period, what a smoothing damps)
- ``plausibility``: bodies, materials and motions a swimming fish can have

Readers of outside formats (tracker files, an IBAMR run's definition) are in
:mod:`fishbeam.adapters`.

Nothing is imported here.
"""
