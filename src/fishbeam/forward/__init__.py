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
:mod:`.residual` (unknown layout, S25 scaling and the residuals, all from :mod:`fishbeam.beam`),
:mod:`.newton` (the two Jacobians and the Newton step policy), :mod:`.driver` (time stepping,
energies and the output dataset).

Two Jacobians: ``"method"`` perturbs every variable in turn (one-sided finite differences,
``n_var`` residual evaluations) and solves densely, as the method did; ``"fast"`` perturbs
groups of columns that share no residual row (30 evaluations whatever ``n``), stores the banded
result, factorises it (banded LU, LAPACK gbtrf) once and reuses the factorisation while Newton
converges well. Both build exactly the same finite differences.
"""

from .driver import energies, final_state, node_fields, simulate
from .model import CLAMPED, FREE, BeamModel, Clamped, EndCondition, Free, LoadFunction, Loads, State
from .newton import BandedJacobian, ConvergenceError, Stepper
from .residual import Layout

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
    "ConvergenceError",
    "simulate",
    "node_fields",
    "energies",
    "final_state",
]
