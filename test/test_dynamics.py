# Copyright 2026 moor_ros maintainers
# Licensed under the Apache License, Version 2.0
"""Jacobian against finite differences; eigenvalues against time simulation."""

from dataclasses import replace

from moor_ros.model import equilibrium, integrate, scenario, system
from moor_ros.model.errors import ModelError
import numpy as np
import pytest

pytestmark = pytest.mark.model


def build(name, line_drag=None, **overrides):
    sc = scenario.load(name, overrides)
    if line_drag is not None:
        sc = replace(sc, line_drag=line_drag)
    ms = system.MooringSystem(sc)
    eq = equilibrium.find_equilibrium(ms)
    assert eq.converged, eq.message
    return ms, eq


def central_differences(ms, x):
    n = ms.dimension
    steps = np.tile([1e-5, 1e-5, 1e-8, 1e-3, 1e-3, 1e-6], n // 6)
    fd = np.zeros((n, n))
    for j in range(n):
        xp, xm = x.copy(), x.copy()
        xp[j] += steps[j]
        xm[j] -= steps[j]
        fd[:, j] = (ms.rates(xp) - ms.rates(xm)) / (2.0 * steps[j])
    return fd


def perturbed(ms, x, seed):
    scale = np.tile([0.05, 0.05, 1e-4, 2.0, 2.0, 0.01], ms.dimension // 6)
    return x + np.random.default_rng(seed).normal(size=ms.dimension) * scale


@pytest.mark.parametrize('name', ['paper-g1', 'paper-g2'])
@pytest.mark.parametrize('line_drag', ['motion', 'current', 'off'])
@pytest.mark.parametrize('where', ['equilibrium', 'perturbed'])
def test_jacobian_matches_central_differences(name, line_drag, where):
    ms, eq = build(name, line_drag)
    x = eq.state if where == 'equilibrium' else perturbed(ms, eq.state, 7)
    jac = ms.jacobian(x)
    fd = central_differences(ms, x)
    # max-norm relative error, over the whole matrix and row by row (rows differ by orders
    # of magnitude: yaw acceleration vs buoy heave)
    assert np.abs(jac - fd).max() <= 1e-5 * np.abs(fd).max()
    rows = np.abs(fd).max(axis=1)
    assert np.all(np.abs(jac - fd).max(axis=1) <= 1e-5 * rows + 1e-14)


def _zero_crossings(t, s):
    k = np.nonzero(np.sign(s[:-1]) * np.sign(s[1:]) < 0)[0]
    return t[k] - s[k] * (t[k + 1] - t[k]) / (s[k + 1] - s[k])


def test_dominant_real_mode_decays_at_its_eigenvalue():
    ms, eq = build('paper-g1')
    lam = eq.stability.critical
    assert lam.imag == 0.0 and lam.real < 0.0
    mode = np.real(eq.stability.critical_vector)
    start = eq.state + mode / np.abs(mode[[3, 4]]).max() * 0.5  # 0.5 m of sway
    res = integrate.simulate(ms, start, 4000.0, 10.0)
    assert res.success, res.message
    sway = res.states[:, 4] - eq.state[4]
    keep = res.times >= 1000.0  # the faster modes excited by nonlinearity are gone by then
    rate = np.polyfit(res.times[keep], np.log(np.abs(sway[keep])), 1)[0]
    assert rate == pytest.approx(lam.real, rel=0.05)


def test_least_damped_oscillation_has_its_eigenvalue_period_and_decay():
    ms, eq = build('paper-g1')
    st = eq.stability
    k = next(i for i, v in enumerate(st.eigenvalues) if v.imag > 0.0)
    lam = st.eigenvalues[k]
    values, vectors = np.linalg.eig(ms.jacobian(eq.state))
    mode = np.real(vectors[:, int(np.argmin(np.abs(values - lam)))])
    component = int(np.argmax(np.abs(mode[3:6]) * (1.0, 1.0, 100.0))) + 3
    start = eq.state + mode / np.abs(mode[component]) * (0.5 if component < 5 else 0.005)
    period = 2.0 * np.pi / lam.imag
    res = integrate.simulate(ms, start, 2.5 * period, period / 400.0)
    assert res.success, res.message
    signal = res.states[:, component] - eq.state[component]
    crossings = _zero_crossings(res.times, signal)
    assert len(crossings) >= 4
    measured_period = 2.0 * np.mean(np.diff(crossings))
    assert measured_period == pytest.approx(period, rel=0.05)
    # decay from the extrema between successive crossings
    peaks = [np.abs(signal[(res.times > a) & (res.times < b)]).max()
             for a, b in zip(crossings[:-1], crossings[1:])]
    rates = np.log(np.array(peaks[1:]) / np.array(peaks[:-1])) / (measured_period / 2.0)
    assert np.mean(rates) == pytest.approx(lam.real, rel=0.05)


def test_static_loss_settles_on_a_mirror_equilibrium():
    ms, eq = build('paper-g1', buoy_diameter=5.0)
    assert eq.stability.region == 'II'
    mirrors = equilibrium.mirror_equilibria(ms, eq)
    mode = np.real(eq.stability.critical_vector)
    start = eq.state + mode / np.abs(mode[4]) * 5.0
    res = integrate.simulate(ms, start, 60000.0, 500.0, max_step=50.0)
    assert res.success, res.message
    end = res.states[-1]
    target = min(mirrors, key=lambda m: np.abs(m.state[3:6] - end[3:6]).max())
    assert abs(end[4] - target.state[4]) < 1.0  # [m] sway settled on the mirror
    assert abs(end[5] - target.state[5]) < 1e-3  # [rad] yawed with it
    assert abs(end[5]) > 0.05


def test_steppable_integration_is_bounded_per_call():
    ms, eq = build('paper-g2')
    sim = integrate.Simulation(ms, perturbed(ms, eq.state, 3))
    sim.advance(1e6, max_steps=5)
    assert sim.n_steps == 5 and 0.0 < sim.t < 1e6
    state = sim.advance(sim.t + 20.0)
    assert np.all(np.isfinite(state)) and sim.status == 'running'


def test_taut_line_ends_the_run_with_a_reason_and_finite_states():
    ms, eq = build('paper-g2')
    sc = ms.scenario
    # a 20 MN steady surge load drags the vessel forward until the aft lines are taut
    loaded = system.MooringSystem(replace(sc, vessel=replace(sc.vessel,
                                                             external_load=(2e7, 0.0, 0.0))))
    res = integrate.simulate(loaded, eq.state, 5000.0, 1.0)
    assert not res.success
    assert 'taut' in res.message
    assert np.all(np.isfinite(res.states)) and len(res.times) == len(res.states) > 1
    assert res.states[-1][3] > eq.state[3] + 50.0


def test_bad_simulation_input_is_a_model_error():
    ms, eq = build('paper-g2')
    with pytest.raises(ModelError, match='duration'):
        integrate.simulate(ms, eq.state, -1.0)
    with pytest.raises(ModelError, match='non-finite'):
        integrate.Simulation(ms, np.full(ms.dimension, np.nan))


def test_a_start_without_line_solution_is_a_line_solve_error():
    """A start where a line would be taut is refused with the reason, not an internal error."""
    from moor_ros.model.errors import LineSolveError
    ms, eq = build('paper-g2')
    far = eq.state.copy()
    far[3] += 2000.0  # the vessel 2 km forward: the aft lines cannot reach
    with pytest.raises(LineSolveError, match='initial state: .*taut'):
        integrate.Simulation(ms, far)
