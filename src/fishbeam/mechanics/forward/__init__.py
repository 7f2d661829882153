"""Forward simulation of the Hookean large-deformation beam (spec section 4).

Discretisation (finite volumes on a staggered grid, second order in space):

* ``n`` nodes at ``s_j = j ds`` carry the centreline displacement (xi, eta), its velocity and
  acceleration and the bending moment ``M``;
* the ``n - 1`` segments between them carry the section angle ``theta`` (S6 / S32), the normal
  force ``N`` (S20, S22 / S30) and the shear force ``Q``;
* the force balance S10-S11 holds on each node's control volume (half a segment at the ends)
  with the internal force ``F(N, Q, theta)`` as the flux between volumes; the moment balance
  S12 on each segment; ``M = -Y I dtheta/ds + M_muscle`` (S21 / S31) at the nodes.

Per node 10 unknowns (the last node has no segment: 10 n - 3 in all) and as many residuals:
4 backward-Euler relations (S23, S24), 3 balances, 3 constitutive/kinematic relations. The
system is scaled as in S25-S32 and solved by Newton-Raphson (S33) each time step.

Modules: :mod:`.model` (the discrete beam, its boundary conditions as objects, loads and state),
:mod:`.residual` (unknown layout, S25 scaling and the residuals, all from :mod:`fishbeam.mechanics.beam`),
:mod:`.newton` (the full system's Jacobians and Newton step policy), :mod:`.condensed` (the same
step reduced to positions and normal forces), :mod:`.driver` (time stepping, energies and the
output dataset).

Three solvers of the same equations (``simulate(..., jacobian=...)``):

- ``"reduced"`` (default): velocity, acceleration, angle, bending moment and shear force are
  eliminated explicitly, Newton runs on positions and normal forces (3 unknowns per node), with a
  banded finite-difference Jacobian over 13 column groups, reused while Newton contracts well;
- ``"fast"``: the full 10-unknown system, banded Jacobian over 30 column groups (LAPACK gbtrf);
- ``"method"``: the full system with every variable perturbed in turn and a dense solve, as the
  method did.

A fourth-order discretisation of the same equations, :mod:`.hermite` (cubic Hermite elements,
the kinematics of an ANCF cable, the whole time loop compiled by numba), is imported from its
module (``from fishbeam.mechanics.forward.hermite import integrate_hermite``) so that the finite
volumes do not load numba; :mod:`.quadrature` integrates its balances from the free end. Its
modules: :mod:`.hermite_model` (elements, quadrature, loads, state), :mod:`.hermite_assembly`
(residual and tangent), :mod:`.hermite_band` (the banded solve), :mod:`.hermite_kernel` (the
compiled time loop) and :mod:`.hermite` (the driver and the output dataset).

``benchmarks/forward.py`` measures them against each other and against Exudyn and PyElastica.
"""

from fishbeam.mechanics.forward.condensed import CondensedStepper
from fishbeam.mechanics.forward.driver import energies, final_state, node_fields, simulate
from fishbeam.mechanics.forward.model import (
    CLAMPED,
    FREE,
    BeamModel,
    Clamped,
    EndCondition,
    Free,
    LoadFunction,
    Loads,
    State,
)
from fishbeam.mechanics.forward.newton import BandedJacobian, ConvergenceError, Stepper
from fishbeam.mechanics.forward.residual import Layout

__all__ = [
    "BeamModel",
    "Loads",
    "State",
    "LoadFunction",
    "EndCondition",
    "Free",
    "Clamped",
    "FREE",
    "CLAMPED",
    "Layout",
    "BandedJacobian",
    "Stepper",
    "CondensedStepper",
    "ConvergenceError",
    "simulate",
    "node_fields",
    "energies",
    "final_state",
]
