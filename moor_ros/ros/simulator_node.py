# Copyright 2026 moor_ros maintainers
# Licensed under the Apache License, Version 2.0
"""Simulator node: integrates the moored system and publishes its state (docs/interface.md §5).

Live parameter changes are checked in full before they are accepted: the new scenario is
built and the integrator is started from the present state (or the new equilibrium); a value
that fails is refused with the reason and nothing changes. When a step fails (a line goes
taut), the node stops integrating, publishes no further state and reports ERROR on
``/diagnostics`` until a parameter change restarts it.

Naming lines in ``failed_lines`` breaks them at the fairlead, naming buoys (``line1.buoy2``) in
``lost_buoys`` detaches them, from that moment (never undone). With ``sensors_only`` the node
plays a real vessel (:class:`moor_ros.model.integrity.field.FieldVessel`): it publishes only
noisy odometry, current, wind and fairlead tensions, and ``/moor/scenario`` stays the
nominal intact one whatever fails; otherwise a failure re-publishes the damaged scenario with
the full state.
"""

import collections
import math
import sys
import time

from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import PoseArray, Vector3Stamped
from moor_ros.model.equilibrium import find_equilibrium
from moor_ros.model.errors import ModelError, one_line
from moor_ros.model.integrate import Simulation
from moor_ros.model.integrity.conditions import (Condition, damaged_scenario, INTACT,
                                                 map_state)
from moor_ros.model.integrity.field import FieldVessel, next_condition, Restart, SensorNoise
from moor_ros.model.parameters import CANONICAL, PARAMETERS
from moor_ros.model.scenario import apply_overrides, load_raw, parse
from moor_ros.model.system import MooringSystem
from moor_ros.ros import convert, topics
from moor_ros.ros.params import (canonical_descriptor, changed_overrides, double, field_settings,
                                 MODEL_ERROR_PARAMETERS, NOISE_PARAMETERS, scenario_defaults, text,
                                 text_array)
from moor_ros.ros.run import run_node
from nav_msgs.msg import Odometry
import numpy as np
from rcl_interfaces.msg import (IntegerRange, ParameterDescriptor, ParameterType,
                                SetParametersResult)
from rclpy.node import Node
from rosgraph_msgs.msg import Clock
from std_msgs.msg import Float64MultiArray, String
from visualization_msgs.msg import MarkerArray

TICK = 0.02  # [s] wall period of the integration timer
TICK_BUDGET = 0.6 * TICK  # [s] wall time one tick may spend, so other callbacks get their turn
DAMAGE = Condition.parameter_names()  # the damage parameters, one per kind of damage


class SimulatorNode(Node):
    """Integrates the slow-motion dynamics and publishes vessel, buoy and line states."""

    def __init__(self, **kwargs):
        super().__init__('moor_simulator', namespace=kwargs.pop('namespace', topics.NAMESPACE),
                         **kwargs)
        self.declare_parameter('scenario', 'paper-g2',
                               text('built-in scenario name or YAML file'))
        self.declare_parameter('time_scale', 1.0,
                               double('simulated seconds per wall second [-]', 0.01, 1e5))
        self.declare_parameter('publish_rate', 10.0,
                               double('state publication rate, simulated time [Hz]', 0.1, 100.0))
        self.declare_parameter('marker_rate', 1.0,
                               double('marker publication rate, simulated time [Hz]', 0.0, 100.0))
        self.declare_parameter('end_time', 0.0, double(
            'stop integrating at this simulated time, 0: never [s]', 0.0, 1e9))
        self.declare_parameter('max_steps_per_tick', 200, ParameterDescriptor(
            description='bound on integrator steps per timer tick',
            type=ParameterType.PARAMETER_INTEGER,
            integer_range=[IntegerRange(from_value=1, to_value=100000, step=1)]))
        self.declare_parameter('perturbation', [''], ParameterDescriptor(
            description='initial perturbation of the equilibrium, LABEL=VALUE entries, e.g. '
                        'vessel.y=5 (labels as in /moor/state)',
                        type=ParameterType.PARAMETER_STRING_ARRAY, read_only=True))
        name = self.get_parameter('scenario').value
        raw = load_raw(name)
        defaults = scenario_defaults(raw)
        for key in CANONICAL:
            self.declare_parameter(key, defaults.get(key, PARAMETERS[key].low),
                                   canonical_descriptor(key))
        self._raw, self._defaults = raw, defaults
        system = self._build(raw, self._canonical_values())
        self._declare_field_parameters()
        self.sensors_only = self.get_parameter('sensors_only').value
        self._pub = {
            'odom': self.create_publisher(Odometry, topics.VESSEL_ODOM, topics.RELIABLE_10),
            'tension': self.create_publisher(Float64MultiArray, topics.LINE_TENSION,
                                             topics.RELIABLE_10),
            'current': self.create_publisher(Vector3Stamped, topics.CURRENT, topics.RELIABLE_10),
            'wind': self.create_publisher(Vector3Stamped, topics.WIND, topics.RELIABLE_10),
            'scenario': self.create_publisher(String, topics.SCENARIO, topics.LATCHED),
            'diagnostics': self.create_publisher(DiagnosticArray, topics.DIAGNOSTICS,
                                                 topics.RELIABLE_10),
            'clock': self.create_publisher(Clock, topics.CLOCK, 10),
        }
        if not self.sensors_only:  # what no sensor of a real vessel gives
            self._pub.update({
                'buoys': self.create_publisher(PoseArray, topics.BUOYS, topics.RELIABLE_10),
                'state': self.create_publisher(Float64MultiArray, topics.STATE,
                                               topics.RELIABLE_10),
                'markers': self.create_publisher(MarkerArray, topics.MARKERS,
                                                 topics.RELIABLE_1)})
        self._pending = None
        self.failure = None
        self._published_t = -1.0
        self.nominal, self.condition = system, INTACT
        condition = next_condition(system.scenario, INTACT,
                                   {k: self.get_parameter(k).value for k in DAMAGE})
        self.published = collections.Counter()  # publisher key -> samples published
        self._start(*self._engine(system, condition, None, 0.0), 0.0)
        self.condition = condition
        self.add_on_set_parameters_callback(self._check_parameters)
        self.add_post_set_parameters_callback(self._apply_parameters)
        self._wall = time.monotonic()
        self.timer = self.create_timer(TICK, self._tick)

    @property
    def publishers(self) -> list:
        """The node's publishers, to check that a recorder has subscribed to all."""
        return list(self._pub.values())

    def published_counts(self) -> dict:
        """Return topic name to the number of samples published on it (clock, state, ...)."""
        return {self._pub[key].topic_name: n for key, n in self.published.items() if n}

    def _declare_field_parameters(self):
        self.declare_parameter('sensors_only', False, ParameterDescriptor(
            description="publish only what a real vessel's sensors give (noisy odometry, "
                        'current, wind, fairlead tensions), never the state or the buoys',
            type=ParameterType.PARAMETER_BOOL, read_only=True))
        for name, (field, desc, high) in NOISE_PARAMETERS.items():
            self.declare_parameter(name, float(getattr(SensorNoise(), field)),
                                   double(f'{desc}, sensors_only', 0.0, high, read_only=True))
        self.declare_parameter('noise.seed', 0, ParameterDescriptor(
            description='seed of the measurement noise, sensors_only',
            type=ParameterType.PARAMETER_INTEGER, read_only=True,
            integer_range=[IntegerRange(from_value=0, to_value=2 ** 31 - 1, step=1)]))
        for name, (desc, default, low, high) in MODEL_ERROR_PARAMETERS.items():
            self.declare_parameter(name, default,
                                   double(f'{desc}, sensors_only', low, high, read_only=True))
        for name, meaning in Condition.parameter_meanings().items():
            self.declare_parameter(name, [''], text_array(
                f'{meaning} from the moment they are named (never undone)'))

    # --- scenario and state ------------------------------------------------------------------

    def _canonical_values(self, changes=None):
        values = {k: self.get_parameter(k).value for k in CANONICAL}
        values.update(changes or {})
        return values

    def _build(self, raw, values):
        for key, value in values.items():
            if not isinstance(value, float) or not math.isfinite(value):
                raise ModelError(f'{key} = {value!r}: must be a finite number')
        scenario = parse(apply_overrides(raw, changed_overrides(values, scenario_defaults(raw))))
        system = MooringSystem(scenario)
        return system

    def _perturbation(self, labels) -> dict:
        """``{label: offset}`` of the ``perturbation`` parameter."""
        offsets = {}
        for item in self.get_parameter('perturbation').value:
            if not item:
                continue
            key, sep, value = item.partition('=')
            try:
                delta = float(value)
            except ValueError:
                sep = ''
            if not sep or key.strip() not in labels or not math.isfinite(delta):
                raise ModelError(f'perturbation {item!r}: expected LABEL=VALUE with a label of '
                                 f'/moor/state and a finite number')
            offsets[key.strip()] = offsets.get(key.strip(), 0.0) + delta
        return offsets

    def _initial_state(self, system):
        eq = find_equilibrium(system)
        if not eq.converged:
            raise ModelError(f'no equilibrium to start from: {eq.message}')
        state = eq.state.copy()
        labels = system.labels()
        for key, delta in self._perturbation(labels).items():
            state[labels.index(key)] += delta
        return state

    def _engine(self, nominal, condition, state, t0):
        """Return (published system, state, integration) of the nominal system in a condition.

        From ``state`` (None: the equilibrium plus the perturbation) at ``t0`` [s]; in
        sensors_only mode the integration is a :class:`FieldVessel` or a :class:`Restart` of the
        present one, and the published system the nominal one.
        """
        if self.sensors_only:
            if state is not None:
                restart = self.sim.prepare(condition, nominal.scenario.source)
                return nominal, restart.simulation.state, restart
            values = {p: self.get_parameter(p).value
                      for p in list(NOISE_PARAMETERS) + list(MODEL_ERROR_PARAMETERS)}
            noise, error = field_settings(values)
            vessel = FieldVessel(nominal.scenario.source, error, noise,
                                 self.get_parameter('noise.seed').value,
                                 self._perturbation(nominal.labels()), t0)
            if condition.damaged:
                vessel.fail(condition)
            return nominal, vessel.state, vessel
        system = MooringSystem(damaged_scenario(nominal.scenario, condition))
        if state is None:  # damage named at the start acts from the intact equilibrium
            state, labels = self._initial_state(nominal), nominal.labels()
        else:
            labels = self.system.labels()
        state = map_state(labels, system.labels(), state)
        return system, state, self._simulation(system, state, t0)

    @staticmethod
    def _simulation(system, state, t0):
        """Return a :class:`Simulation` from ``state``; ModelError when it cannot start there."""
        try:
            system.solve_lines(state)
            return Simulation(system, state, t0)
        except ModelError as err:
            raise ModelError(f'cannot integrate from the present state: {err}') from None
        except Exception as err:  # noqa: B902 - the integrator's own first-step failure
            raise ModelError(f'cannot integrate from the present state: {err}') from None

    def _start(self, system, state, sim, t0, publish=True):
        if isinstance(sim, Restart):
            self.sim.apply(sim)
        else:
            self.sim = sim
        self.system = system
        rate = self.get_parameter('publish_rate').value
        self._rate = rate
        self._sample = 0 if t0 == 0.0 else math.floor(t0 * rate + 1e-9) + 1
        self._next_marker = self._sample / rate
        self._last_state = state
        if publish:
            self._pub['scenario'].publish(convert.scenario_message(system.scenario))

    @property
    def sim_time(self) -> float:
        """Simulated time of the last published sample [s] (-1 before the first)."""
        return self._published_t

    # --- parameters --------------------------------------------------------------------------

    def _check_parameters(self, params):
        changes = {p.name: p.value for p in params}
        physics = {k: float(v) if isinstance(v, int) else v for k, v in changes.items()
                   if k in CANONICAL}
        try:
            condition = self.condition
            if any(k in changes for k in DAMAGE):
                condition = next_condition(self.nominal.scenario, self.condition, {
                    k: changes.get(k, self.get_parameter(k).value) for k in DAMAGE})
            if 'scenario' in changes:
                if condition.damaged:
                    raise ModelError(f'scenario: cannot change with {condition.label} (a '
                                     f'damaged mooring stays; restart the simulator)')
                raw = load_raw(changes['scenario'])
                nominal = self._build(raw, {**scenario_defaults(raw), **physics})
                state = None
            elif physics or condition != self.condition:
                raw = self._raw
                nominal = self._build(raw, self._canonical_values(physics)) if physics \
                    else self.nominal
                state = self._last_state  # the integration continues from where it is
            else:
                return SetParametersResult(successful=True)
            # a value the scenario allows can still be impossible from the present state
            # (e.g. a shorter suspended length with the buoys where they are)
            self._pending = (raw, nominal, condition, bool(physics or 'scenario' in changes),
                             self._engine(nominal, condition, state, self.sim.t))
        except (ModelError, OSError) as err:
            self._pending = None
            return SetParametersResult(successful=False, reason=one_line(err))
        return SetParametersResult(successful=True)

    def _apply_parameters(self, params):
        if self._pending is None:
            return
        raw, nominal, condition, environment, (system, state, sim) = self._pending
        self._pending = None
        t0 = self.sim.t
        self._raw, self.nominal, self.condition = raw, nominal, condition
        self.failure = None
        # a real vessel's monitor learns of no damage: the nominal scenario is published again
        # only when the environment changed
        self._start(system, state, sim, t0, environment or not self.sensors_only)
        self.get_logger().info(f'parameters changed: {", ".join(p.name for p in params)}; '
                               f'{condition.label}')

    # --- the loop ----------------------------------------------------------------------------

    def _tick(self):
        now = time.monotonic()
        wall, self._wall = min(now - self._wall, 5.0 * TICK), now
        if self.failure is not None:
            self._diagnose('ERROR', self.failure)
            return
        # best effort: when integrating and publishing cannot keep up, simulated time lags
        # behind time_scale x wall time instead of piling up work
        rate = self.get_parameter('publish_rate').value
        if rate != self._rate:  # keep the sample times on the new grid, k / rate
            self._sample = math.floor(self._sample / self._rate * rate - 1e-9) + 1
            self._rate = rate
        target = self._sample / rate + self.get_parameter('time_scale').value * wall
        end = self.get_parameter('end_time').value
        if end > 0.0:
            target = min(target, end)
        budget = self.get_parameter('max_steps_per_tick').value
        steps0 = self.sim.n_steps
        while (self._sample / rate <= target + 1e-9 and self.sim.n_steps - steps0 < budget
               and time.monotonic() - now < TICK_BUDGET):
            t = self._sample / rate
            state = self.sim.advance(t, max_steps=budget - (self.sim.n_steps - steps0))
            if self.sim.status != 'running':
                self.failure = self.sim.message
                self.get_logger().error(f'integration stopped: {self.failure}')
                self._diagnose('ERROR', self.failure)
                return
            if self.sim.t < t:
                break  # step budget used up: continue at the next tick
            self._publish(t, state)
            self._sample += 1

    def _publish(self, t, state):
        if not np.all(np.isfinite(state)):
            self.failure = f'non-finite state at t = {t:.3f} s'
            self._diagnose('ERROR', self.failure)
            return
        try:
            messages = self._messages(t, state)
        except ModelError as err:
            self.failure = f'line solve failed at t = {t:.3f} s: {err}'
            self._diagnose('ERROR', self.failure)
            return
        self._last_state = state
        self._published_t = t
        self._pub['clock'].publish(convert.clock(t))
        self.published['clock'] += 1
        for key, msg in messages:
            self._pub[key].publish(msg)
            self.published[key] += 1
        self._diagnose('OK', f'integrating, t = {t:.1f} s', t)

    def _messages(self, t, state) -> list:
        """Return the (publisher, message) pairs of one sample.

        The sensors' readings in sensors_only mode, else the full state (markers at their own
        rate).
        """
        if self.sensors_only:
            sample = self.sim.sample()
            return [('odom', convert.sensed_odometry(sample)),
                    ('tension', convert.sensed_tensions(sample)),
                    ('current', convert.sensed_current(sample)),
                    ('wind', convert.sensed_wind(sample))]
        system = self.system
        sols, _ = system.solve_lines(state)
        out = [('state', convert.state_message(system, state)),
               ('odom', convert.odometry(system, state, t)),
               ('buoys', convert.buoys(system, state, t)),
               ('tension', convert.tensions(system, sols)),
               ('current', convert.current(system, t)),
               ('wind', convert.wind(system.scenario, t))]
        marker_rate = self.get_parameter('marker_rate').value
        if marker_rate > 0.0 and t >= self._next_marker:
            out.append(('markers', convert.markers(system, state, sols, t)))
            self._next_marker = t + 1.0 / marker_rate
        return out

    def _diagnose(self, level, message, t=None):
        values = {'simulated_time_s': f'{self.sim.t:.3f}', 'steps': self.sim.n_steps,
                  'scenario': self.system.scenario.name}
        self._pub['diagnostics'].publish(convert.diagnostics(
            'moor_simulator: integration', self.system.scenario.name, level, message, values,
            self.sim.t if t is None else t))


def main(args=None):
    """Entry point of `moor_simulator`."""
    return run_node(SimulatorNode, 'moor_simulator', args)


if __name__ == '__main__':
    sys.exit(main())
