"""Time stepping (S23-S24 with Newton per step), node fields, energies and the output dataset."""

from __future__ import annotations

import time as _time
from typing import Callable

import numpy as np
import xarray as xr

from fishbeam.io import attrs
from fishbeam.mechanics import beam
from fishbeam.mechanics.forward.condensed import CondensedStepper
from fishbeam.mechanics.forward.model import BeamModel, LoadFunction, State
from fishbeam.mechanics.forward.newton import Stepper


def node_fields(model: BeamModel, st: State) -> dict:
    """Segment quantities carried to the nodes (free ends: N = Q = 0, theta extrapolated; a clamp:
    theta = 0, N and Q extrapolated)."""
    n = model.n

    def to_nodes(a, end0, end1):
        out = np.empty(n)
        out[1:-1] = 0.5 * (a[1:] + a[:-1])
        out[0] = end0 if end0 is not None else 1.5 * a[0] - 0.5 * a[1]
        out[-1] = end1 if end1 is not None else 1.5 * a[-1] - 0.5 * a[-2]
        return out

    theta0, N0, Q0 = model.start.node_values()
    return {
        "theta": to_nodes(st.theta, theta0, None),
        "normal_force": to_nodes(st.N, N0, 0.0),
        "shear_force": to_nodes(st.Q, Q0, 0.0),
        "bending_moment": st.M.copy(),
        "curvature": model.curvature(st.theta),
    }


def energies(model: BeamModel, st: State) -> dict:
    """Kinetic and elastic energy [J] of a discrete state."""
    w = model.node_length
    ds = model.ds
    kinetic = 0.5 * np.sum(model.rho_A * w * np.sum(st.v**2, axis=-1)) + 0.5 * np.sum(
        model.midpoint(model.rho_I) * ds * st.omega**2
    )
    dx = (ds + np.diff(st.xi)) / ds
    dy = np.diff(st.eta) / ds
    elastic = beam.elastic_energy(
        model.midpoint(model.YA), beam.axial_strain(dx, dy), ds, model.YI, model.curvature(st.theta), w
    )
    return {"kinetic": float(kinetic), "elastic": float(elastic)}


def simulate(
    model: BeamModel,
    loads: LoadFunction,
    t_end: float,
    dt: float,
    initial: State | None = None,
    save_every: int = 1,
    *,
    jacobian: str = "reduced",
    t_start: float = 0.0,
    tol: float = 1e-10,
    progress: Callable[[str], None] | None = None,
) -> xr.Dataset:
    """Integrate the beam from ``t_start`` to ``t_end`` with backward Euler (S23-S24).

    Parameters
    ----------
    model : BeamModel
    loads : callable t -> Loads
    t_end, dt : float
        End time and time step [s].
    initial : State, optional
        Initial state (default: at rest, undeformed).
    save_every : int
        Store every this many steps (the first and last are always stored).
    jacobian : {"reduced", "fast", "method"}
        ``"reduced"``: Newton on the node positions only (:mod:`.condensed`, the default);
        ``"fast"``: the full 10-unknown system with the banded grouped Jacobian; ``"method"``:
        the full system with the method's dense Jacobian. All three solve the same equations.
    progress : callable, optional
        Called with a one-line progress message about every 5 % of the run.

    Returns
    -------
    xarray.Dataset
        Node fields over (time, s), the energy budget over time, and the run statistics.
    """
    if jacobian == "reduced":
        stepper = CondensedStepper(model, dt, tol=tol)
    else:
        stepper = Stepper(model, dt, jacobian=jacobian, tol=tol)
    state = initial if initial is not None else State.at_rest(model.n)
    n_steps = int(round((t_end - t_start) / dt))
    if n_steps < 1:
        raise ValueError(f"t_end - t_start = {t_end - t_start} s is shorter than one step of {dt} s")
    records = []
    work = 0.0
    e0 = energies(model, state)
    kappa_prev = model.curvature(state.theta)
    w = model.node_length
    t0 = _time.process_time()

    def record(t, st, work_done):
        fields = node_fields(model, st)
        en = energies(model, st)
        records.append((t, st, fields, en, work_done))

    record(t_start, state, 0.0)
    last_report = -1
    for i in range(1, n_steps + 1):
        t = t_start + i * dt
        ld = loads(t)
        new = stepper.step(state, ld, t, i)
        # work of the external loads over the step, with the implicit (end-of-step) velocities
        kappa = model.curvature(new.theta)
        power = (
            np.sum(np.sum((ld.f * w[:, None] + ld.point_force) * new.v, axis=-1))
            + np.sum(ld.m * new.omega * model.ds)
            + np.sum(ld.muscle_moment * (kappa - kappa_prev) / dt * w)
        )
        work += power * dt
        kappa_prev = kappa
        state = new
        if i % save_every == 0 or i == n_steps:
            record(t, state, work)
        if progress is not None and (20 * i) // n_steps != last_report:
            last_report = (20 * i) // n_steps
            progress(
                f"forward: step {i}/{n_steps} t = {t:.4g} s ({100 * i // n_steps} %), "
                f"{stepper.stats['iterations'] / i:.2f} Newton iterations per step"
            )
    cpu = _time.process_time() - t0
    return _to_dataset(model, records, e0, stepper, dt, cpu, jacobian=jacobian)


def _to_dataset(model, records, e0, stepper, dt, cpu, *, jacobian) -> xr.Dataset:
    times = np.array([r[0] for r in records])
    states = [r[1] for r in records]
    fields = [r[2] for r in records]
    s = model.s
    centre = np.stack([np.stack([s + st.xi, st.eta], axis=-1) for st in states])
    vel = np.stack([st.v for st in states])
    acc = np.stack([st.a for st in states])
    comp = ["x", "y"]

    def stack(key):
        return np.stack([f[key] for f in fields])

    kinetic = np.array([r[3]["kinetic"] for r in records])
    elastic = np.array([r[3]["elastic"] for r in records])
    work = np.array([r[4] for r in records])
    run = xr.Dataset(
        {
            "centreline": (("time", "s", "component"), centre, attrs("m", "centreline position", frame="world")),
            "velocity": (("time", "s", "component"), vel, attrs("m s-1", "centreline velocity", frame="world")),
            "acceleration": (("time", "s", "component"), acc, attrs("m s-2", "centreline acceleration", frame="world")),
            "theta": (("time", "s"), stack("theta"), attrs("1", "section angle (S6)")),
            "curvature": (("time", "s"), stack("curvature"), attrs("m-1", "dtheta/ds")),
            "normal_force": (
                ("time", "s"),
                stack("normal_force"),
                attrs("N", "normal force N, positive in compression"),
            ),
            "shear_force": (("time", "s"), stack("shear_force"), attrs("N", "shear force Q")),
            "bending_moment": (
                ("time", "s"),
                stack("bending_moment"),
                attrs("N m", "total bending moment M (elastic + muscle)"),
            ),
            "kinetic_energy": (("time",), kinetic, attrs("J", "kinetic energy of the beam")),
            "elastic_energy": (("time",), elastic, attrs("J", "elastic energy of the beam")),
            "external_work": (("time",), work, attrs("J", "work done by external loads and muscle since the start")),
            "theta_segment": (
                ("time", "s_segment"),
                np.stack([st.theta for st in states]),
                attrs("1", "segment angle"),
            ),
            "normal_force_segment": (
                ("time", "s_segment"),
                np.stack([st.N for st in states]),
                attrs("N", "segment normal force"),
            ),
            "shear_force_segment": (
                ("time", "s_segment"),
                np.stack([st.Q for st in states]),
                attrs("N", "segment shear force"),
            ),
            "angular_velocity_segment": (
                ("time", "s_segment"),
                np.stack([st.omega for st in states]),
                attrs("s-1", "segment angular velocity"),
            ),
        },
        coords={
            "time": ("time", times, attrs("s", "time")),
            "s": ("s", s, attrs("m", "arc length from s = 0")),
            "s_segment": ("s_segment", model.midpoint(s), attrs("m", "arc length of segment centres")),
            "component": ("component", comp),
        },
    )
    run["dissipated_energy"] = (
        ("time",),
        work - (kinetic - e0["kinetic"]) - (elastic - e0["elastic"]),
        attrs("J", "numerical dissipation of backward Euler: work - change of kinetic and elastic energy"),
    )
    run.attrs.update(
        {
            "time_step": dt,
            "jacobian": jacobian,
            "boundary_conditions": model.boundary_conditions,
            "newton_iterations": int(stepper.stats["iterations"]),
            "residual_evaluations": int(stepper.stats["residual_evaluations"]),
            "jacobian_evaluations": int(stepper.stats["jacobians"]),
        }
    )
    run.attrs["cpu_seconds"] = float(cpu)  # informative; not deterministic, kept out of saved files by callers
    return run


def final_state(run: xr.Dataset, model: BeamModel) -> State:
    """The State at the last time of a :func:`simulate` result, to continue a run from it."""
    last = run.isel(time=-1)
    c = last.centreline.values
    return State(
        xi=c[:, 0] - model.s,
        eta=c[:, 1].copy(),
        v=last.velocity.values.copy(),
        a=last.acceleration.values.copy(),
        M=last.bending_moment.values.copy(),
        theta=last.theta_segment.values.copy(),
        N=last.normal_force_segment.values.copy(),
        Q=last.shear_force_segment.values.copy(),
        omega=last.angular_velocity_segment.values.copy(),
    )
