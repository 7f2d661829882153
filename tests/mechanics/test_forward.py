"""Forward beam simulator (spec section 4) against exact and independent answers."""

import numpy as np
import pytest

from fishbeam.mechanics import beam
from fishbeam.mechanics.forward import BeamModel, ConvergenceError, Loads, CondensedStepper, State, Stepper, simulate
from fishbeam.validation.reference.swimmer import SwimmerParameters
from fishbeam.validation.reference.beams import (
    Cantilever,
    clamped_free_frequency,
    clamped_free_mode,
    elastica_cantilever,
)


def test_elastica_solver_against_small_load_linear_theory():
    # the independent reference itself: tiny load -> Euler-Bernoulli tip deflection P l^3 / 3 YI
    L, YI, P = 1.0, 2.0, 1e-4
    e = elastica_cantilever(L, YI, P, 0.0)
    assert e["tip"][1] == pytest.approx(-P * L**3 / (3 * YI), rel=1e-6)


@pytest.mark.parametrize("n", [41])
def test_cantilever_tip_within_bar_of_elastica(n):
    c = Cantilever()
    ds = simulate(c.model(n), c.loads(n), c.duration, 0.05, save_every=1000)
    tip = ds.centreline.values[-1, -1]
    ref = c.elastica()["tip"]
    err = np.hypot(*(tip - ref)) / c.length
    assert err < 0.002  # the cantilever's bar (config validation.cantilever): 0.2 % of the length
    # and the root moment equals the elastica's (static equilibrium of the whole beam)
    assert ds.bending_moment.values[-1, 0] == pytest.approx(c.elastica()["root_moment"], rel=2e-3)


def test_cantilever_converges_second_order():
    c = Cantilever()
    ref = c.elastica()["tip"]
    errs = []
    for n in (11, 21, 41):
        ds = simulate(c.model(n), c.loads(n), c.duration, 0.1, save_every=1000)
        errs.append(np.hypot(*(ds.centreline.values[-1, -1] - ref)))
    rates = np.log2(np.array(errs[:-1]) / np.array(errs[1:]))
    assert np.all(rates > 1.7), (errs, rates)


def test_small_static_load_matches_linear_theory():
    c = Cantilever()
    n = 41
    P = 1e-4  # N: deflection ~1e-5 l, firmly linear
    model = c.model(n)

    def loads(t):
        ld = Loads.zeros(n)
        ld.point_force[-1, 1] = -P * min(t / 5.0, 1.0)
        return ld

    # steps of 0.5 s, far above the first period (0.14 s): backward Euler settles to the static state
    ds = simulate(model, loads, 30.0, 0.5)
    s = model.s
    L = c.length
    w_exact = -P * s**2 * (3 * L - s) / (6 * c.YI)
    w = ds.centreline.values[-1, :, 1]
    assert np.max(np.abs(w - w_exact)) < 1e-3 * np.max(np.abs(w_exact))


@pytest.mark.parametrize("k", [1, 2])
def test_clamped_free_frequencies_match_euler_bernoulli(k):
    c = Cantilever()
    n = 61
    model = c.model(n)
    omega = clamped_free_frequency(k, c.length, c.YI, c.density * c.area)
    period = 2 * np.pi / omega
    w0 = 1e-4 * c.length * clamped_free_mode(k, model.s, c.length)
    init = State.from_shape(model, np.zeros(n), w0)
    dt = period / 400
    ds = simulate(model, lambda t: Loads.zeros(n), 4 * period, dt, initial=init)
    y = ds.centreline.values[:, -1, 1]
    t = ds.time.values
    sgn = np.sign(y)
    idx = np.flatnonzero(sgn[1:] != sgn[:-1])
    crossings = t[idx] - y[idx] * (t[idx + 1] - t[idx]) / (y[idx + 1] - y[idx])
    measured = np.mean(np.diff(crossings)) * 2
    assert measured == pytest.approx(period, rel=0.01)


def _driven_free_free(n):
    """The reference swimmer's beam and loads (S34-S36) at n nodes."""
    p = SwimmerParameters(n_nodes=n)
    return p.model(), p.loads()


def test_fast_and_method_jacobians_agree():
    model, loads = _driven_free_free(12)
    st = Stepper(model, 1e-4, jacobian="method")
    old = State.at_rest(model.n)
    x = st.pack(old) + 1e-3 * np.random.default_rng(0).standard_normal(st.layout.size)
    Jm = st.jacobian_method(x, old, loads(1e-4))
    Jf = st.jacobian_fast(x, old, loads(1e-4)).toarray()
    # the full Jacobian has no entry outside the pattern the column grouping assumes
    pattern = np.zeros_like(Jm, dtype=bool)
    pattern[st.layout.pattern_rows, st.layout.pattern_cols] = True
    assert np.count_nonzero(Jm[~pattern]) == 0 and np.count_nonzero(Jm[pattern]) > 0
    np.testing.assert_allclose(Jf, Jm, rtol=0, atol=1e-12 * np.abs(Jm).max())


def test_fast_and_method_solutions_agree():
    model, loads = _driven_free_free(15)
    a = simulate(model, loads, 2e-3, 1e-4, jacobian="method")
    b = simulate(model, loads, 2e-3, 1e-4, jacobian="fast")
    scale = np.abs(a.centreline.values[..., 1]).max()
    np.testing.assert_allclose(b.centreline.values, a.centreline.values, atol=1e-9 * scale + 1e-15)
    np.testing.assert_allclose(
        b.bending_moment.values, a.bending_moment.values, atol=1e-8 * np.abs(a.bending_moment.values).max()
    )


def test_reduced_jacobian_is_the_derivative_of_its_residual():
    """The reduced system's banded Jacobian (15 column groups) against central differences of
    every column: no coupling outside the band it assumes, same entries."""
    for model, loads in (_driven_free_free(13), (Cantilever().model(12), Cantilever().loads(12))):
        st = CondensedStepper(model, 1e-3)
        old = State.at_rest(model.n)
        x = st.pack(old) + 1e-3 * np.random.default_rng(1).standard_normal(st.size)
        ld = loads(1e-3)
        J = st.jacobian_fast(x, old, ld).toarray()
        dense = np.empty_like(J)
        for k in range(st.size):
            e = np.zeros(st.size)
            e[k] = 1e-6
            dense[:, k] = (st.residual(x + e, old, ld) - st.residual(x - e, old, ld)) / 2e-6
        assert np.abs(dense[J == 0]).max() == 0.0
        np.testing.assert_allclose(J, dense, rtol=0, atol=1e-6 * np.abs(dense).max())


@pytest.mark.parametrize("case", ["driven", "cantilever"])
def test_reduced_and_method_solutions_agree(case):
    """Newton on positions and normal forces solves the same equations as the method's full
    10-unknown system: the same fields to the Newton tolerance, free and clamped ends."""
    if case == "driven":
        model, loads = _driven_free_free(15)
        t_end, dt = 2e-3, 1e-4
    else:
        c = Cantilever()
        model, loads = c.model(9), c.loads(9)
        t_end, dt = 1.0, 0.05
    a = simulate(model, loads, t_end, dt, jacobian="method")
    b = simulate(model, loads, t_end, dt, jacobian="reduced")
    scale = np.abs(a.centreline.values[..., 1]).max()
    np.testing.assert_allclose(b.centreline.values, a.centreline.values, atol=1e-9 * scale + 1e-15)
    for q in ("bending_moment", "normal_force", "shear_force"):
        np.testing.assert_allclose(b[q].values, a[q].values, atol=1e-7 * np.abs(a[q].values).max())


@pytest.mark.parametrize("stepper", [CondensedStepper, Stepper])
def test_newton_failure_names_step_and_residual(stepper):
    """The reduced and the full system's Newton alike."""
    model, loads = _driven_free_free(10)
    st = stepper(model, 1e-4, max_iter=1, tol=1e-30)
    with pytest.raises(ConvergenceError, match=r"step 3 .*residual"):
        st.step(State.at_rest(model.n), loads(3e-4), 3e-4, 3)


def test_free_free_beam_without_load_stays_at_rest():
    model, _ = _driven_free_free(20)
    ds = simulate(model, lambda t: Loads.zeros(model.n), 1e-2, 1e-4, save_every=10)
    assert np.max(np.abs(ds.centreline.values[..., 1])) == 0.0
    np.testing.assert_array_equal(ds.centreline.values[..., 0], np.broadcast_to(model.s, (ds.sizes["time"], model.n)))


def test_free_free_rigid_translation_under_uniform_force():
    # momentum balance: uniform force on a uniform free beam accelerates it rigidly, N = Q = M = 0
    n = 21
    model = BeamModel.from_sections(1.0, n, 1e-2, 1e-6, 1000.0, 1e6)
    F = 2.0
    ds = simulate(
        model, lambda t: Loads(np.tile([0.0, F], (n, 1)), np.zeros(n - 1), np.zeros(n), np.zeros((n, 2))), 0.1, 0.01
    )
    a_exact = F / (1000.0 * 1e-2)
    np.testing.assert_allclose(ds.acceleration.values[1:, :, 1], a_exact, rtol=1e-9)
    assert np.abs(ds.bending_moment.values).max() < 1e-9


def test_beam_flux_derivative_is_derivative_of_flux():
    # the inverse uses the product-rule form, the forward the flux form: they must agree
    s = np.linspace(0, 1, 2001)
    N, Q, th = np.sin(3 * s), np.cos(2 * s) * s, 0.7 * np.sin(5 * s)
    F = beam.internal_force(N, Q, th)
    dF_num = np.gradient(F, s, axis=0, edge_order=2)
    dF = beam.internal_force_derivative(
        N, 3 * np.cos(3 * s), Q, np.cos(2 * s) - 2 * s * np.sin(2 * s), th, 3.5 * np.cos(5 * s)
    )
    np.testing.assert_allclose(dF[5:-5], dF_num[5:-5], atol=1e-5)
