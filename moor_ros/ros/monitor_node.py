# Copyright 2026 moor_ros maintainers
# Licensed under the Apache License, Version 2.0
"""Stability monitor node: margin, region and eigenvalues of the equilibrium the vessel is near.

It follows ``/moor/scenario`` (or its own ``scenario`` parameter, for a real vessel), keeps only
the newest ``/moor/state`` (or, lacking one, ``/moor/vessel/odom`` + ``/moor/buoys``) and, on a
timer, finds the equilibrium near it, linearises there and publishes (DESIGN §5).

Bad input never stops the node: a malformed or non-finite state, a rejected scenario, a state
far from any equilibrium or a failed analysis publishes region ``unknown`` and ERROR on
``/diagnostics`` with the reason, and the next good input is analysed as usual. Live changes
of ``scenario`` are checked (loaded and built) before they are accepted; a bad one is refused
with the reason and nothing changes.
"""

from dataclasses import replace
import math
import sys
import time

from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import PoseArray
from nav_msgs.msg import Odometry
import numpy as np
from rcl_interfaces.msg import SetParametersResult
import rclpy
from rclpy.exceptions import ParameterException
from rclpy.executors import ExternalShutdownException
from rclpy.node import Node
from std_msgs.msg import Float64, Float64MultiArray, String
import yaml

from moor_ros.model.assess import Assessment
from moor_ros.model.equilibrium import MAX_NEWTON, newton
from moor_ros.model.errors import LineSolveError, ModelError
from moor_ros.model.scenario import load, parse
from moor_ros.model.stability import analyse
from moor_ros.model.system import MooringSystem
from moor_ros.ros import convert, topics
from moor_ros.ros.params import double, text

MIN_BUDGET = 0.25  # [s] wall time an update may always spend looking for the equilibrium
BUDGET_SHARE = 0.8  # share of the update period it may spend when that is longer


def assess_near(system: MooringSystem, state, previous=None, budget: float = MIN_BUDGET,
                max_iter: int = MAX_NEWTON) -> Assessment:
    """Find the equilibrium near a live state within a wall-time budget, and classify it.

    Newton starts from the live state; if it fails there although the live state has a line
    solution, it starts again from the previous equilibrium (warm start). Unlike
    :func:`moor_ros.model.assess.assess`, there is no last resort of
    :func:`~moor_ros.model.equilibrium.find_equilibrium` with continuation in current speed:
    when no equilibrium exists that costs seconds, and the monitor must keep its update rate.
    A live state that has no line solution (a segment would be taut) is far from any
    equilibrium by definition, and the previous equilibrium is not reported for it.

    Newton runs one iteration at a time, so the work is bounded by ``budget`` [s] plus one
    iteration (at most 31 model evaluations with its line search) and by ``max_iter``
    iterations per start; the live start gets two thirds of the budget, the warm start the
    rest.

    Args:
        system: the moored system.
        state: the live state vector.
        previous: the last equilibrium found (an :class:`~moor_ros.model.equilibrium.Equilibrium`),
            or None.
        budget: wall time the search may take [s].
        max_iter: Newton iterations per start.

    Returns:
        An :class:`~moor_ros.model.assess.Assessment`; ``ok`` False with the reason, starting
        ``no equilibrium near the state``, when none was found.
    """
    state = np.asarray(state, dtype=float)
    if state.shape != (system.dimension,) or not np.all(np.isfinite(state)):
        return Assessment(False, 'state is malformed or not finite')
    start = time.monotonic()
    try:
        system.solve_lines(state)
    except LineSolveError as err:
        return Assessment(False, f'no equilibrium near the state: it has no line solution '
                                 f'({err})')
    result = _bounded_newton(system, state, start + 2.0 * budget / 3.0, max_iter)
    reasons = [f'from the live state: {result.message}']
    if not result.converged and previous is not None:
        result = _bounded_newton(system, previous.state, start + budget, max_iter)
        reasons.append(f'from the previous equilibrium: {result.message}')
    if not result.converged:
        return Assessment(False, f'no equilibrium near the state ({"; ".join(reasons)})')
    stability = analyse(system.jacobian(result.state))
    offset = float(np.hypot(*(state[3:5] - result.state[3:5])))
    return Assessment(True, result.message, replace(result, stability=stability), stability,
                      offset)


def _bounded_newton(system, start, deadline, max_iter):
    """Newton from ``start``, one iteration per call, until converged, failed or ``deadline``."""
    result = newton(system, start, max_iter=1)
    total = result.iterations
    while not result.converged and result.iterations > 0:
        if total >= max_iter:
            return replace(result, message=f'no convergence in {total} Newton iterations')
        if time.monotonic() >= deadline:
            return replace(result, message=f'no convergence within the time budget '
                                           f'({total} Newton iterations)')
        result = newton(system, result.state, max_iter=1)
        total += result.iterations
    if result.converged:
        return replace(result, iterations=total,
                       message=f'converged in {total} Newton iterations')
    return replace(result, iterations=total)


class MonitorNode(Node):
    """Publishes the stability margin and region of the live state's equilibrium."""

    def __init__(self, **kwargs):
        super().__init__('moor_monitor', namespace=kwargs.pop('namespace', topics.NAMESPACE),
                         **kwargs)
        self.declare_parameter('scenario', '', text(
            'built-in scenario or YAML file; empty: follow /moor/scenario'))
        self.declare_parameter('update_rate', 2.0, double('analysis rate, wall time [Hz]',
                                                          0.01, 100.0))
        self.declare_parameter('warn_margin', 1e-4, double(
            'WARN on /diagnostics when the margin is below this [1/s]', 0.0, 1.0))
        self.declare_parameter('stale_timeout', 2.0, double(
            'STALE when no state arrived for this long, wall time [s]', 0.01, 3600.0))
        self.system = None
        self._scenario_text = None
        self._followed = (None, None)  # (system, rejection) from /moor/scenario
        self._pending = None  # the system of a scenario change being set
        self._state = None  # (source, message(s), wall receive time)
        self._odom = None
        self._previous = None
        self.updates = 0
        self.last = None  # last published (region, margin)
        self._pub = {
            'margin': self.create_publisher(Float64, topics.MARGIN, topics.RELIABLE_10),
            'region': self.create_publisher(String, topics.REGION, topics.LATCHED),
            'eigenvalues': self.create_publisher(Float64MultiArray, topics.EIGENVALUES,
                                                 topics.RELIABLE_10),
            'diagnostics': self.create_publisher(DiagnosticArray, topics.DIAGNOSTICS,
                                                 topics.RELIABLE_10),
        }
        name = self.get_parameter('scenario').value
        if name:
            self.system = MooringSystem(load(name))
        self._scenario_topic = self.resolve_topic_name(topics.SCENARIO)
        self.create_subscription(String, topics.SCENARIO, self._on_scenario, topics.LATCHED)
        self.create_subscription(Float64MultiArray, topics.STATE, self._on_state,
                                 topics.RELIABLE_10)
        self.create_subscription(Odometry, topics.VESSEL_ODOM, self._on_odom, topics.RELIABLE_10)
        self.create_subscription(PoseArray, topics.BUOYS, self._on_buoys, topics.RELIABLE_10)
        self.add_on_set_parameters_callback(self._check_parameters)
        self.add_post_set_parameters_callback(self._apply_parameters)
        self.timer = self.create_timer(1.0 / self.get_parameter('update_rate').value,
                                       self._update)

    @property
    def publishers(self) -> list:
        """The node's publishers (to check that a recorder has subscribed to all)."""
        return list(self._pub.values())

    # --- parameters ----------------------------------------------------------------------------

    def _check_parameters(self, params):
        for param in params:
            if param.name == 'scenario':
                try:
                    system = MooringSystem(load(param.value)) if param.value else None
                except (ModelError, OSError) as err:
                    self._pending = None
                    return SetParametersResult(successful=False, reason=_one_line(err))
                self._pending = (system,)
        return SetParametersResult(successful=True)

    def _apply_parameters(self, params):
        names = {param.name for param in params}
        if 'scenario' in names and self._pending is not None:
            (system,), self._pending = self._pending, None
            self._use(system if system is not None else self._followed[0])
        if 'update_rate' in names:
            self.destroy_timer(self.timer)
            self.timer = self.create_timer(1.0 / self.get_parameter('update_rate').value,
                                           self._update)

    def _use(self, system):
        self.system = system
        self._previous = None
        if system is not None:
            self.get_logger().info(f'analysing scenario {system.scenario.name}')

    # --- inputs: keep only the newest ----------------------------------------------------------

    def _on_scenario(self, msg):
        if msg.data == self._scenario_text:
            return
        self._scenario_text = msg.data
        try:
            self._followed = (MooringSystem(parse(convert.scenario_from_message(msg))), None)
        except (ModelError, ValueError, TypeError, RecursionError, yaml.YAMLError) as err:
            self._followed = (None, f'scenario on {self._scenario_topic} rejected: '
                                    f'{_one_line(err)}')
        if not self.get_parameter('scenario').value:
            self._use(self._followed[0])
            if self._followed[1]:
                self._publish_unknown('ERROR', self._followed[1])

    def _on_state(self, msg):
        self._state = ('state', msg, time.monotonic())

    def _on_odom(self, msg):
        self._odom = msg

    def _on_buoys(self, msg):
        recent_state = self._state is not None and self._state[0] == 'state' and \
            time.monotonic() - self._state[2] < self.get_parameter('stale_timeout').value
        if self._odom is not None and not recent_state:
            self._state = ('odometry', (self._odom, msg), time.monotonic())

    # --- analysis ------------------------------------------------------------------------------

    def _update(self):
        if self.system is None:
            if self._followed[1] and not self.get_parameter('scenario').value:
                self._publish_unknown('ERROR', self._followed[1])
            else:
                self._publish_unknown('STALE', f'waiting for a scenario on '
                                               f'{self._scenario_topic}')
            return
        if self._state is None:
            self._publish_unknown('STALE', 'no state received yet')
            return
        source, msg, received = self._state
        age = time.monotonic() - received
        if age > self.get_parameter('stale_timeout').value:
            self._publish_unknown('STALE', f'no state for {age:.1f} s')
            return
        try:
            if source == 'state':
                x, t = convert.state_from_message(self.system, msg), None
            else:
                x = convert.state_from_odometry(self.system, *msg)
                t = convert.seconds(msg[0].header.stamp)
        except ValueError as err:
            self._publish_unknown('ERROR', f'bad {source} input: {err}')
            return
        started = time.monotonic()
        budget = max(MIN_BUDGET, BUDGET_SHARE / self.get_parameter('update_rate').value)
        try:
            result = assess_near(self.system, x, self._previous, budget)
        except (ModelError, ValueError, ArithmeticError) as err:
            self._publish_unknown('ERROR', f'equilibrium analysis failed: {_one_line(err)}')
            return
        if not result.ok:
            self._publish_unknown('ERROR', result.message)
            return
        self._previous = result.equilibrium
        st = result.stability
        self._pub['margin'].publish(convert.margin(st.margin))
        self._pub['region'].publish(convert.region(st.region))
        self._pub['eigenvalues'].publish(convert.eigenvalues(st.eigenvalues))
        warn = self.get_parameter('warn_margin').value
        if st.region != 'I':
            kind = 'static' if st.region == 'II' else 'dynamic'
            level, message = 'ERROR', f'region {st.region}: {kind} loss of stability'
        elif st.margin < warn:
            level, message = 'WARN', f'region I, small margin {st.margin:.3e} 1/s'
        else:
            level, message = 'OK', f'region I, margin {st.margin:.3e} 1/s'
        lam = st.critical
        eq = result.equilibrium.state
        values = {'region': st.region, 'margin': f'{st.margin:.6e}',
                  'critical_eigenvalue': f'{lam.real:.6e}{lam.imag:+.6e}j',
                  'static_loss': st.static_loss, 'dynamic_loss': st.dynamic_loss,
                  'equilibrium_x': f'{eq[3]:.3f}', 'equilibrium_y': f'{eq[4]:.3f}',
                  'equilibrium_yaw_deg': f'{math.degrees(eq[5]):.4f}',
                  'offset_from_equilibrium_m': f'{result.offset:.3f}', 'input': source,
                  'state_age_s': f'{age:.3f}', 'scenario': self.system.scenario.name,
                  'newton_iterations': result.equilibrium.iterations,
                  'analysis_time_s': f'{time.monotonic() - started:.3f}'}
        self._diagnose(level, message, values, t)
        self.updates += 1
        self.last = (st.region, st.margin)

    def _publish_unknown(self, level, message):
        self._pub['region'].publish(convert.region('unknown'))
        self._diagnose(level, message, {'region': 'unknown'})
        self.last = ('unknown', float('nan'))

    def _diagnose(self, level, message, values, t=None):
        name = self.system.scenario.name if self.system is not None else ''
        when = t if t is not None else self.get_clock().now().nanoseconds * 1e-9
        self._pub['diagnostics'].publish(convert.diagnostics(
            'moor_monitor: stability', name, level, message, values, when))


def _one_line(err) -> str:
    return ' '.join(str(err).split())


def main(args=None):
    """Entry point of `moor_monitor`."""
    rclpy.init(args=args)
    node = None
    try:
        node = MonitorNode()
        rclpy.spin(node)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    except (ModelError, ParameterException) as err:
        print(f'moor_monitor: error: {err}', file=sys.stderr)
        return 2
    except Exception:  # noqa: B902 - SIGTERM's shutdown raced the executor's wait set
        if node is None or node.context.ok():
            raise
    finally:
        if node is not None:
            node.destroy_node()
        rclpy.try_shutdown()
    return 0


if __name__ == '__main__':
    sys.exit(main())
