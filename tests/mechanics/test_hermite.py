"""The fourth-order Hermite discretisation (fishbeam.mechanics.forward.hermite): its tangent, its
banded solver, the compiled kernel against the same code interpreted, and its answers against
Euler-Bernoulli theory, the elastica, conservation of momentum and the finite volumes."""

import json
import os
import subprocess
import sys

import numpy as np
import pytest

from fishbeam.mechanics.forward import CLAMPED, FREE, simulate
from fishbeam.mechanics.forward import hermite as H
from fishbeam.mechanics.forward.newton import ConvergenceError
from fishbeam.validation.reference.beams import Cantilever


def _band_to_dense(J):
    n = J.shape[0]
    D = np.zeros((n, n))
    for i in range(n):
        for c in range(2 * H.KB + 1):
            j = i + c - H.KB
            if 0 <= j < n:
                D[i, j] = J[i, c]
    return D


def _random_step(model, rng):
    n = model.n_dofs
    shape = (model.n_elements, model.bending_points)
    th0 = 0.1 * rng.standard_normal(shape)
    step = (model.reference_dofs(), 0.1 * rng.standard_normal(n), th0, rng.standard_normal(shape))
    step = step + (np.cos(th0), np.sin(th0), 0.05)
    sb, _ = model.points("bending")
    loads = (
        rng.standard_normal(sb.shape + (2,)),
        rng.standard_normal(sb.shape),
        0.01 * rng.standard_normal(sb.shape),
        np.array([0.1, -0.2]),
    )
    return step, loads


def test_tangent_is_the_derivative_of_the_residual():
    """Every term (inertia, axial, bending with a muscle moment, rotary inertia, distributed
    moment and force) in a random bent, stretched state: the assembled tangent against central
    differences of the residual."""
    rng = np.random.default_rng(1)
    model = H.HermiteBeam(0.3, 3, 0.2, 1e-4, 50.0, 0.3)
    elem = H._element_data(model)
    n = model.n_dofs
    q = model.reference_dofs() + 0.02 * rng.standard_normal(n)
    step, loads = _random_step(model, rng)
    R, J = np.empty(n), np.empty((n, 3 * H.KB + 1))
    H.assemble(q, step, loads, elem, (R, J), True)
    dense = _band_to_dense(J)
    fd = np.empty((n, n))
    for j in range(n):
        rp, rm = np.empty(n), np.empty(n)
        e = np.zeros(n)
        e[j] = 1e-7
        H.assemble(q + e, step, loads, elem, (rp, J), False)
        H.assemble(q - e, step, loads, elem, (rm, J), False)
        fd[:, j] = (rp - rm) / 2e-7
    # against the largest entry, and column by column (the slope unknowns' entries are orders of
    # magnitude below the positions'; central differences of step 1e-7 are good to ~1e-7 there)
    assert np.abs(dense - fd).max() < 1e-9 * np.abs(fd).max()
    assert (np.abs(dense - fd).max(axis=0) < 1e-5 * np.abs(fd).max(axis=0)).all()


def test_band_solver_matches_a_dense_solve():
    """A banded matrix with a zero and tiny diagonal entries (not solvable without pivoting)
    and an indefinite symmetric one."""
    rng = np.random.default_rng(2)
    n = 40
    near = np.abs(np.subtract.outer(np.arange(n), np.arange(n))) <= H.KB
    general = np.where(near, rng.standard_normal((n, n)), 0.0)
    general[np.diag_indices(n)] = 1e-12
    general[0, 0] = 0.0
    sym = np.where(near, rng.standard_normal((n, n)), 0.0)
    for A in (general, sym + sym.T):
        band = np.zeros((n, 3 * H.KB + 1))
        for i in range(n):
            for j in range(max(0, i - H.KB), min(n, i + H.KB + 1)):
                band[i, j - i + H.KB] = A[i, j]
        b = rng.standard_normal(n)
        perm = np.empty(n, np.int64)
        H.band_factor(band, perm)
        x = np.empty(n)
        H.band_back(band, perm, b.copy(), x)
        assert np.allclose(x, np.linalg.solve(A, b), rtol=1e-9, atol=1e-12)


_SMALL_RUN = """
import json, sys
import numpy as np
from fishbeam.validation.reference.beams import Cantilever
from fishbeam.mechanics.forward.hermite import integrate_hermite
c = Cantilever()
run = integrate_hermite(c.hermite_model(2), c.separable_loads(), 1.0, 0.05, save_every=5)
json.dump({"q": run.q.tolist(), "work": run.work.tolist(), "iterations": run.newton_iterations}, sys.stdout)
"""


def test_compiled_kernel_equals_the_same_code_interpreted():
    """numba off (NUMBA_DISABLE_JIT: the kernel's Python source runs as written) and on give
    the same run, so the compiled path is the code that is read."""
    out = {}
    for jit in ("0", "1"):
        env = {**os.environ, "NUMBA_DISABLE_JIT": "1" if jit == "0" else "0"}
        r = subprocess.run([sys.executable, "-c", _SMALL_RUN], capture_output=True, text=True, env=env, check=True)
        out[jit] = json.loads(r.stdout)
    assert out["0"]["iterations"] == out["1"]["iterations"]
    assert np.allclose(out["0"]["q"], out["1"]["q"], rtol=1e-12, atol=1e-15)
    assert np.allclose(out["0"]["work"], out["1"]["work"], rtol=1e-9, atol=1e-15)


def _static_tip(model, loads, t_end=6.0, dt=0.05):
    run = H.integrate_hermite(model, loads, t_end, dt, save_every=10**6)
    return run.q[-1, -4:-2]


def test_small_loads_give_euler_bernoulli_deflection_at_the_nodes():
    """Cubic elements hold the exact Euler-Bernoulli deflection at their nodes for a tip force
    and a uniform load (q l^4 / 8 EI + P l^3 / 3 EI); loads a millionth of the ruler's keep the
    geometric non-linearity (relative deflection^2) below 1e-9."""
    c = Cantilever(tip_load=3.92e-6, distributed_load=1.85e-6)
    tip = _static_tip(c.hermite_model(2), c.separable_loads())
    L, EI = c.length, c.YI
    expected = -(c.distributed_load * L**4 / (8 * EI) + c.tip_load * L**3 / (3 * EI))
    assert tip[1] == pytest.approx(expected, rel=1e-6)


def test_cantilever_converges_at_fourth_order_to_the_elastica():
    c = Cantilever()
    el = c.elastica()["tip"]
    ne = np.array([2, 3, 4, 6])
    err = np.array([np.hypot(*(_static_tip(c.hermite_model(n), c.separable_loads(), c.duration) - el)) for n in ne])
    err /= c.length
    order = -np.polyfit(np.log(ne), np.log(err), 1)[0]
    assert order >= 3.5, (order, err)
    assert err[-1] < 1e-5  # 0.001 % of the length with 6 elements


def test_full_integration_locks_and_reduced_does_not():
    """The 3-point axial rule stiffens the thin ruler (membrane locking); the 2-point rule is
    the reason four elements suffice."""
    c = Cantilever()
    el = c.elastica()["tip"]
    errs = {
        k: np.hypot(*(_static_tip(c.hermite_model(4, axial_points=k), c.separable_loads(), c.duration) - el))
        for k in (2, 3)
    }
    assert errs[3] > 50 * errs[2]


def test_free_beam_driven_from_inside_keeps_its_momentum():
    """A free-free beam driven only by its muscle moment: no net external force, so the linear
    momentum of the consistent mass stays zero and the centre of mass stays put; backward Euler
    only removes energy (work - change of energy >= 0)."""
    model = H.HermiteBeam(0.01, 6, 0.05, 1e-9, 100.0, 2e-6, start=FREE)
    w = 2 * np.pi * 20.0
    loads = H.SeparableLoads(
        (H.LoadTerm(lambda t: np.sin(w * t), muscle_moment=lambda s: 2e-6 * np.sin(np.pi * s / 0.01) ** 2),)
    )
    ds, _ = H.simulate_hermite(model, loads, 0.1, 1e-3, save_every=10)
    node = ds.dofs.values.reshape(ds.time.size, -1, 2, 2)  # (time, node, value|slope, x|y)
    h = model.h  # int of a cubic Hermite element: h/2 (r0 + r1) + h^2/12 (r0' - r1')
    integral = (h / 2 * (node[:, :-1, 0] + node[:, 1:, 0]) + h**2 / 12 * (node[:, :-1, 1] - node[:, 1:, 1])).sum(1)
    com = integral / model.length
    assert np.abs(ds.centreline.values[:, :, 1]).max() > 1e-6  # it does move (5e-6 m)
    assert np.abs(com - com[0]).max() < 1e-12 * model.length
    assert ds.dissipated_energy.values.min() > -1e-12 * ds.external_work.values.max()
    assert ds.dissipated_energy.values[-1] > 0


def test_a_run_continued_from_its_final_state_is_the_same_run():
    """Stopping and continuing from the final state changes nothing: the continued run's rows,
    its first included (the acceleration it starts with), equal the uninterrupted run's, and so
    do the internal forces from the balances at that first row (they need its acceleration)."""
    model = H.HermiteBeam(0.01, 6, 0.05, 1e-9, 100.0, 2e-6, start=FREE)
    w = 2 * np.pi * 20.0
    loads = H.SeparableLoads(
        (H.LoadTerm(lambda t: np.sin(w * t), muscle_moment=lambda s: 2e-6 * np.sin(np.pi * s / 0.01) ** 2),)
    )
    whole = H.integrate_hermite(model, loads, 0.04, 1e-3)
    first = H.integrate_hermite(model, loads, 0.02, 1e-3)
    rest = H.integrate_hermite(model, loads, 0.04, 1e-3, initial=first.final, t_start=0.02)
    assert np.abs(whole.a[20]).max() > 1.0  # the beam accelerates there
    for name in ("q", "v", "a"):
        np.testing.assert_allclose(getattr(rest, name), getattr(whole, name)[20:], rtol=0, atol=1e-9)
    forces_whole = H.balance_internal_forces(whole, model.nodes)
    forces_rest = H.balance_internal_forces(rest, model.nodes)
    # N, Q, M; the continued run's row 0 takes theta_tt from the nodal accelerations, the whole
    # run's row 20 from the angle's history (the rotary term is small here)
    for fw, fr in zip(forces_whole[:3], forces_rest[:3]):
        np.testing.assert_allclose(fr[0], fw[20], rtol=0, atol=1e-8 * np.abs(fw).max())


def test_same_beam_as_the_finite_volumes():
    """The two discretisations of the same equations converge to the same extensible beam: the
    cantilever's tip from 12 Hermite elements and from 321 finite-volume nodes agree within the
    finite volumes' own error there (second order: about 2e-6 of the length)."""
    c = Cantilever()
    tip_h = _static_tip(c.hermite_model(12), c.separable_loads(), c.duration)
    ds = simulate(c.model(321), c.loads(321), c.duration, 0.05, save_every=10**6)
    tip_fv = ds.centreline.values[-1, -1]
    assert np.hypot(*(tip_h - tip_fv)) / c.length < 3e-6


def test_start_condition_objects_hold_their_unknowns():
    assert CLAMPED.held_dofs() == (0, 1, 3) and FREE.held_dofs() == ()
    c = Cantilever()
    run = H.integrate_hermite(c.hermite_model(3), c.separable_loads(), 1.0, 0.05)
    np.testing.assert_array_equal(run.q[:, [0, 1, 3]], 0.0)


def test_newton_failure_names_the_step():
    c = Cantilever()
    with pytest.raises(ConvergenceError, match=r"did not converge at step 1 \(t = 0.05 s\) in 1 iterations"):
        H.integrate_hermite(c.hermite_model(3), c.separable_loads(), 1.0, 0.05, max_iter=1, tol=1e-300)


def test_internal_forces_from_the_balances_match_the_elastica_at_the_root():
    """N, Q, M of the dataset come from the balances integrated from the free tip: at the clamp
    of the settled cantilever the moment is the elastica's root moment, and the shear and normal
    forces carry the whole load (tip force + distributed load, turned into the root section)."""
    c = Cantilever()
    el = c.elastica()
    ds, _ = H.simulate_hermite(c.hermite_model(6), c.separable_loads(), c.duration, 0.05, save_every=10**6)
    last = ds.isel(time=-1)
    assert float(last.bending_moment[0]) == pytest.approx(el["root_moment"], rel=1e-5)
    load = c.tip_load + c.distributed_load * c.length
    F = np.hypot(float(last.normal_force[0]), float(last.shear_force[0]))
    assert F == pytest.approx(load, rel=1e-9)
    assert float(last.bending_moment[-1]) == 0.0
    assert np.hypot(float(last.normal_force[-1]), float(last.shear_force[-1])) == pytest.approx(c.tip_load, rel=1e-12)


def test_tail_integral_is_exact_for_the_interpolant_and_converges_at_its_order():
    from fishbeam.mechanics.forward.quadrature import TailIntegral

    rng = np.random.default_rng(3)
    s = np.sort(np.concatenate([[0.0, 1.0], rng.uniform(0, 1, 9)]))  # uneven intervals
    rule = TailIntegral(s, 6)
    x = rule.points
    assert np.array_equal(x[rule.at_stations], s)
    for degree in range(6):  # the interpolant of degree 5 is exact
        exact = (1.0 - x ** (degree + 1)) / (degree + 1)
        assert np.abs(rule(x**degree) - exact).max() < 1e-14
    # several fields at once (leading axes), and a smooth non-polynomial integrand: measured
    # order 7 (4 -> 8 -> 16 intervals: 8.9e-8, 6.7e-10, 5.4e-12), asserted above 6
    errors = []
    for m in (4, 8, 16):
        r = TailIntegral(np.linspace(0.0, 1.0, m + 1), 6)
        g = np.stack([np.cos(5 * r.points), 2 * np.cos(5 * r.points)])
        got = r(g)
        exact = (np.sin(5.0) - np.sin(5 * r.points)) / 5
        assert np.allclose(got[1], 2 * got[0], rtol=0, atol=1e-15)
        errors.append(np.abs(got[0] - exact).max())
    order = np.log2(np.array(errors[:-1]) / np.array(errors[1:]))
    assert np.all(order > 6), (errors, order)
    with pytest.raises(ValueError, match="increasing"):
        TailIntegral(np.array([0.0, 0.5, 0.5, 1.0]))
    with pytest.raises(ValueError, match="points along s"):
        rule(np.zeros(x.size + 1))
