# Copyright 2026 moor_ros maintainers
# Licensed under the Apache License, Version 2.0
"""Stability monitor node: margin, region and eigenvalues of the equilibrium the vessel is near.

It follows ``/moor/scenario`` (or its own ``scenario`` parameter, for a real vessel), keeps only
the newest ``/moor/state`` (or, lacking one, ``/moor/vessel/odom`` + ``/moor/buoys``) and, on a
timer, finds the equilibrium near it, linearises there and publishes (DESIGN §5).
"""

import math
import sys
import time

from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import PoseArray
from nav_msgs.msg import Odometry
import rclpy
from rclpy.exceptions import ParameterException
from rclpy.executors import ExternalShutdownException
from rclpy.node import Node
from std_msgs.msg import Float64, Float64MultiArray, String

from moor_ros.model.assess import assess
from moor_ros.model.errors import ModelError
from moor_ros.model.scenario import load, parse
from moor_ros.model.system import MooringSystem
from moor_ros.ros import convert, topics
from moor_ros.ros.params import double, text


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
        else:
            self.create_subscription(String, topics.SCENARIO, self._on_scenario, topics.LATCHED)
        self.create_subscription(Float64MultiArray, topics.STATE, self._on_state,
                                 topics.RELIABLE_10)
        self.create_subscription(Odometry, topics.VESSEL_ODOM, self._on_odom, topics.RELIABLE_10)
        self.create_subscription(PoseArray, topics.BUOYS, self._on_buoys, topics.RELIABLE_10)
        self.timer = self.create_timer(1.0 / self.get_parameter('update_rate').value,
                                       self._update)

    @property
    def publishers(self) -> list:
        """The node's publishers (to check that a recorder has subscribed to all)."""
        return list(self._pub.values())

    # --- inputs: keep only the newest ----------------------------------------------------------

    def _on_scenario(self, msg):
        if msg.data == self._scenario_text:
            return
        self._scenario_text = msg.data
        try:
            self.system = MooringSystem(parse(convert.scenario_from_message(msg)))
            self._previous = None
            self.get_logger().info(f'following scenario {self.system.scenario.name}')
        except (ModelError, ValueError) as err:
            self.system = None
            self._publish_unknown('ERROR', f'scenario on {topics.SCENARIO} rejected: {err}')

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
            self._publish_unknown('STALE', f'waiting for a scenario on {topics.SCENARIO}')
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
        result = assess(self.system, x, self._previous)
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
                  'state_age_s': f'{age:.3f}', 'scenario': self.system.scenario.name}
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
    finally:
        if node is not None:
            node.destroy_node()
        rclpy.try_shutdown()
    return 0


if __name__ == '__main__':
    sys.exit(main())
