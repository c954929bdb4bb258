# Copyright 2026 moor_ros maintainers
# Licensed under the Apache License, Version 2.0
"""Time integration of x' = f(x): a steppable implicit integrator and `simulate()`.

Buoy heave is stiff next to the slow vessel motion, so the integrator is scipy's BDF (or
Radau) with the analytic Jacobian. :class:`Simulation` advances a bounded number of steps per
call, so a ROS timer can drive it; a line that cannot be solved during a step (a taut segment)
ends the run as a failure with the reason and the last good state, never a non-finite state.
"""

from dataclasses import dataclass

from moor_ros.model.errors import LineSolveError, ModelError
from moor_ros.model.system import MooringSystem
import numpy as np
from scipy.integrate import BDF, Radau

METHODS = {'BDF': BDF, 'Radau': Radau}


class _StepFailed(Exception):
    pass


@dataclass(frozen=True)
class SimulationResult:
    """Outcome of :func:`simulate`.

    Attributes:
        success: the whole duration was integrated.
        message: what happened.
        times: output times [s], shape (n,).
        states: states at those times, shape (n, dim).
        n_rhs: right-hand-side evaluations.
        n_jac: Jacobian evaluations.
        n_steps: integrator steps.
    """

    success: bool
    message: str
    times: np.ndarray
    states: np.ndarray
    n_rhs: int
    n_jac: int
    n_steps: int


def tolerances(system: MooringSystem, rtol: float = 1e-6):
    """Absolute tolerances per state entry: velocities, positions [m] and heading [rad]."""
    vessel = [1e-6, 1e-6, 1e-9, 1e-4, 1e-4, 1e-7]
    buoy = [1e-6, 1e-6, 1e-6, 1e-4, 1e-4, 1e-4]
    return rtol, np.array(vessel + buoy * system.n_buoys)


class Simulation:
    """A steppable integration of the moored system.

    Args:
        system: the moored system.
        state: initial state.
        t0: initial time [s].
        method: ``'BDF'`` (default) or ``'Radau'``.
        rtol: relative tolerance.
        max_step: largest step [s].

    Raises:
        ModelError: a bad method or state; :class:`LineSolveError` when the initial state has
            no line solution (a segment would be taut).
    """

    def __init__(self, system: MooringSystem, state, t0: float = 0.0, method: str = 'BDF',
                 rtol: float = 1e-6, max_step: float = 10.0):
        if method not in METHODS:
            raise ModelError(f'method = {method!r}: must be one of {", ".join(METHODS)}')
        state = np.asarray(state, dtype=float)
        if state.shape != (system.dimension,):
            raise ModelError(f'state has shape {state.shape}, expected ({system.dimension},)')
        if not np.all(np.isfinite(state)):
            raise ModelError('state has non-finite entries')
        self.system = system
        self.n_rhs = 0
        self.n_jac = 0
        self.n_steps = 0
        self.status = 'running'
        self.message = ''
        self._t0 = t0
        self._state0 = state
        rtol, atol = tolerances(system, rtol)
        try:  # the solver evaluates f (and J) at the start already
            self._solver = METHODS[method](self._rates, t0, state, np.inf, rtol=rtol,
                                           atol=atol, max_step=max_step, jac=self._jacobian)
        except _StepFailed as err:
            raise LineSolveError(f'initial state: {err}') from None
        self._last_t, self._last_x = t0, state.copy()

    def _rates(self, t, x):
        self.n_rhs += 1
        try:
            f = self.system.rates(x)
        except LineSolveError as err:
            raise _StepFailed(str(err)) from None
        if not np.all(np.isfinite(f)):
            raise _StepFailed('non-finite state derivative')
        return f

    def _jacobian(self, t, x):
        self.n_jac += 1
        try:
            return self.system.jacobian(x)
        except LineSolveError as err:
            raise _StepFailed(str(err)) from None

    @property
    def t(self) -> float:
        """Current time [s]."""
        return self._last_t

    @property
    def state(self) -> np.ndarray:
        """Current state, a copy."""
        return self._last_x.copy()

    def step(self) -> bool:
        """Take one integrator step; False when the run has failed."""
        if self.status != 'running':
            return False
        try:
            message = self._solver.step()
        except _StepFailed as err:
            self.status, self.message = 'failed', f'line solve failed at t = {self.t:.3f} s: {err}'
            return False
        if self._solver.status == 'failed' or message is not None:
            self.status, self.message = 'failed', f'integrator failed: {message}'
            return False
        if not np.all(np.isfinite(self._solver.y)):
            self.status, self.message = 'failed', 'integrator produced a non-finite state'
            return False
        self.n_steps += 1
        self._last_t, self._last_x = self._solver.t, self._solver.y.copy()
        return True

    def advance(self, t_target: float, max_steps: int = 1000) -> np.ndarray:
        """Step to ``t_target`` [s] or ``max_steps`` steps; return the state at the time reached.

        The state returned is interpolated exactly at ``t_target`` when it was reached.
        """
        steps = 0
        while self._last_t < t_target and steps < max_steps:
            if not self.step():
                return self.state
            steps += 1
        if self._last_t >= t_target and self._solver.t_old is not None:
            return self._solver.dense_output()(t_target)
        return self.state


def simulate(system: MooringSystem, state, duration: float, output_interval: float = 1.0,
             method: str = 'BDF', rtol: float = 1e-6, max_step: float = 10.0,
             max_steps: int = 10 ** 6) -> SimulationResult:
    """Integrate for ``duration`` [s], sampling the state every ``output_interval`` [s]."""
    if not duration > 0.0:
        raise ModelError(f'duration = {duration!r}: must be > 0')
    if not output_interval > 0.0:
        raise ModelError(f'output_interval = {output_interval!r}: must be > 0')
    sim = Simulation(system, state, 0.0, method, rtol, max_step)
    n_out = int(np.floor(duration / output_interval + 1e-9)) + 1
    times = np.arange(n_out) * output_interval
    states = [np.asarray(state, dtype=float)]
    steps = 0
    for t in times[1:]:
        while sim.t < t and steps < max_steps:
            if not sim.step():
                break
            steps += 1
            if sim.t >= t:
                break
        if sim.status != 'running' or sim.t < t:
            break
        states.append(sim._solver.dense_output()(t))
    done = len(states) == n_out
    message = 'integrated the whole duration' if done else (sim.message or 'step limit reached')
    return SimulationResult(done, message, times[:len(states)], np.array(states), sim.n_rhs,
                            sim.n_jac, sim.n_steps)
