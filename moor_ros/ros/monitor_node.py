# Copyright 2026 moor_ros maintainers
# Licensed under the Apache License, Version 2.0
"""Stability monitor node: margin, region and eigenvalues of the equilibrium the vessel is near.

It follows ``/moor/scenario`` (or its own ``scenario`` parameter, for a real vessel), keeps only
the newest ``/moor/state`` (or, lacking one, ``/moor/vessel/odom`` + ``/moor/buoys``) and, on a
timer, finds the equilibrium near it, linearises there and publishes (DESIGN §5).

At a lower rate (``distance_rate``), a worker thread computes how far the operating
parameters (``distance_parameters``, default current speed and direction) can move before the
region changes (:func:`moor_ros.model.distances.distances`, warm-started from its previous
answer), publishes them on ``/moor/stability/distances`` and turns the ``/diagnostics`` status
WARN when one falls below its ``distance_warn.<parameter>`` threshold. The worker never holds up
the margin: the timer only hands it the newest equilibrium when it is idle.

Bad input never stops the node: a malformed or non-finite state, a rejected scenario, a state
far from any equilibrium or a failed analysis publishes region ``unknown`` and ERROR on
``/diagnostics`` with the reason, and the next good input is analysed as usual. Live changes
of ``scenario`` are checked (loaded and built) before they are accepted; a bad one is refused
with the reason and nothing changes.
"""

import math
import multiprocessing
import sys
import threading
import time

from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import PoseArray
from nav_msgs.msg import Odometry
from rcl_interfaces.msg import SetParametersResult
from rclpy.node import Node
from std_msgs.msg import Float64, Float64MultiArray, String
import yaml

from moor_ros.model.assess import assess_near, MIN_BUDGET
from moor_ros.model.distances import check_parameters, present_value, serve
from moor_ros.model.errors import ModelError
from moor_ros.model.scenario import CANONICAL, load, parse
from moor_ros.model.system import MooringSystem
from moor_ros.ros import convert, topics
from moor_ros.ros.run import run_node
from moor_ros.ros.params import double, text, text_array

BUDGET_SHARE = 0.8  # share of the update period it may spend when that is longer


class MonitorSetupError(ValueError):
    """Parameters given at start that do not fit together."""


DISTANCE_WARN = {  # parameter: (default WARN threshold, description)
    'current_speed': (0.2572, 'current speed [m/s] (0.5 kn)'),
    'current_direction': (25.0, 'current direction [deg]'),
    'buoy_diameter': (0.5, 'buoy diameter [m]'),
    'suspended_length': (50.0, 'suspended length l_w2 [m]'),
    'water_depth': (50.0, 'water depth [m]'),
}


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
        self.declare_parameter('distance_rate', 0.2, double(
            'rate of the distances to the stability boundary, wall time [Hz]; 0: off; at most '
            'update_rate', 0.0, 100.0))
        self.declare_parameter('distance_parameters', ['current_speed', 'current_direction'],
                               text_array('parameters of the distances, any of '
                                          + ', '.join(CANONICAL)))
        for name, (value, what) in DISTANCE_WARN.items():
            self.declare_parameter(f'distance_warn.{name}', value, double(
                f'WARN on /diagnostics when a region change is nearer than this in {what}',
                0.0, 1e4))
        self.system = None
        self._scenario_text = None
        self._followed = (None, None)  # (system, rejection) from /moor/scenario
        self._pending = None  # the system of a scenario change being set
        self._state = None  # (source, message(s), wall receive time)
        self._odom = None
        self._previous = None
        self.updates = 0
        self.last = None  # last published (region, margin)
        self.distances = None  # newest (results, present values, wall time, elapsed)
        self.distance_updates = 0
        self._hints = {}
        self._pub = {
            'margin': self.create_publisher(Float64, topics.MARGIN, topics.RELIABLE_10),
            'region': self.create_publisher(String, topics.REGION, topics.LATCHED),
            'eigenvalues': self.create_publisher(Float64MultiArray, topics.EIGENVALUES,
                                                 topics.RELIABLE_10),
            'diagnostics': self.create_publisher(DiagnosticArray, topics.DIAGNOSTICS,
                                                 topics.RELIABLE_10),
            'distances': self.create_publisher(Float64MultiArray, topics.DISTANCES,
                                               topics.RELIABLE_10),
        }
        rate, update = (self.get_parameter(n).value for n in ('distance_rate', 'update_rate'))
        if rate > update:
            raise MonitorSetupError(f'distance_rate = {rate:g} Hz: must be at most '
                                    f'update_rate = {update:g} Hz')
        check_parameters(self.get_parameter('distance_parameters').value)
        name = self.get_parameter('scenario').value
        if name:
            self.system = MooringSystem(load(name))
        self._worker = _DistanceWorker(self._on_distances, self.get_logger())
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
        self.distance_timer = None
        self._start_distance_timer()

    def _start_distance_timer(self):
        if self.distance_timer is not None:
            self.destroy_timer(self.distance_timer)
            self.distance_timer = None
        rate = self.get_parameter('distance_rate').value
        if rate > 0.0:
            self.distance_timer = self.create_timer(1.0 / rate, self._request_distances)

    def destroy_node(self):
        """Stop the distances worker (it abandons a computation in progress), then the node."""
        self._worker.close()
        return super().destroy_node()

    @property
    def publishers(self) -> list:
        """The node's publishers (to check that a recorder has subscribed to all)."""
        return list(self._pub.values())

    # --- parameters ----------------------------------------------------------------------------

    def _check_parameters(self, params):
        new = {param.name: param.value for param in params}
        rates = [new.get(n, self.get_parameter(n).value) for n in ('distance_rate', 'update_rate')]
        if ('distance_rate' in new or 'update_rate' in new) and rates[0] > rates[1]:
            return SetParametersResult(successful=False, reason=(
                f'distance_rate = {rates[0]:g} Hz: must be at most update_rate = {rates[1]:g} Hz'))
        if 'distance_parameters' in new:
            try:
                check_parameters(new['distance_parameters'])
            except ModelError as err:
                return SetParametersResult(successful=False, reason=_one_line(err))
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
        if 'distance_rate' in names:
            self._start_distance_timer()
        if 'distance_parameters' in names:
            self.distances = None

    def _use(self, system):
        old = self.system
        self.system = system
        self._previous = None
        if system is None or old is None or (old.scenario.name, old.dimension) != (
                system.scenario.name, system.dimension):
            self._hints, self.distances = {}, None  # another system: nothing to warm-start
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
        near = self._near_distances()
        if near and level == 'OK':
            level, message = 'WARN', f'{message}; near the stability boundary: {near[0]}'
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
        values.update(self._distance_values())
        self._diagnose(level, message, values, t)
        self.updates += 1
        self.last = (st.region, st.margin)

    # --- distances to the stability boundary (worker thread) ----------------------------------

    def _request_distances(self):
        """Timer: hand the newest equilibrium to the worker if it is idle."""
        if self.system is None or self._previous is None or self._worker.busy:
            return
        names = tuple(self.get_parameter('distance_parameters').value)
        self._worker.submit((self.system, self._previous.state, names, dict(self._hints)))

    def _on_distances(self, system, results, elapsed):
        """Worker: publish an answer (from the worker's thread)."""
        present = {}
        for d in results:
            try:
                present[d.parameter] = present_value(system.scenario.source, d.parameter)
            except ModelError:
                present[d.parameter] = float('nan')
        if system is not self.system and (self.system is None or self.system.scenario.name
                                          != system.scenario.name):
            return  # the scenario was replaced meanwhile
        self._hints = {(d.parameter, d.direction): d for d in results}
        self.distances = (results, present, time.monotonic(), elapsed)
        self._pub['distances'].publish(convert.distances(results, present, elapsed))
        self.distance_updates += 1

    def _near_distances(self) -> list:
        """Texts of the distances below their WARN threshold (newest answer)."""
        if self.distances is None:
            return []
        out = []
        for d in self.distances[0]:
            if d.delta is not None and abs(d.delta) < self.get_parameter(
                    f'distance_warn.{d.parameter}').value:
                out.append(f'{d.parameter} {d.direction}: {d.message}')
        return out

    def _distance_values(self) -> dict:
        if self.distances is None:
            return {}
        results, _, when, elapsed = self.distances
        values = {f'distance.{d.parameter}.{d.direction}': d.message for d in results}
        values['distances_age_s'] = f'{time.monotonic() - when:.3f}'
        values['distances_time_s'] = f'{elapsed:.3f}'
        return values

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


class _DistanceWorker:
    """Computes distances in a process of its own (no contention with the node for Python's
    lock): one job at a time, the newest job only.

    A thread of the node hands each job to the process over a pipe and waits for the answer
    (waiting releases the lock), then calls ``done(system, results, elapsed)``. The process is
    started with ``spawn`` (never a fork of a process with DDS threads), imports the model
    only, and ends when the node closes the pipe or is gone.
    """

    def __init__(self, done, logger):
        self._done, self._logger = done, logger
        self._lock = threading.Lock()
        self._send_lock = threading.Lock()
        self._job = None
        self._busy = False
        self._wake = threading.Event()
        self._closing = threading.Event()
        context = multiprocessing.get_context('spawn')
        self._pipe, child = context.Pipe()
        self._process = context.Process(target=serve, args=(child,), daemon=True,
                                        name='moor_monitor distances')
        self._process.start()
        child.close()
        self._thread = threading.Thread(target=self._run, name='moor_monitor distances',
                                        daemon=True)
        self._thread.start()

    @property
    def busy(self) -> bool:
        """A job is waiting or running."""
        with self._lock:
            return self._busy or self._job is not None

    def submit(self, job):
        """(system, equilibrium state, parameters, hints); replaces a job not yet started."""
        with self._lock:
            self._job = job
        self._wake.set()

    def close(self, timeout: float = 5.0):
        """End the thread and the process; a computation in progress is cancelled."""
        self._closing.set()
        self._wake.set()
        with self._send_lock:
            try:
                self._pipe.send(None)  # cancels a computation, then ends the loop
            except (OSError, ValueError):
                pass
        self._thread.join(timeout)
        self._process.join(timeout)
        if self._process.is_alive():
            self._process.terminate()  # our own child, by its PID
            self._process.join(timeout)
        self._pipe.close()

    def _run(self):
        while not self._closing.is_set():
            self._wake.wait()
            self._wake.clear()
            with self._lock:
                job, self._job = self._job, None
                self._busy = job is not None
            if job is None:
                continue
            system, state, names, hints = job
            try:
                with self._send_lock:
                    if self._closing.is_set():
                        return
                    self._pipe.send((system.scenario.source, state, names, hints))
                kind, payload, elapsed = self._pipe.recv()
                if kind == 'done' and not self._closing.is_set():
                    self._done(system, payload, elapsed)
                elif kind == 'failed':
                    self._logger.warning(f'distances failed: {payload}')
            except (EOFError, OSError, ValueError) as err:
                if not self._closing.is_set():
                    self._logger.error(f'distances worker ended: {type(err).__name__}: '
                                       f'{_one_line(err)}')
                return
            finally:
                with self._lock:
                    self._busy = False


def main(args=None):
    """Entry point of `moor_monitor`."""
    return run_node(MonitorNode, 'moor_monitor', args, errors=(MonitorSetupError,))


if __name__ == '__main__':
    sys.exit(main())
