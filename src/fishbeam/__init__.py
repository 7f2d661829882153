"""fishbeam: internal forces and bending moments of swimming fish.

From 3-D kinematics, body morphology and CFD flow fields (IBAMR dumps) to the normal force,
shear force and bending moment along the body, following the method of the Supporting
Information (equations S1-S36 are cited by number in the code that implements them).

Packages follow the pipeline; nothing is re-exported here, so a workflow rule's code hash covers
only the modules its script imports (editing the AMR sampler re-runs no head-frame job).

- ``body``: the fish: ``kinematics`` (kinematics.nc, the centreline between samples),
  ``morphology`` (sections, density), ``frames`` (head frame, fictitious forces
  S13-S15), ``derivatives`` (time derivatives of samples), ``trackers`` (DeepLabCut,
  SLEAP, CSV, NumPy keypoints to kinematics.nc), ``eel3d`` (IBAMR's eel3d example
  from its definitions), ``signals`` (dominant period)
- ``fluid``: the forces of the fluid: ``dataset`` (the fluid_forces.nc contract and its one
  constructor), ``precomputed``, ``reduced_order`` (resistive-force and
  elongated-body theory), ``regrid`` (onto the kinematics' grid and into the head
  frame), and ``fluid.ibamr``: ``reader`` (VisIt dumps, lazily), ``sampler`` (the
  AMR hierarchy in bricks), ``surface`` (offset body surface), ``traction`` (S1-S3,
  grouped per segment), ``controlvolume`` (the force on the body), ``extraction``
  (per dump and chunk), ``gather`` (chunks into fluid_forces.nc), ``flowroute``
  (N, Q, M straight from the flow, for validation)
- ``mechanics``: the beam: ``beam`` (S6, S10-S12, S16, S20-S22, used by both solvers),
  ``splines``, ``inverse`` (section 3), ``power`` (S17-S19), ``uncertainty``
  (bands on N, Q, M), ``forward`` (section 4: backward Euler + scaled Newton)
- ``stages``: one module per workflow stage, each importing only what its stage uses
- ``validation``: the studies of sections 5 and 6, one module each (``beams``, ``offsets``,
  ``comparisons``, ``eel3d``), and ``reference`` (analytic and synthetic problems:
  elastica, modes, swimmer, exact flows, dump writer, bundled larva)
- ``io``: dataset conventions: open, check, save with provenance
- ``units``: unit strings: parsing, checking, conversion to SI; CFD unit systems
- ``plots``: figures from datasets
- ``cli``: the ``fishbeam`` command (inspect-dump, eel3d-inputs, import-kinematics)
"""

__version__ = "0.1.0"
