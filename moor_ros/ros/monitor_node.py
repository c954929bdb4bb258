# Copyright 2026 moor_ros maintainers
# Licensed under the Apache License, Version 2.0
"""Stability monitor node: margin, region and eigenvalues of the equilibrium the vessel is near.

It follows ``/moor/scenario`` (or its own ``scenario`` parameter, for a real vessel), keeps only
the newest ``/moor/state`` (or, lacking one, ``/moor/vessel/odom`` + ``/moor/buoys``) and, on a
timer, finds the equilibrium near it, linearises there and publishes (docs/interface.md §5).

At a lower rate (``distance_rate``), a worker process computes how far the operating
parameters (``distance_parameters``, default current speed and direction) can move before the
region changes (:func:`moor_ros.model.catastrophe.distances.distances`, warm-started from its
previous answer), publishes them on ``/moor/stability/distances`` and turns the ``/diagnostics``
status WARN when one falls below its ``distance_warn.<parameter>`` threshold. The worker never
holds up the margin: the timer only hands it the newest equilibrium when it is idle.

On a real vessel (docs/interface.md §7) only ``/moor/vessel/odom`` is required: the buoys
then come from the model (their static positions under the measured pose), ``/moor/current``
(low-pass filtered) replaces the scenario's current when fresh, ``/moor/wind`` likewise the
scenario's wind, and ``/moor/lines/tension``
stands for fairlead load cells. The integrity part (:mod:`moor_ros.monitor.integrity`) identifies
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

import sys
import threading
import time

from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import PoseArray, Vector3Stamped
from moor_ros.model.assess import assess_near, MIN_BUDGET
from moor_ros.model.catastrophe.distances import check_parameters
from moor_ros.model.errors import ModelError, MonitorSetupError, one_line
from moor_ros.model.integrity.conditions import damaged_scenario
from moor_ros.model.integrity.signatures import expected_seconds
from moor_ros.model.scenario import load, parse
from moor_ros.model.system import MooringSystem
from moor_ros.monitor import estimate
from moor_ros.monitor.current import CurrentInUse, WindInUse
from moor_ros.monitor.distances import allowed_utilisation, LiveDistances
from moor_ros.monitor.integrity import Integrity, SIGNATURE_DURATION
from moor_ros.monitor.integrity_status import integrity_status
from moor_ros.monitor.plausibility import PlausibilityChecks
from moor_ros.monitor.stability_status import raise_for_checks, stability_status
from moor_ros.monitor.utilisation import line_utilisation, raise_status
from moor_ros.ros import convert, topics
from moor_ros.ros.live_input import LiveInput, state_vector
from moor_ros.ros.monitor_params import (check_setup, declare_parameters, identify_settings,
                                         mooring_frame, rates_refused, safety_factors)
from moor_ros.ros.run import run_node
from moor_ros.ros.sensors import SensorInputs
from nav_msgs.msg import Odometry
from rcl_interfaces.msg import SetParametersResult
from rclpy.node import Node
from std_msgs.msg import Float64, Float64MultiArray, String
from std_srvs.srv import Trigger
from visualization_msgs.msg import MarkerArray
import yaml

BUDGET_SHARE = 0.8  # share of the update period it may spend when that is longer
PUBLISHED = {  # what the monitor publishes: (type, topic, QoS)
    'margin': (Float64, topics.MARGIN, topics.RELIABLE_10),
    'region': (String, topics.REGION, topics.LATCHED),
    'eigenvalues': (Float64MultiArray, topics.EIGENVALUES, topics.RELIABLE_10),
    'diagnostics': (DiagnosticArray, topics.DIAGNOSTICS, topics.RELIABLE_10),
    'distances': (Float64MultiArray, topics.DISTANCES, topics.RELIABLE_10),
    'condition': (String, topics.INTEGRITY_CONDITION, topics.LATCHED),
    'conditions': (Float64MultiArray, topics.INTEGRITY_CONDITIONS, topics.RELIABLE_10),
    'utilisation': (Float64MultiArray, topics.LINE_UTILISATION, topics.RELIABLE_10),
    'estimate_markers': (MarkerArray, topics.ESTIMATE_MARKERS, topics.RELIABLE_1),
}


class MonitorNode(Node):
    """Publishes the stability margin and region of the live state's equilibrium."""

    def __init__(self, **kwargs):
        super().__init__('moor_monitor', namespace=kwargs.pop('namespace', topics.NAMESPACE),
                         **kwargs)
        declare_parameters(self)
        self.system = None  # the intact system of the scenario
        self._analysis = (None, None)  # ((scenario, condition), system) analysed
        self._scenario_text = None
        self._followed = (None, None)  # (system, rejection) from /moor/scenario
        self._pending = None  # the system of a scenario change being set
        self._previous = None
        self._analysed = None  # (system, equilibrium) of the last update
        self.updates = 0
        self.integrity_updates = 0
        self.last = None  # last published (region, margin)
        self._condition_label = None
        self.plausibility = PlausibilityChecks()
        self._pub = {key: self.create_publisher(*spec) for key, spec in PUBLISHED.items()}
        check_setup(self._value)
        self.sensors = SensorInputs(mooring_frame(self._value),
                                    self._value('current_time_constant'),
                                    self._value('wind_time_constant'))
        self.current = CurrentInUse(self.sensors, self._value)
        self.wind = WindInUse(self.sensors, self._value)
        self.inputs = LiveInput(self.sensors, lambda: self._value('stale_timeout'))
        self.integrity = Integrity(self.get_logger(), identify_settings(self._value, None),
                                   safety_factors(self._value))
        self.distances = LiveDistances(
            self.get_logger(), lambda: self._analysed[0] if self._analysed is not None else None,
            lambda *answer: self._pub['distances'].publish(convert.distances(*answer)))
        name = self._value('scenario')
        if name:
            self._use(MooringSystem(load(name)))
        self._scenario_topic = self.resolve_topic_name(topics.SCENARIO)
        self.create_subscription(String, topics.SCENARIO, self._on_scenario, topics.LATCHED)
        self.create_subscription(Float64MultiArray, topics.STATE, self.inputs.add_state,
                                 topics.RELIABLE_10)
        self.create_subscription(Odometry, topics.VESSEL_ODOM, self._on_odom, topics.RELIABLE_10)
        self.create_subscription(PoseArray, topics.BUOYS, self.inputs.add_buoys,
                                 topics.RELIABLE_10)
        self.create_subscription(Vector3Stamped, topics.CURRENT, self._on_current,
                                 topics.RELIABLE_10)
        self.create_subscription(Vector3Stamped, topics.WIND, self._on_wind, topics.RELIABLE_10)
        self.create_subscription(Float64MultiArray, topics.LINE_TENSION, self._on_tensions,
                                 topics.RELIABLE_10)
        self.add_on_set_parameters_callback(self._check_parameters)
        self.add_post_set_parameters_callback(self._apply_parameters)
        self.timer = self.create_timer(1.0 / self._value('update_rate'),
                                       self._update)
        self.distance_timer = None
        self._start_distance_timer()
        self.create_service(Trigger, '~/reset_integrity', self._reset_integrity)
        self.integrity_timer = None
        integrity_rate = self._value('integrity_rate')
        if integrity_rate > 0.0:
            self.integrity_timer = self.create_timer(1.0 / integrity_rate, self._update_integrity)

    def _value(self, name: str):
        return self.get_parameter(name).value

    def _start_distance_timer(self):
        if self.distance_timer is not None:
            self.destroy_timer(self.distance_timer)
            self.distance_timer = None
        rate = self._value('distance_rate')
        if rate > 0.0:
            self.distance_timer = self.create_timer(1.0 / rate, self._request_distances)

    def destroy_node(self):
        """Stop the worker processes (they abandon a computation in progress), then the node.

        Both at once, so that SIGTERM ends the node promptly even inside a long computation.
        """
        closing = [threading.Thread(target=part.close, name=f'moor_monitor close {k}')
                   for k, part in enumerate((self.distances, self.integrity))]
        for thread in closing:
            thread.start()
        for thread in closing:
            thread.join()
        return super().destroy_node()

    @property
    def publishers(self) -> list:
        """Return the node's publishers, to check that a recorder has subscribed to all."""
        return list(self._pub.values())

    # --- parameters ----------------------------------------------------------------------------

    def _check_parameters(self, params):
        new = {param.name: param.value for param in params}
        rates = [new.get(n, self._value(n)) for n in ('distance_rate', 'update_rate')]
        if ('distance_rate' in new or 'update_rate' in new) and rates_refused(*rates):
            return SetParametersResult(successful=False, reason=rates_refused(*rates))
        if 'distance_parameters' in new:
            try:
                check_parameters(new['distance_parameters'])
            except ModelError as err:
                return SetParametersResult(successful=False, reason=one_line(err))
        for param in params:
            if param.name == 'scenario':
                try:
                    system = MooringSystem(load(param.value)) if param.value else None
                except (ModelError, OSError) as err:
                    self._pending = None
                    return SetParametersResult(successful=False, reason=one_line(err))
                self._pending = (system,)
        return SetParametersResult(successful=True)

    def _apply_parameters(self, params):
        names = {param.name for param in params}
        if 'scenario' in names and self._pending is not None:
            (system,), self._pending = self._pending, None
            self._use(system if system is not None else self._followed[0])
        if 'update_rate' in names:
            self.destroy_timer(self.timer)
            self.timer = self.create_timer(1.0 / self._value('update_rate'),
                                           self._update)
        if 'distance_rate' in names:
            self._start_distance_timer()
        if 'distance_parameters' in names:
            self.distances.forget(hints=False)

    def _use(self, system):
        old = self.system
        self.system = system
        self._previous = None
        self._analysis = (None, None)
        if system is None or old is None or (old.scenario.name, old.dimension) != (
                system.scenario.name, system.dimension):
            self.distances.forget()  # another system: nothing to warm-start
        self.integrity.use(system, identify_settings(self._value, system))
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
                                    f'{one_line(err)}')
        if not self._value('scenario'):
            self._use(self._followed[0])
            if self._followed[1]:
                self._publish_unknown('ERROR', self._followed[1])

    def _on_odom(self, msg):
        accepted = self.sensors.add_odometry(msg, self.integrity.add)
        if accepted is not None:
            self.inputs.add_odometry(msg)

    def _on_current(self, msg):
        sample = self.sensors.add_current(msg)
        if sample is not None and self.current.measured_used():
            self.integrity.add(sample)

    def _on_wind(self, msg):
        sample = self.sensors.add_wind(msg)
        if sample is not None and self.wind.measured_used():
            self.integrity.add(sample)

    def _environment(self, base, source):
        """Return ``base`` under the current, then the wind, the analysis of ``source`` uses."""
        return self.wind.scenario(self.current.scenario(base, source), source)

    def _on_tensions(self, msg):
        sample = self.sensors.add_tensions(msg)
        if sample is not None:
            reason = self.integrity.add(sample)
            if reason:
                self.sensors.reject('tension', reason)

    # --- which system: the current in use, the identified condition ---------------------------

    def _analysis_system(self, source):
        """Return the system to analyse.

        The scenario's, under the current and wind in use (:meth:`CurrentInUse.scenario`), in the
        identified condition when the input is the sensors.
        """
        base = self.system
        if source in ('state', 'odometry'):
            return base  # a simulator's full state: its scenario is the truth
        scenario = self._environment(base.scenario, source)
        condition = self.integrity.condition
        key, system = self._analysis
        if key is not None and key[0] is scenario and key[1] == condition:
            return system
        system = MooringSystem(damaged_scenario(scenario, condition))
        if key is not None and key[1] != condition:
            self._previous = None  # another layout: nothing to start from
            self.distances.forget()
            self.get_logger().warning(f'analysing the mooring as {condition.label}')
        self._analysis = ((scenario, condition), system)
        return system

    # --- analysis ------------------------------------------------------------------------------

    def _update(self):
        if self.system is None:
            if self._followed[1] and not self._value('scenario'):
                self._publish_unknown('ERROR', self._followed[1])
            else:
                self._publish_unknown('STALE', f'waiting for a scenario on '
                                               f'{self._scenario_topic}')
            return
        live = self.inputs.newest()
        if live is None:
            self._publish_unknown('STALE', 'no state received yet')
            return
        source, msg, received = live
        age = time.monotonic() - received
        if age > self._value('stale_timeout'):
            self._publish_unknown('STALE', f'no state for {age:.1f} s')
            return
        try:
            system = self._analysis_system(source)
            x, t = state_vector(system, source, msg, self._previous)
        except ModelError as err:
            self._publish_unknown('ERROR', f'no analysis of the {source} input: '
                                           f'{one_line(err)}')
            return
        except ValueError as err:
            self._publish_unknown('ERROR', f'bad {source} input: {err}')
            return
        started = time.monotonic()
        budget = max(MIN_BUDGET, BUDGET_SHARE / self._value('update_rate'))
        try:
            result = assess_near(system, x, self._previous, budget)
        except (ModelError, ValueError, ArithmeticError) as err:
            self._publish_unknown('ERROR', f'equilibrium analysis failed: {one_line(err)}')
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
        condition = self.integrity.condition if source == 'sensors' else None
        level, message, values = stability_status(
            system, result, source, age, condition,
            {**self.current.values(system.scenario, source),
             **self.wind.values(system.scenario, source)},
            self._value('warn_margin'),
            self.distances.near(lambda name: self._value(f'distance_warn.{name}')))
        lines, level, message = self._utilisation(system, result.equilibrium.state, condition,
                                                  level, message, values)
        level, message = self._plausibility(system, result.equilibrium.state, condition, level,
                                            message, values)
        values['analysis_time_s'] = f'{time.monotonic() - started:.3f}'
        values.update(self.distances.values())
        rate = self._value('distance_rate')
        level, message = self.distances.raise_status(1.0 / rate if rate > 0.0 else 0.0, level,
                                                     message, values)
        self._pub['estimate_markers'].publish(convert.estimate_markers(estimate.estimate(
            self.system, system, x, lines, self.integrity.verdict if source == 'sensors' else None,
            source, st), t if t is not None else self.get_clock().now().nanoseconds * 1e-9))
        self._diagnose(level, message, values, t, lines)
        self.updates += 1
        self.last = (st.region, st.margin)

    def _utilisation(self, system, state, condition, level, message, values):
        """Publish the line utilisation and the per-line statuses.

        The stability status is raised to WARN/ERROR when a line is near or above its allowed
        utilisation.
        """
        share = self._value('utilisation_warn')
        util = line_utilisation(
            system, self.system.scenario, state, condition,
            self.sensors.fresh_tensions(self._value('stale_timeout')),
            safety_factors(self._value), share)
        self._pub['utilisation'].publish(convert.utilisation(list(util.names), util.model,
                                                             util.measured, util.allowed))
        level, message = raise_status(util, share, level, message, values)
        return list(util.statuses), level, message

    def _plausibility(self, system, state, condition, level, message, values):
        """Add the plausibility checks of the equilibrium (computed once per equilibrium)."""
        damaged = condition is not None and condition.damaged
        allowed = 1.0 / safety_factors(self._value)[1 if damaged else 0]
        found = self.plausibility.checks(self.system.scenario, system, state, allowed)
        return raise_for_checks(found, level, message, values)

    # --- integrity: which condition is the mooring in ------------------------------------------

    def _update_integrity(self):
        """Timer: keep the signatures current, update the verdict, publish it."""
        if self.system is None:
            return
        live = self.inputs.newest()
        odometry = self.sensors.odometry
        t = odometry[1].t if odometry is not None else None
        if live is not None and live[0] != 'sensors':
            self._publish_condition('unknown', None)
            self._diagnose_integrity(None, None, t, f'identification runs on sensor input '
                                                    f'only (the input is {live[0]})')
            return
        self.integrity.request(self._environment(self.system.scenario, 'sensors'))
        verdict = self.integrity.update(t) if t is not None else None
        self._publish_condition(verdict.label if verdict is not None else 'unknown', verdict)
        sig = self.integrity.signatures
        if sig is not None:
            self._pub['conditions'].publish(convert.integrity_conditions(
                [item.summary for item in sig.items],
                verdict.residuals if verdict is not None else {}))
        self._diagnose_integrity(verdict, sig, t)
        self.integrity_updates += 1

    def _reset_integrity(self, request, response):
        """Service ``~/reset_integrity``: learn again from the nominal scenario."""
        response.success, response.message = self.integrity.reset()
        return response

    def _publish_condition(self, label, verdict):
        if label == self._condition_label:
            return
        self._condition_label = label
        self._pub['condition'].publish(String(data=label))
        if verdict is not None and verdict.state == 'identified':
            self.get_logger().warning(f'integrity: {label} ({verdict.message})')

    def _signatures_expected(self):
        """About how long the signatures of the present scenario take [s], or None."""
        if self.system is None:
            return None
        return expected_seconds(self.system.scenario, SIGNATURE_DURATION)

    def _diagnose_integrity(self, verdict, sig, t, why='no odometry yet'):
        level, message, values = integrity_status(self.integrity.snapshot(
            verdict=verdict, signatures=sig, why=why,
            stability=self._analysed[1].stability if self._analysed is not None else None,
            expected_s=self._signatures_expected() if sig is None else None))
        values['current_source'] = self.current.source_text('sensors')
        values['current_age_s'] = f'{self.sensors.current_age():.3f}'
        values['wind_source'] = self.wind.source_text('sensors')
        values['wind_age_s'] = f'{self.sensors.wind_age():.3f}'
        values.update(self.sensors.rejection_values())
        name = self.system.scenario.name
        # sensor time only: zero until the first odometry (docs/interface.md §5)
        self._pub['diagnostics'].publish(convert.diagnostics(
            'moor_monitor: integrity', name, level, message, values, t if t is not None else 0.0))

    # --- distances to the stability boundary (worker process) ----------------------------------

    def _request_distances(self):
        """Timer: hand the newest equilibrium to the worker if it is idle."""
        if self._analysed is not None:
            system, equilibrium = self._analysed
            condition = self.integrity.condition if system is not self.system else None
            self.distances.request(system, equilibrium, self._value('distance_parameters'),
                                   allowed_utilisation(safety_factors(self._value), condition))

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


def main(args=None):
    """Entry point of `moor_monitor`."""
    return run_node(MonitorNode, 'moor_monitor', args, errors=(MonitorSetupError,))


if __name__ == '__main__':
    sys.exit(main())
