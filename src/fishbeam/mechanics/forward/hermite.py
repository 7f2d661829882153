"""A fourth-order discretisation of the same beam: Hermite finite elements (ANCF-cable-like).

The finite-volume model of :mod:`.model` is the method's (second order in space). This module
discretises the same continuum, the Hookean large-deformation beam of S10-S12 and S20-S22 with
backward Euler in time (S23-S24), by Galerkin finite elements:

* the centreline ``r(s) = (x, y)`` is a cubic Hermite polynomial on each of ``n_elements``
  equal elements; every node carries its position and the tangent ``r'`` (4 unknowns: x, y,
  x', y'), so ``r`` and ``theta`` are continuous along the body. This is the kinematics of
  the ANCF cable element (Exudyn's ``ObjectANCFCable2D``) that the peer benchmark runs;
* the balances S10-S12 hold in their weak form: for every virtual displacement ``dr``,

      int rho A r_tt . dr + (-N) d(eps) + (-M) d(theta') + (rho I theta_tt - m) d(theta) ds
          = int f . dr ds + P . dr(l),

  with ``eps`` (S22), ``N`` (S20), ``M = -Y I theta' + M_muscle`` (S21), ``theta`` (S6/S32)
  taken from :mod:`fishbeam.mechanics.beam` (compiled by numba), so the finite volumes and the
  elements share the beam's equations; integrating S10-S12 by parts against ``dr`` gives this
  form, with the free-end conditions N = Q = M = 0 as its natural boundary conditions;
* backward Euler: ``v = (q - q_old) / dt``, ``a = (v - v_old) / dt`` for the nodal unknowns,
  and the same two relations for the section angle at the quadrature points (rotary inertia);
* Newton-Raphson (S33) on the nodal unknowns with the exact tangent, solved by banded
  elimination (bandwidth 7); converged when the update of the unknowns scaled as in S25
  (positions over the element length, slopes as they are) is below ``tol``. The whole time
  loop runs in one compiled kernel (numba).

Axial strain is integrated with 2 Gauss points per element and the bending, inertia and load
terms with 3 (``axial_points``, ``bending_points``): the 2-point rule removes the membrane
locking of the thin beam (it is the "reduced integration" of Exudyn's set-up C). Nodal
positions converge at fourth order (measured on the cantilever: ``fishbeam.validation.beams``).

The boundary condition at s = 0 is the same object as in the finite-volume model
(:class:`.model.Free`, :class:`.model.Clamped`): :meth:`EndCondition.held_dofs` says which of
node 0's unknowns it holds. Loads are sums of products of a time factor and a profile along the
body (:class:`SeparableLoads`): that covers the method's protocols (the cantilever's ramp,
S34-S36) and lets the time loop run without returning to Python.
"""

from __future__ import annotations

import functools
import os
import tempfile
from dataclasses import dataclass
from typing import Callable

import numpy as np
import xarray as xr

from fishbeam.io import attrs
from fishbeam.mechanics import beam
from fishbeam.mechanics.forward.hermite_assembly import assemble
from fishbeam.mechanics.forward.hermite_band import band_back, band_factor
from fishbeam.mechanics.forward.hermite_kernel import time_loop
from fishbeam.mechanics.forward.hermite_model import (
    KB,
    Elements,
    HermiteBeam,
    HermiteState,
    LoadTerm,
    SeparableLoads,
    gauss_rule,
    profile_values,
    shape_functions,
)
from fishbeam.mechanics.forward.model import FREE
from fishbeam.mechanics.forward.newton import ConvergenceError
from fishbeam.mechanics.forward.quadrature import TailIntegral

__all__ = [
    "KB",
    "HermiteBeam",
    "HermiteState",
    "LoadTerm",
    "SeparableLoads",
    "HermiteRun",
    "assemble",
    "band_back",
    "band_factor",
    "balance_internal_forces",
    "hermite_dataset",
    "integrate_hermite",
    "simulate_hermite",
]

# --------------------------------------------------------------------------------------------
# the driver

_WARM = False


def _warm_kernel():
    """Compile the kernel, or load it from numba's cache, once per process, holding a lock
    that other processes wait on: numba's compilation takes half a minute here (once per
    checkout; later processes load its cache in under a second), and two workflow jobs that
    start together would otherwise both compile it. One tiny run gives every later call the
    same compiled code (the kernel's types do not depend on the problem's size)."""
    global _WARM
    if _WARM:
        return
    lock = os.path.join(tempfile.gettempdir(), f"fishbeam-hermite-{os.getuid() if hasattr(os, 'getuid') else 0}.lock")
    with open(lock, "a") as fh:
        try:
            import fcntl

            fcntl.flock(fh, fcntl.LOCK_EX)
        except ImportError:  # not POSIX: no lock, at worst a second compilation
            pass
        model = HermiteBeam(1.0, 1, start=FREE)
        loads = SeparableLoads((LoadTerm(np.ones_like, tip_force=(0.0, 1e-3)),))
        _WARM = True
        integrate_hermite(model, loads, 1.0, 1.0)


@functools.lru_cache(maxsize=16)
def _element_data(model: HermiteBeam):
    """What the kernel knows of the elements (:data:`~fishbeam.mechanics.forward.hermite_model.Elements`):
    shape functions on both rules, weights [m], section properties at the points, mass blocks."""
    h = model.h
    xa, wa = gauss_rule(model.axial_points)
    xb, wb = gauss_rule(model.bending_points)
    _, dSa, _ = shape_functions(xa, h)
    Sb, dSb, d2Sb = shape_functions(xb, h)
    sa, _ = model.points("axial")
    sb, _ = model.points("bending")
    return Elements(
        h=float(h),
        dS_axial=np.ascontiguousarray(dSa),
        w_axial=wa * h,
        S_bending=np.ascontiguousarray(Sb),
        dS_bending=np.ascontiguousarray(dSb),
        d2S_bending=np.ascontiguousarray(d2Sb),
        w_bending=wb * h,
        YA=profile_values(model.YA, sa),
        YI=profile_values(model.YI, sb),
        rho_I=profile_values(model.rho_I, sb),
        mass=model.mass_blocks(),
    )


@dataclass(kw_only=True)
class HermiteRun:
    """What :func:`integrate_hermite` returns: the saved records and the final state.

    Records over the saved steps: ``step`` (index from the start), nodal unknowns ``q``, their
    velocity ``v`` and acceleration ``a`` (n_saved, n_dofs), angular velocity at the bending
    points ``omega``, ``work`` of the loads since the start, ``kinetic`` and ``elastic`` energy.
    """

    model: HermiteBeam
    loads: SeparableLoads
    t_start: float
    dt: float
    step: np.ndarray
    q: np.ndarray
    v: np.ndarray
    a: np.ndarray
    omega: np.ndarray
    work: np.ndarray
    kinetic: np.ndarray
    elastic: np.ndarray
    final: HermiteState
    newton_iterations: int
    cpu_seconds: float

    @property
    def time(self) -> np.ndarray:
        return self.t_start + self.dt * self.step


def integrate_hermite(
    model: HermiteBeam,
    loads: SeparableLoads,
    t_end: float,
    dt: float,
    initial: HermiteState | None = None,
    save_every: int = 1,
    *,
    t_start: float = 0.0,
    tol: float = 1e-10,
    max_iter: int = 30,
    progress: Callable[[str], None] | None = None,
) -> HermiteRun:
    """Integrate the beam in Hermite elements from ``t_start`` to ``t_end`` (backward Euler).

    Parameters
    ----------
    model : HermiteBeam
    loads : SeparableLoads
    t_end, dt : end time and time step [s]
    initial : HermiteState, optional (default: at rest, straight)
    save_every : store every this many steps (the first and last always)
    tol : Newton's tolerance on the S25-scaled update (and on the error estimated after it)
    max_iter : Newton iterations per step before :class:`ConvergenceError`
    progress : called with a one-line message about every 5 % of the run

    Returns
    -------
    HermiteRun; :func:`hermite_dataset` makes the fields along the body from it.
    """
    import time as _time

    _warm_kernel()
    n_steps = int(round((t_end - t_start) / dt))
    if n_steps < 1:
        raise ValueError(f"t_end - t_start = {t_end - t_start} s is shorter than one step of {dt} s")
    st = initial if initial is not None else HermiteState.at_rest(model)
    elem = _element_data(model)
    sb, _ = model.points("bending")
    f, m, mu, tip = loads.profiles(sb)
    factors = loads.factors(t_start + dt * np.arange(1, n_steps + 1))
    held = model.held()
    scale = np.tile([1.0 / model.h, 1.0 / model.h, 1.0, 1.0], model.n_elements + 1)
    state = (st.q.astype(float), st.v.astype(float), st.a.astype(float), st.theta, st.omega, st.curvature, 0.0)
    chunks = np.unique(np.linspace(0, n_steps, 21 if progress else 2).astype(int))
    parts, iterations = [], 0
    t0 = _time.process_time()
    for a, b in zip(chunks[:-1], chunks[1:]):
        control = (float(dt), int(save_every), float(tol), int(max_iter), int(a), int(n_steps))
        rec, state, its, status = time_loop(state, elem, (factors[a:b], f, m, mu, tip), control, (held, scale))
        iterations += its
        if status:
            k = a + status
            raise ConvergenceError(
                f"Newton-Raphson did not converge at step {k} (t = {t_start + k * dt:.6g} s) in {max_iter} iterations"
            )
        parts.append(rec)
        if progress is not None:
            its_per_step = iterations / b
            progress(
                f"forward (Hermite): step {b}/{n_steps} t = {t_start + b * dt:.4g} s, "
                f"{its_per_step:.2f} Newton iterations per step"
            )
    cpu = _time.process_time() - t0
    q, v, a, om, energy, step = (np.concatenate([p[k] for p in parts]) for k in range(6))
    work, kin, ela = energy.T
    qf, vf, af, th, omf, ka, _ = state
    final = HermiteState(qf.copy(), vf.copy(), th.copy(), omf.copy(), ka.copy(), af.copy())
    return HermiteRun(
        model=model,
        loads=loads,
        t_start=float(t_start),
        dt=float(dt),
        step=step,
        q=q,
        v=v,
        a=a,
        omega=om,
        work=work,
        kinetic=kin,
        elastic=ela,
        final=final,
        newton_iterations=iterations,
        cpu_seconds=cpu,
    )


def simulate_hermite(model: HermiteBeam, loads: SeparableLoads, t_end: float, dt: float, *, stations=None, **kw):
    """:func:`integrate_hermite` and :func:`hermite_dataset` in one call: (Dataset, final HermiteState)."""
    run = integrate_hermite(model, loads, t_end, dt, **kw)
    return hermite_dataset(run, stations), run.final


def _kinematics(model, B, q, v, a):
    """Position, velocity, acceleration, angle, curvature and theta_tt at the points of basis B."""
    B0, B1, B2, _ = B

    def at(Bk, x):
        # (time, dof) -> (time, point, component) in one matrix product: time and component
        # folded into the columns (a broadcast matmul would make one small product per time)
        x = np.asarray(x, float)
        n_t = x.shape[0]
        cols = x.reshape(n_t, -1, 2).transpose(1, 0, 2).reshape(-1, 2 * n_t)
        return (Bk @ cols).reshape(Bk.shape[0], n_t, 2).transpose(1, 0, 2)

    r1, r2, v1, a1 = at(B1, q), at(B2, q), at(B1, v), at(B1, a)
    xp, yp = r1[..., 0], r1[..., 1]
    G = xp**2 + yp**2
    kappa = (xp * r2[..., 1] - yp * r2[..., 0]) / G
    # theta_t and theta_tt: time derivatives of atan2(y', x') from the nodal velocities and accelerations
    th_t = (xp * v1[..., 1] - yp * v1[..., 0]) / G
    th_tt = (xp * a1[..., 1] - yp * a1[..., 0]) / G - 2 * th_t * (xp * v1[..., 0] + yp * v1[..., 1]) / G
    theta = np.unwrap(beam.section_angle(xp, yp), axis=-1)
    return {"r": at(B0, q), "v": at(B0, v), "a": at(B0, a), "theta": theta, "kappa": kappa, "theta_tt": th_tt, "r1": r1}


def balance_internal_forces(run: HermiteRun, stations, nodes_per_interval: int = 6):
    """N, Q, M (time, station) that balance the run's motion and loads, integrated from the free
    end s = l (F(l) = tip force, M(l) = 0) on ``nodes_per_interval`` Gauss-Lobatto nodes between
    neighbouring stations (:class:`.quadrature.TailIntegral`: exact for the interpolant of degree
    ``nodes_per_interval - 1``, so the quadrature error is far below the elements'):

        F(s) = P + int_s^l (f - rho A r_tt) ds'                (S10-S11)
        N = -(F_x cos theta + F_y sin theta),  Q = F_x sin theta - F_y cos theta
        M(s) = int_s^l (Q + rho I theta_tt - m) ds'            (S12)

    Positions and accelerations of cubic elements converge at fourth order, their second
    derivative (the curvature, and M through S21) only at second and the axial strain of a near
    inextensible beam is the small difference of a length and 1, so these integrals are the
    accurate N, Q and M of the discrete solution. Returns (N, Q, M, M from S21 at the stations).
    """
    model, loads = run.model, run.loads
    s = np.asarray(stations, float)
    edges = np.append(s, model.length) if s[-1] < model.length * (1 - 1e-12) else s
    tail = TailIntegral(edges, nodes_per_interval)
    fine, at = tail.points, tail.at_stations[: s.size]
    k = _kinematics(model, model.basis(fine), run.q, run.v, run.a)
    if run.step.size > 2 and np.all(np.diff(run.step) == 1):
        # every step recorded: theta_tt by backward Euler from the angle's history, as the
        # elements' own rotary inertia and a backward-difference reconstruction take it
        th = np.unwrap(k["theta"], axis=0)
        w = np.diff(th, axis=0) / run.dt
        k["theta_tt"][2:] = np.diff(w, axis=0) / run.dt
    fac = loads.factors(run.time)
    f, m, mu, tip = loads.profiles(fine)
    force = np.einsum("tk,ksc->tsc", fac, f)
    moment = np.einsum("tk,ks->ts", fac, m)
    P = fac @ tip
    rA, rI = profile_values(model.rho_A, fine), profile_values(model.rho_I, fine)
    F = P[:, None, :] + tail(np.moveaxis(force - rA[:, None] * k["a"], -1, 0)).transpose(1, 2, 0)
    c_, s_ = np.cos(k["theta"]), np.sin(k["theta"])
    N = -(F[..., 0] * c_ + F[..., 1] * s_)
    Q = F[..., 0] * s_ - F[..., 1] * c_
    M = tail(Q + rI * k["theta_tt"] - moment)
    mus = np.einsum("tk,ks->ts", fac, mu)
    M_s21 = beam.hookean_bending_moment(profile_values(model.YI, fine), k["kappa"]) + mus
    return N[:, at], Q[:, at], M[:, at], M_s21[:, at]


def hermite_dataset(run: HermiteRun, stations=None) -> xr.Dataset:
    """The fields of a run along the body, over its saved times (the layout of
    :func:`.driver.simulate`'s node fields and energies).

    At the ``stations`` [m] (default: the element nodes): centreline, velocity, acceleration,
    section angle (unwrapped along s from its value in (-pi, pi] at s = 0), curvature, and N, Q,
    M from the balances (:func:`balance_internal_forces`), with M from S21 beside them
    (``bending_moment_constitutive``: their difference is the elements' discretisation error).
    """
    model = run.model
    s = model.nodes if stations is None else np.asarray(stations, float)
    work, kin, ela, times = run.work, run.kinetic, run.elastic, run.time
    k = _kinematics(model, model.basis(s), run.q, run.v, run.a)
    r, vel, acc, theta, kappa = k["r"], k["v"], k["a"], k["theta"], k["kappa"]
    N, Q, M, M_s21 = balance_internal_forces(run, s)
    q = run.q
    comp = ["x", "y"]
    out = xr.Dataset(
        {
            "centreline": (("time", "s", "component"), r, attrs("m", "centreline position", frame="world")),
            "velocity": (("time", "s", "component"), vel, attrs("m s-1", "centreline velocity", frame="world")),
            "acceleration": (("time", "s", "component"), acc, attrs("m s-2", "centreline acceleration", frame="world")),
            "theta": (("time", "s"), theta, attrs("1", "section angle (S6)")),
            "curvature": (("time", "s"), kappa, attrs("m-1", "dtheta/ds")),
            "normal_force": (("time", "s"), N, attrs("N", "normal force N, positive in compression (balances)")),
            "shear_force": (("time", "s"), Q, attrs("N", "shear force Q (balances)")),
            "bending_moment": (("time", "s"), M, attrs("N m", "total bending moment M (elastic + muscle; balances)")),
            "bending_moment_constitutive": (
                ("time", "s"),
                M_s21,
                attrs("N m", "bending moment from the curvature (S21) plus the muscle part"),
            ),
            "kinetic_energy": (("time",), kin, attrs("J", "kinetic energy of the beam")),
            "elastic_energy": (("time",), ela, attrs("J", "elastic energy of the beam")),
            "external_work": (("time",), work, attrs("J", "work done by external loads and muscle since the start")),
            "dofs": (("time", "dof"), q, attrs("1", "nodal unknowns (x, y [m], x', y' [1]) per node")),
        },
        coords={
            "time": ("time", times, attrs("s", "time")),
            "s": ("s", s, attrs("m", "arc length from s = 0")),
            "component": ("component", comp),
        },
    )
    out["dissipated_energy"] = (
        ("time",),
        work - (kin - kin[0]) - (ela - ela[0]),
        attrs("J", "numerical dissipation of backward Euler: work - change of kinetic and elastic energy"),
    )
    out.attrs.update(
        {
            "time_step": run.dt,
            "discretisation": f"hermite cubic, {model.n_elements} elements",
            "boundary_conditions": model.boundary_conditions,
            "newton_iterations": int(run.newton_iterations),
            "axial_points": model.axial_points,
            "bending_points": model.bending_points,
        }
    )
    out.attrs["cpu_seconds"] = run.cpu_seconds  # informative; not deterministic, kept out of saved files by callers
    return out
