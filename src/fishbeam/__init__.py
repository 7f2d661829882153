"""fishbeam: internal forces and bending moments of swimming fish.

From 3-D kinematics, body morphology and CFD flow fields (IBAMR dumps) to the normal force,
shear force and bending moment along the body, following the method of the Supporting
Information (equations S1-S36 are cited by number in the code that implements them).

Modules, each with one responsibility:

``io``          dataset conventions: open, check, save with provenance
``units``       unit strings: parsing, checking, conversion to SI; CFD unit systems
``kinematics``  opening kinematics.nc; the centreline and head frame between samples
``morphology``  cross-section area, second moment, density
``beam``        the beam equations S6, S10-S12, S16, S20-S22 (used by both solvers)
``forward``     backward Euler + scaled Newton-Raphson on ``beam`` (section 4)
``frames``      head frame, its motion, fictitious forces S13-S15
``splines``     control-point spline bases
``inverse``     fit of N, Q, M to the balances (section 3)
``power``       S17-S19
``derivatives`` time derivatives of sampled kinematics
``signals``     small signal helpers (dominant period)
``ibamr``       reading IBAMR VisIt dumps, lazily
``amr``         sampling an AMR hierarchy in bricks: finest covering level, interpolation, gradients
``surface``     offset body surface from centreline and sections
``traction``    S1-S3 on faces and grouping into forces per unit length
``controlvolume`` forces on the body: momentum flux, enclosed and body momentum, rates
``fluidforces`` the IBAMR fluid source, per dump and per chunk of dumps
``fluid``       the fluid_forces.nc contract, its one constructor and the sources side by side
``reduced``     reduced-order fluid forces: resistive-force and elongated-body theory
``loads``       fluid forces on the kinematics' grid and into the head frame
``eel3d``       kinematics and morphology of IBAMR's eel3d example from its definitions
``stages``      one module per workflow stage (trial, frames, ibamr, fluid, inverse, power),
                each importing only what its stage uses
``validation``  the validation studies (sections 5 and 6)
``reference``   analytic and synthetic problems (elastica, modes, swimmer, exact flows, dump writer)
``plots``       figures from datasets
``trackers``    tracker keypoints (DeepLabCut, SLEAP, CSV, NumPy) to kinematics.nc
``uncertainty`` uncertainty bands on N, Q and M (tracking noise, surface offset, spline basis)
``cli``         the ``fishbeam`` command (inspect-dump, eel3d-inputs, import-kinematics)
"""

__version__ = "0.1.0"
