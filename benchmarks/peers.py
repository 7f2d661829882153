"""The cantilever protocol (method section 5.1) in the peer tools, for benchmarks/forward.py.

Exudyn (ANCF cable, implicit generalised-alpha) and PyElastica (Cosserat rod, explicit position
Verlet) are optional (``pip install -e .[peers]``); :func:`available` says which are installed.
Both runners set up the same steel ruler as :class:`fishbeam.validation.reference.beams.Cantilever`: clamped
at s = 0, a distributed load and a tip force, both downward, ramped by the same half-cosine over
5 s and held 5 s. They return the tip position at the end and the wall time of the solve alone.
"""

from __future__ import annotations

import contextlib
import importlib.util
import io
import time
import warnings

import numpy as np


def available() -> dict:
    return {
        name: importlib.util.find_spec(mod) is not None
        for name, mod in (("exudyn", "exudyn"), ("pyelastica", "elastica"))
    }


def exudyn_cantilever(c, n_elements, dt, spectral_radius, reduced_integration=0):
    """Exudyn 1.13: ``NodePoint2DSlope1`` nodes and ``ObjectANCFCable2D`` elements, the clamp as
    coordinate constraints on node 0's x, y and y', the loads set once per step at the step's
    end time, modified Newton with an absolute tolerance the stiff beam can meet (1e-5: the
    residual stops at round-off, far above the default 1e-10, and the default adaptive step
    would then halve the step silently), fixed step.

    Returns (tip (x, y) [m], wall seconds of SolveDynamic)."""
    import exudyn as exu
    from exudyn.itemInterface import (
        CoordinateConstraint,
        LoadForceVector,
        LoadMassProportional,
        MarkerBodyMass,
        MarkerNodeCoordinate,
        MarkerNodePosition,
        NodePoint2DSlope1,
        NodePointGround,
        ObjectANCFCable2D,
    )

    sc = exu.SystemContainer()
    mbs = sc.AddSystem()
    le = c.length / n_elements
    rho_a = c.density * c.area
    nodes = [mbs.AddNode(NodePoint2DSlope1(referenceCoordinates=[i * le, 0, 1, 0])) for i in range(n_elements + 1)]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DeprecationWarning)
        elements = [
            mbs.AddObject(
                ObjectANCFCable2D(
                    nodeNumbers=[nodes[i], nodes[i + 1]],
                    physicsLength=le,
                    physicsMassPerLength=rho_a,
                    physicsBendingStiffness=c.YI,
                    physicsAxialStiffness=c.youngs_modulus * c.area,
                    useReducedOrderIntegration=reduced_integration,
                )
            )
            for i in range(n_elements)
        ]
    ground = mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=mbs.AddNode(NodePointGround()), coordinate=0))
    for coordinate in (0, 1, 3):  # x, y and the slope's y: clamped
        m = mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=nodes[0], coordinate=coordinate))
        mbs.AddObject(CoordinateConstraint(markerNumbers=[ground, m]))
    # loads start at zero: Exudyn's first residual is evaluated before the first pre-step call
    gravity = [
        mbs.AddLoad(
            LoadMassProportional(markerNumber=mbs.AddMarker(MarkerBodyMass(bodyNumber=e)), loadVector=[0, 0, 0])
        )
        for e in elements
    ]
    tip = mbs.AddLoad(
        LoadForceVector(markerNumber=mbs.AddMarker(MarkerNodePosition(nodeNumber=nodes[-1])), loadVector=[0, 0, 0])
    )

    def pre_step(mbs, t):  # t: the end time of the step about to be solved
        r = c.ramp(t)
        for ld in gravity:
            mbs.SetLoadParameter(ld, "loadVector", [0, -c.distributed_load / rho_a * r, 0])
        mbs.SetLoadParameter(tip, "loadVector", [0, -c.tip_load * r, 0])
        return True

    mbs.SetPreStepUserFunction(pre_step)
    mbs.Assemble()
    s = exu.SimulationSettings()
    ti = s.timeIntegration
    ti.numberOfSteps = int(round(c.duration / dt))
    ti.endTime = c.duration
    ti.generalizedAlpha.spectralRadius = spectral_radius
    ti.adaptiveStep = False
    ti.automaticStepSize = False
    ti.newton.useModifiedNewton = True
    ti.newton.absoluteTolerance = 1e-5
    ti.verboseMode = 0
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DeprecationWarning)
        s.solutionSettings.writeSolutionToFile = False
        s.displayComputationTime = False
        s.displayStatistics = False
    s.linearSolver.solverType = exu.LinearSolverType.EigenSparse if n_elements >= 32 else exu.LinearSolverType.EXUdense
    t0 = time.perf_counter()
    mbs.SolveDynamic(s)
    wall = time.perf_counter() - t0
    p = mbs.GetNodeOutput(nodes[-1], exu.OutputVariableType.Position)
    return np.array(p[:2]), wall


def pyelastica_cantilever(c, n_elements=50, dt=5e-7, t_end=0.01, warm_up=True):
    """PyElastica 1.0: a Cosserat rod with the ruler's mass per length (circular section of the
    same area) and its bending stiffness E I set in the bend matrix, clamped at s = 0, the loads
    as nodal forces, uniform damping, position Verlet at ``dt`` (its explicit step is limited to
    about ds sqrt(rho / E)). Only ``t_end`` of the 10 s protocol is run (the whole would take
    minutes); the first call compiles the numba kernels, so ``warm_up`` runs a few steps first.

    Returns (tip (x, y) [m] at ``t_end``, wall seconds for ``t_end`` of simulated time)."""
    import elastica as ea

    class Rod(ea.BaseSystemCollection, ea.Constraints, ea.Forcing, ea.Damping):
        pass

    class RampedLoads(ea.NoForces):
        def __init__(self, cantilever):
            super().__init__()
            self.c = cantilever

        def apply_forces(self, system, time=0.0):
            r = self.c.ramp(float(time))
            share = system.mass / system.mass.sum()
            system.external_forces[1, :] -= self.c.distributed_load * self.c.length * r * share
            system.external_forces[1, -1] -= self.c.tip_load * r

    def build():
        sim = Rod()
        rod = ea.CosseratRod.straight_rod(
            n_elements,
            np.zeros(3),
            np.array([1.0, 0.0, 0.0]),
            np.array([0.0, 1.0, 0.0]),
            c.length,
            np.sqrt(c.area / np.pi),
            c.density,
            youngs_modulus=c.youngs_modulus,
            shear_modulus=c.youngs_modulus / 2.6,
        )
        rod.bend_matrix[0, 0, :] = c.YI
        rod.bend_matrix[1, 1, :] = c.YI
        sim.append(rod)
        sim.constrain(rod).using(ea.OneEndFixedBC, constrained_position_idx=(0,), constrained_director_idx=(0,))
        sim.add_forcing_to(rod).using(RampedLoads, cantilever=c)
        sim.dampen(rod).using(ea.AnalyticalLinearDamper, uniform_damping_constant=1.0, time_step=dt)
        sim.finalize()
        return sim, rod

    quiet = contextlib.redirect_stdout(io.StringIO())  # integrate() prints the final time
    if warm_up:
        sim, _ = build()
        with quiet:
            ea.integrate(ea.PositionVerlet(), sim, 10 * dt, 10, progress_bar=False)
    sim, rod = build()
    t0 = time.perf_counter()
    with contextlib.redirect_stdout(io.StringIO()):
        ea.integrate(ea.PositionVerlet(), sim, t_end, int(round(t_end / dt)), progress_bar=False)
    wall = time.perf_counter() - t0
    return rod.position_collection[:2, -1].copy(), wall
