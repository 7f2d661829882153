"""fishbeam: internal forces and bending moments of swimming fish.

From 3-D kinematics, body morphology and CFD flow fields (IBAMR dumps) to the normal force,
shear force and bending moment along the body, following the method of the Supporting
Information (equations S1-S36 are cited by number in the code that implements them).

Modules, each with one responsibility:

``io``          dataset conventions: open, check, save with provenance
``morphology``  cross-section area, second moment, density
``beam``        the beam equations S6, S10-S12, S16, S20-S22 (used by both solvers)
``forward``     backward Euler + scaled Newton-Raphson on ``beam`` (section 4)
``frames``      head frame, its motion, fictitious forces S13-S15
``splines``     control-point spline bases
``inverse``     fit of N, Q, M to the balances (section 3)
``power``       S17-S19
``ibamr``       reading IBAMR VisIt dumps, lazily
``amr``         sampling an AMR hierarchy: finest covering patch, interpolation, gradients
``surface``     offset body surface from centreline and sections
``traction``    S1-S3 on faces and grouping into forces per unit length
``reference``   analytic and synthetic problems (elastica, modes, swimmer, exact flows, dump writer)
``plots``       figures from datasets
``cli``         the ``fishbeam`` command
"""

__version__ = "0.1.0"
