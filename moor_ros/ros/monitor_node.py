# Copyright 2026 moor_ros maintainers
# Licensed under the Apache License, Version 2.0
"""Stability monitor node: margin, region and eigenvalues of the equilibrium the vessel is near.

It follows ``/moor/scenario`` (or its own ``scenario`` parameter, for a real vessel), keeps only
the newest ``/moor/state`` (or, lacking one, ``/moor/vessel/odom`` + ``/moor/buoys``) and, on a
timer, finds the equilibrium near it, linearises there and publishes (docs/interface.md §5).

At a lower rate (``distance_rate``), a worker process computes how far the operating
parameters (``distance_parameters``, default current speed and direction) can move before the
region changes (:func:`moor_ros.model.distances.distances`, warm-started from its previous
answer), publishes them on ``/moor/stability/distances`` and turns the ``/diagnostics`` status
WARN when one falls below its ``distance_warn.<parameter>`` threshold. The worker never holds up
the margin: the timer only hands it the newest equilibrium when it is idle.

On a real vessel (docs/interface.md §7) only ``/moor/vessel/odom`` is required: the buoys
then come from the model (their static positions under the measured pose), ``/moor/current``
(low-pass filtered) replaces the scenario's current when fresh, and ``/moor/lines/tension``
stands for fairlead load cells. The integrity part (:mod:`moor_ros.ros.integrity`) identifies
a failed line or a lost buoy from these sensors; once identified, margin, region, distances
and line utilisation are the damaged mooring's. Odometry or current in another frame than
``navigation_frame``, non-finite samples and navigation jumps are ignored with the reason on
``/diagnostics`` and never reach a verdict.

Bad input never stops the node: a malformed or non-finite state, a rejected scenario, a state
far from any equilibrium or a failed analysis publishes region ``unknown`` and ERROR on
``/diagnostics`` with the reason, and the next good input is analysed as usual. Live changes
of ``scenario`` are checked (loaded and built) before they are accepted; a bad one is refused
with the reason and nothing changes.
"""

import math
import sys
import time

from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import PoseArray, Vector3Stamped
from nav_msgs.msg import Odometry
from rcl_interfaces.msg import SetParametersResult
from rclpy.node import Node
from std_msgs.msg import Float64, Float64MultiArray, String
import yaml

from moor_ros.model.assess import assess_near, MIN_BUDGET, state_from_pose
from moor_ros.model.conditions import damaged_scenario, line_utilisations
from moor_ros.model.diagnostics import dissipativity
from moor_ros.model.distances import check_parameters, present_value, serve
from moor_ros.model.errors import ModelError, SetupError
from moor_ros.model.identify import IdentifySettings
from moor_ros.model.parameters import CANONICAL, PARAMETERS
from moor_ros.model.scenario import load, parse
from moor_ros.model.signatures import with_current
from moor_ros.model.system import MooringSystem
from moor_ros.ros import convert, topics
from moor_ros.ros.integrity import Integrity
from moor_ros.ros.params import distance_warn_descriptor, double, text, text_array
from moor_ros.ros.run import run_node
from moor_ros.ros.sensors import SensorInputs
from moor_ros.ros.worker import ModelWorker

BUDGET_SHARE = 0.8  # share of the update period it may spend when that is longer
CURRENT_SOURCES = ('auto', 'measured', 'scenario')
CURRENT_REBUILD = 0.005  # [m/s] the analysis follows the filtered current in steps this small
INTEGRITY_SETTINGS = {  # parameter: (IdentifySettings field, description)
    'integrity.min_shift': ('min_shift', 'smallest shift of the mean position (heading scaled '
                                         'by half the hull length) that is an event [m]'),
    'integrity.min_tension_change': ('min_tension_change', 'smallest relative fairlead '
                                                           'tension change that is an event [-]'),
    'integrity.pose_time_constant': ('pose_time_constant', 'low-pass time constant of '
                                                           'position, heading, tensions [s]'),
    'integrity.baseline_lag': ('baseline_lag', 'the baseline is the filtered pose this long '
                                               'ago [s]'),
    'integrity.confirm_time': ('confirm_time', 'a verdict must hold this long [s]'),
    'integrity.model_allowance': ('model_allowance', "tolerated error of a predicted shift's "
                                                     'size, relative [-]'),
}


class MonitorSetupError(SetupError):
    """Parameters given at start that do not fit together."""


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
        for name, parameter in PARAMETERS.items():
            self.declare_parameter(f'distance_warn.{name}', parameter.warn,
                                   distance_warn_descriptor(name))
        self._declare_field_parameters()
        self.system = None  # the intact system of the scenario
        self._analysis = (None, None)  # (key, system): intact + measured current + condition
        self._scenario_text = None
        self._followed = (None, None)  # (system, rejection) from /moor/scenario
        self._pending = None  # the system of a scenario change being set
        self._state = None  # (source, message(s), wall receive time)
        self._odom = None
        self._previous = None
        self._analysed = None  # (system, equilibrium) of the last update
        self.updates = 0
        self.integrity_updates = 0
        self.last = None  # last published (region, margin)
        self.distances = None  # newest (results, present values, wall time, elapsed)
        self.distance_updates = 0
        self._hints = {}
        self._condition_label = None
        self._pub = {
            'margin': self.create_publisher(Float64, topics.MARGIN, topics.RELIABLE_10),
            'region': self.create_publisher(String, topics.REGION, topics.LATCHED),
            'eigenvalues': self.create_publisher(Float64MultiArray, topics.EIGENVALUES,
                                                 topics.RELIABLE_10),
            'diagnostics': self.create_publisher(DiagnosticArray, topics.DIAGNOSTICS,
                                                 topics.RELIABLE_10),
            'distances': self.create_publisher(Float64MultiArray, topics.DISTANCES,
                                               topics.RELIABLE_10),
            'condition': self.create_publisher(String, topics.INTEGRITY_CONDITION,
                                               topics.LATCHED),
            'conditions': self.create_publisher(Float64MultiArray, topics.INTEGRITY_CONDITIONS,
                                                topics.RELIABLE_10),
            'utilisation': self.create_publisher(Float64MultiArray, topics.LINE_UTILISATION,
                                                 topics.RELIABLE_10),
        }
        rate, update = (self.get_parameter(n).value for n in ('distance_rate', 'update_rate'))
        if rate > update:
            raise MonitorSetupError(f'distance_rate = {rate:g} Hz: must be at most '
                                    f'update_rate = {update:g} Hz')
        check_parameters(self.get_parameter('distance_parameters').value)
        source = self.get_parameter('current_source').value
        if source not in CURRENT_SOURCES:
            raise MonitorSetupError(f'current_source = {source!r}: must be one of '
                                    f'{", ".join(CURRENT_SOURCES)}')
        frame = convert.MooringFrame(self.get_parameter('navigation_frame').value,
                                     (self.get_parameter('mooring_frame.x').value,
                                      self.get_parameter('mooring_frame.y').value),
                                     self.get_parameter('mooring_frame.rotation').value)
        self.sensors = SensorInputs(frame, self.get_parameter('current_time_constant').value)
        self.integrity = Integrity(self.get_logger(), self._identify_settings(None),
                                   (self.get_parameter('safety_factor.intact').value,
                                    self.get_parameter('safety_factor.damaged').value))
        self._worker = ModelWorker(serve, self._on_distances, self.get_logger(),
                                   'moor_monitor distances')
        name = self.get_parameter('scenario').value
        if name:
            self._use(MooringSystem(load(name)))
        self._scenario_topic = self.resolve_topic_name(topics.SCENARIO)
        self.create_subscription(String, topics.SCENARIO, self._on_scenario, topics.LATCHED)
        self.create_subscription(Float64MultiArray, topics.STATE, self._on_state,
                                 topics.RELIABLE_10)
        self.create_subscription(Odometry, topics.VESSEL_ODOM, self._on_odom, topics.RELIABLE_10)
        self.create_subscription(PoseArray, topics.BUOYS, self._on_buoys, topics.RELIABLE_10)
        self.create_subscription(Vector3Stamped, topics.CURRENT, self._on_current,
                                 topics.RELIABLE_10)
        self.create_subscription(Float64MultiArray, topics.LINE_TENSION, self._on_tensions,
                                 topics.RELIABLE_10)
        self.add_on_set_parameters_callback(self._check_parameters)
        self.add_post_set_parameters_callback(self._apply_parameters)
        self.timer = self.create_timer(1.0 / self.get_parameter('update_rate').value,
                                       self._update)
        self.distance_timer = None
        self._start_distance_timer()
        self.integrity_timer = None
        integrity_rate = self.get_parameter('integrity_rate').value
        if integrity_rate > 0.0:
            self.integrity_timer = self.create_timer(1.0 / integrity_rate, self._update_integrity)

    def _declare_field_parameters(self):
        """The parameters of a real vessel's sensors and of the integrity part."""
        self.declare_parameter('navigation_frame', convert.ODOM_FRAME, text(
            'frame_id odometry and current must come in (others are refused)', read_only=True))
        for axis in ('x', 'y'):
            self.declare_parameter(f'mooring_frame.{axis}', 0.0, double(
                f'{axis} of the mooring frame origin in the navigation frame [m]', -1e7, 1e7,
                read_only=True))
        self.declare_parameter('mooring_frame.rotation', 0.0, double(
            'mooring frame x axis from the navigation frame x axis, counter-clockwise [deg]',
            -360.0, 360.0, read_only=True))
        self.declare_parameter('current_source', 'auto', text(
            'auto: the measured /moor/current when fresh (scenario current with /moor/state '
            'input); measured; scenario'))
        self.declare_parameter('current_time_constant', 300.0, double(
            'low-pass time constant of the measured current, sensor time [s]', 1.0, 86400.0,
            read_only=True))
        self.declare_parameter('current_timeout', 10.0, double(
            'the measured current is stale after this long without a sample, wall time [s]',
            0.01, 3600.0))
        self.declare_parameter('integrity_rate', 1.0, double(
            'rate of the failure identification, wall time [Hz]; 0: off', 0.0, 100.0,
            read_only=True))
        self.declare_parameter('safety_factor.intact', 1.67, double(
            'safety factor on the breaking strength, intact (allowed utilisation 1/SF) [-]',
            1.0, 10.0, read_only=True))
        self.declare_parameter('safety_factor.damaged', 1.25, double(
            'safety factor on the breaking strength, one line damaged [-]', 1.0, 10.0,
            read_only=True))
        self.declare_parameter('utilisation_warn', 0.9, double(
            "WARN when a line's utilisation exceeds this share of the allowed [-]", 0.0, 1.0))
        defaults = IdentifySettings()
        for name, (field, what) in INTEGRITY_SETTINGS.items():
            self.declare_parameter(name, float(getattr(defaults, field)),
                                   double(what, 1e-6, 1e6, read_only=True))

    def _identify_settings(self, system) -> IdentifySettings:
        values = {field: self.get_parameter(name).value
                  for name, (field, _) in INTEGRITY_SETTINGS.items()}
        if system is not None:
            values['heading_length'] = 0.5 * system.scenario.vessel.hull.length
        return IdentifySettings(**values)

    def _start_distance_timer(self):
        if self.distance_timer is not None:
            self.destroy_timer(self.distance_timer)
            self.distance_timer = None
        rate = self.get_parameter('distance_rate').value
        if rate > 0.0:
            self.distance_timer = self.create_timer(1.0 / rate, self._request_distances)

    def destroy_node(self):
        """Stop the worker processes (they abandon a computation in progress), then the node."""
        self._worker.close()
        self.integrity.close()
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
        self._analysis = (None, None)
        if system is None or old is None or (old.scenario.name, old.dimension) != (
                system.scenario.name, system.dimension):
            self._hints, self.distances = {}, None  # another system: nothing to warm-start
        self.integrity.use(system, self._identify_settings(system))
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
        accepted = self.sensors.add_odometry(msg, self.integrity.add_pose)
        if accepted is not None:
            self._odom = msg

    def _on_buoys(self, msg):
        recent_state = self._state is not None and self._state[0] == 'state' and \
            time.monotonic() - self._state[2] < self.get_parameter('stale_timeout').value
        if self._odom is not None and not recent_state:
            self._state = ('odometry', (self._odom, msg), time.monotonic())

    def _on_current(self, msg):
        current = self.sensors.add_current(msg)
        if current is not None and self._measured_current_used():
            self.integrity.add_current(self.sensors.current[1], current)

    def _on_tensions(self, msg):
        accepted = self.sensors.add_tensions(msg)
        if accepted is not None:
            reason = self.integrity.add_tensions(*accepted)
            if reason:
                self.sensors._reject('tension', reason)

    # --- which input, which current, which condition --------------------------------------------

    def _input(self):
        """(source, data, wall receive time) of the newest input: a full state or odometry
        with buoys while they are fresh, else odometry alone (``sensors``); None when there is
        none."""
        timeout = self.get_parameter('stale_timeout').value
        odometry = self.sensors.odometry
        if self._state is not None and (time.monotonic() - self._state[2] <= timeout
                                        or odometry is None):
            return self._state
        if odometry is not None:
            return ('sensors', odometry, odometry[0])
        return None

    def _measured_current_used(self, source=None) -> bool:
        choice = self.get_parameter('current_source').value
        if choice == 'scenario' or self.sensors.filtered_current() is None:
            return False
        if self.sensors.current_age() > self.get_parameter('current_timeout').value:
            return False
        return choice == 'measured' or source != 'state'

    def _current_used(self, source) -> tuple:
        """(speed [m/s], direction [rad], measured) of the current the analysis of ``source``
        uses: the filtered measured one when it is used, else the scenario's."""
        if self._measured_current_used(source):
            cx, cy = self.sensors.filtered_current()
            return math.hypot(cx, cy), math.atan2(cy, cx), True
        scenario = self.system.scenario
        return scenario.current_speed, scenario.current_direction, False

    def _current_values(self, system, source) -> dict:
        """Diagnostic values of the current the analysis uses."""
        measured = self._measured_current_used(source)
        sc = system.scenario
        return {'current_source': 'measured (filtered)' if measured else 'scenario',
                'current_speed_used': f'{sc.current_speed:.6f}',
                'current_direction_used_deg': f'{math.degrees(sc.current_direction):.4f}',
                'current_age_s': f'{self.sensors.current_age():.3f}'}

    def _analysis_system(self, source):
        """The system to analyse: the scenario's, under the measured current when it is used,
        in the identified condition when the input is the sensors."""
        base = self.system
        if source in ('state', 'odometry'):
            return base  # a simulator's full state: its scenario is the truth
        speed, direction, measured = self._current_used(source)
        condition = self.integrity.condition
        key, system = self._analysis
        # the analysis follows the measured current in small steps; the scenario's is used as is
        if key is not None and key[0] is base and key[1] == condition and (
                math.hypot(key[2] * math.cos(key[3]) - speed * math.cos(direction),
                           key[2] * math.sin(key[3]) - speed * math.sin(direction))
                <= CURRENT_REBUILD if measured else (key[2], key[3]) == (speed, direction)):
            return system
        scenario = base.scenario
        if (speed, direction) != (scenario.current_speed, scenario.current_direction):
            scenario = with_current(scenario, speed, direction)
        system = MooringSystem(damaged_scenario(scenario, condition))
        if key is not None and key[1] != condition:
            self._previous = None  # another layout: nothing to start from
            self._hints, self.distances = {}, None
            self.get_logger().warning(f'analysing the mooring as {condition.label}')
        self._analysis = ((base, condition, speed, direction), system)
        return system

    # --- analysis ------------------------------------------------------------------------------

    def _update(self):
        if self.system is None:
            if self._followed[1] and not self.get_parameter('scenario').value:
                self._publish_unknown('ERROR', self._followed[1])
            else:
                self._publish_unknown('STALE', f'waiting for a scenario on '
                                               f'{self._scenario_topic}')
            return
        live = self._input()
        if live is None:
            self._publish_unknown('STALE', 'no state received yet')
            return
        source, msg, received = live
        age = time.monotonic() - received
        if age > self.get_parameter('stale_timeout').value:
            self._publish_unknown('STALE', f'no state for {age:.1f} s')
            return
        try:
            system = self._analysis_system(source)
            if source == 'state':
                x, t = convert.state_from_message(system, msg), None
            elif source == 'odometry':
                x = convert.state_from_odometry(system, *msg)
                t = convert.seconds(msg[0].header.stamp)
            else:
                _, t, pose, velocity = msg
                previous = self._previous.state if self._previous is not None else None
                x = state_from_pose(system, pose, velocity, previous)
        except ModelError as err:
            self._publish_unknown('ERROR', f'no analysis of the {source} input: '
                                           f'{_one_line(err)}')
            return
        except ValueError as err:
            self._publish_unknown('ERROR', f'bad {source} input: {err}')
            return
        started = time.monotonic()
        budget = max(MIN_BUDGET, BUDGET_SHARE / self.get_parameter('update_rate').value)
        try:
            result = assess_near(system, x, self._previous, budget)
        except (ModelError, ValueError, ArithmeticError) as err:
            self._publish_unknown('ERROR', f'equilibrium analysis failed: {_one_line(err)}')
            return
        if not result.ok:
            self._publish_unknown('ERROR', result.message)
            return
        self._previous = result.equilibrium
        self._analysed = (system, result.equilibrium)
        st = result.stability
        self._pub['margin'].publish(convert.margin(st.margin))
        self._pub['region'].publish(convert.region(st.region))
        self._pub['eigenvalues'].publish(convert.eigenvalues(st.eigenvalues))
        warn = self.get_parameter('warn_margin').value
        condition = self.integrity.condition if source == 'sensors' else None
        named = f'{condition.label} mooring: ' if condition is not None and \
            condition.damaged else ''
        if st.region != 'I':
            kind = 'static' if st.region == 'II' else 'dynamic'
            level, message = 'ERROR', f'{named}region {st.region}: {kind} loss of stability'
        elif st.margin < warn:
            level, message = 'WARN', f'{named}region I, small margin {st.margin:.3e} 1/s'
        else:
            level, message = 'OK', f'{named}region I, margin {st.margin:.3e} 1/s'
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
                  'state_age_s': f'{age:.3f}', 'scenario': system.scenario.name,
                  'condition': condition.label if condition is not None else 'as the scenario',
                  'newton_iterations': result.equilibrium.iterations}
        values.update(self._current_values(system, source))
        energy = dissipativity(system, eq, jacobian=st.jacobian)
        values.update({'dissipativity': f'{energy.minimum:.6e}',
                       'dissipative': energy.dissipative})
        if not energy.dissipative and level == 'OK':
            level, message = 'WARN', (f'{message}; the drag formulation can inject energy '
                                      f'(dissipativity {energy.minimum:.3e} kg/s)')
        lines, level, message = self._utilisation(system, eq, condition, level, message, values)
        values['analysis_time_s'] = f'{time.monotonic() - started:.3f}'
        values.update(self._distance_values())
        self._diagnose(level, message, values, t, lines)
        self.updates += 1
        self.last = (st.region, st.margin)

    def _utilisation(self, system, state, condition, level, message, values):
        """Publish the line utilisation; per-line statuses, and the stability status raised to
        WARN/ERROR when a line is near or above its allowed utilisation."""
        damaged = condition is not None and condition.damaged
        factor = self.get_parameter('safety_factor.damaged' if damaged else
                                    'safety_factor.intact').value
        allowed = 1.0 / factor
        try:
            model = line_utilisations(system, state)
        except ModelError:
            model = {}
        names = [spec.name for spec in self.system.scenario.lines]
        failed = set(condition.failed_lines) if damaged else set()
        model.update(dict.fromkeys(failed, 0.0))  # a broken line carries nothing
        strength = {spec.name: spec.chain.breaking_strength
                    for spec in self.system.scenario.lines}
        measured = {}
        tensions = self.sensors.fresh_tensions(self.get_parameter('stale_timeout').value)
        for name, tension in (tensions or {}).items():
            if strength.get(name):
                measured[name] = tension / strength[name]
        self._pub['utilisation'].publish(convert.utilisation(names, model, measured, allowed))
        share = self.get_parameter('utilisation_warn').value
        statuses, worst = [], (None, -1.0)
        for name in names:
            known = [u for u in (model.get(name), measured.get(name))
                     if u is not None and math.isfinite(u)]
            peak = max(known) if known else math.nan
            if known and peak > worst[1] and name not in failed:
                worst = (name, peak)
            if name in failed:
                line_level, text = 'OK', 'failed: carries nothing'
            elif not known:
                line_level, text = 'STALE', 'no breaking strength'
            elif peak > allowed:
                line_level, text = 'ERROR', f'utilisation {peak:.3f} above allowed {allowed:.3f}'
            elif peak > share * allowed:
                line_level, text = 'WARN', f'utilisation {peak:.3f} near allowed {allowed:.3f}'
            else:
                line_level, text = 'OK', f'utilisation {peak:.3f} of allowed {allowed:.3f}'
            statuses.append((f'moor_monitor: line {name}', line_level, text, {
                'utilisation_model': f'{model.get(name, math.nan):.5f}',
                'utilisation_measured': f'{measured.get(name, math.nan):.5f}',
                'allowed': f'{allowed:.5f}'}))
        if worst[0] is not None:
            values.update({'max_utilisation_line': worst[0],
                           'max_utilisation': f'{worst[1]:.5f}',
                           'allowed_utilisation': f'{allowed:.5f}'})
            text = f'{worst[0]} utilisation {worst[1]:.3f} (allowed {allowed:.3f})'
            if worst[1] > allowed:
                level, message = 'ERROR', f'{message}; {text}: above the allowed'
            elif worst[1] > share * allowed and level == 'OK':
                level, message = 'WARN', f'{message}; {text}: near the allowed'
        return statuses, level, message

    # --- integrity: which condition is the mooring in ------------------------------------------

    def _update_integrity(self):
        """Timer: keep the signatures current, update the verdict, publish it."""
        if self.system is None:
            return
        live = self._input()
        odometry = self.sensors.odometry
        t = odometry[1] if odometry is not None else None
        if live is not None and live[0] != 'sensors':
            self._publish_condition('unknown', None)
            self._diagnose_integrity(None, None, t, f'identification runs on sensor input '
                                                    f'only (the input is {live[0]})')
            return
        speed, direction, _ = self._current_used('sensors')
        self.integrity.request(self.system.scenario, speed, direction)
        verdict = self.integrity.update(t) if t is not None else None
        self._publish_condition(verdict.label if verdict is not None else 'unknown', verdict)
        sig = self.integrity.signatures
        if sig is not None:
            self._pub['conditions'].publish(convert.integrity_conditions(
                [item.summary for item in sig.items],
                verdict.residuals if verdict is not None else {}))
        self._diagnose_integrity(verdict, sig, t)
        self.integrity_updates += 1

    def _publish_condition(self, label, verdict):
        if label == self._condition_label:
            return
        self._condition_label = label
        self._pub['condition'].publish(String(data=label))
        if verdict is not None and verdict.state == 'identified':
            self.get_logger().warning(f'integrity: {label} ({verdict.message})')

    def _diagnose_integrity(self, verdict, sig, t, why='no odometry yet'):
        values = {'condition': verdict.label if verdict is not None else 'unknown',
                  'state': verdict.state if verdict is not None else 'learning'}
        if verdict is None:
            level, message = 'STALE', why
        else:
            values.update({
                'first_reached_s': f'{verdict.first_reached:.3f}',
                'declared_s': f'{verdict.declared:.3f}',
                'event_s': f'{verdict.event_time:.3f}',
                'shift_x_m': f'{verdict.shift[0]:.3f}', 'shift_y_m': f'{verdict.shift[1]:.3f}',
                'shift_yaw_deg': f'{math.degrees(verdict.shift[2]):.4f}',
                'candidates': ','.join(verdict.candidates)})
            values.update({f'residual.{k}': f'{r:.4f}' for k, r in verdict.residuals.items()})
            values['undetectable'] = '; '.join(f'{k}: {why}' for k, why in
                                               verdict.undetectable.items()) or 'none'
            values['confusable'] = '; '.join(
                f'{k} ~ ' + ', '.join(f'{o} ({r:.2f})' for o, r in near.items())
                for k, near in verdict.confusable.items()) or 'none'
            level = {'identified': 'ERROR', 'unexplained': 'WARN', 'event': 'WARN',
                     'learning': 'STALE'}.get(verdict.state, 'OK')
            message = verdict.message
            if verdict.state == 'identified' and self._analysed is not None:
                st = self._analysed[1].stability
                message = (f'{verdict.label}: damaged mooring in region {st.region}, margin '
                           f'{st.margin:.3e} 1/s')
        if sig is not None:
            values['signatures_current_speed'] = f'{sig.current[0]:.4f}'
            values['signatures_time_s'] = f'{sig.elapsed:.2f}'
        elif self.integrity.failure:
            level, message = 'ERROR', f'no condition signatures: {self.integrity.failure}'
        values['current_source'] = 'measured (filtered)' if self._measured_current_used(
            'sensors') else 'scenario'
        values['current_age_s'] = f'{self.sensors.current_age():.3f}'
        values.update(self.sensors.rejection_values())
        name = self.system.scenario.name
        when = t if t is not None else self.get_clock().now().nanoseconds * 1e-9
        self._pub['diagnostics'].publish(convert.diagnostics(
            'moor_monitor: integrity', name, level, message, values, when))

    # --- distances to the stability boundary (worker process) ----------------------------------

    def _request_distances(self):
        """Timer: hand the newest equilibrium to the worker if it is idle."""
        if self._analysed is None or self._worker.busy:
            return
        system, equilibrium = self._analysed
        names = tuple(self.get_parameter('distance_parameters').value)
        self._worker.submit(system, (system.scenario.source, equilibrium.state, names,
                                     dict(self._hints)))

    def _on_distances(self, system, results, elapsed):
        """Worker: publish an answer (from the worker's thread)."""
        present = {}
        for d in results:
            try:
                present[d.parameter] = present_value(system.scenario.source, d.parameter)
            except ModelError:
                present[d.parameter] = float('nan')
        now = self._analysed[0] if self._analysed is not None else None
        if system is not now and (now is None or now.dimension != system.dimension
                                  or now.scenario.name != system.scenario.name):
            return  # the scenario or the condition was replaced meanwhile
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
        self._analysed = None
        self._pub['region'].publish(convert.region('unknown'))
        self._diagnose(level, message, {'region': 'unknown'})
        self.last = ('unknown', float('nan'))

    def _diagnose(self, level, message, values, t=None, more=()):
        name = self.system.scenario.name if self.system is not None else ''
        when = t if t is not None else self.get_clock().now().nanoseconds * 1e-9
        self._pub['diagnostics'].publish(convert.diagnostics(
            'moor_monitor: stability', name, level, message, values, when, more))


def _one_line(err) -> str:
    return ' '.join(str(err).split())


def main(args=None):
    """Entry point of `moor_monitor`."""
    return run_node(MonitorNode, 'moor_monitor', args, errors=(MonitorSetupError,))


if __name__ == '__main__':
    sys.exit(main())
