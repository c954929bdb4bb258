# Copyright 2026 moor_ros maintainers
# Licensed under the Apache License, Version 2.0
"""The identifier against an independent truth: MoorDyn 2.7 lines, a hull that is not ours.

The short CI case of the MoorDyn-truth harness (test/truth/, docs/validation.md "MoorDyn
truth"): paper-g2, line3 failed at 400 s, load cells, seed 1. The full table is offline
(``test/truth/table.py``).
"""

import math
import subprocess
import sys
import time

from graph_helpers import closing, Listener, node_process, processes
from moor_ros.bag import BagReader
from moor_ros.model.integrity.conditions import Condition, INTACT
from moor_ros.model.integrity.field import SensorNoise
from moor_ros.ros import topics
from moor_ros.ros.dds import loopback_environment
from nav_msgs.msg import Odometry
import numpy as np
import pytest
from rclpy.serialization import deserialize_message
from std_msgs.msg import String
from truth.bag import ODOM, TENSION, write_bag
from truth.evaluate import identify
from truth.harness import _key, Hull, run_case, SlowCurrent, trajectory, TruthSettings

pytestmark = pytest.mark.timeout(600)

AT_S = 400.0
DURATION_S = 600.0
LIVE_AT_S = 900.0  # 45 s of wall time at --rate 20: the monitor's signatures (wall time) first
LIVE_DURATION_S = 1500.0
LOAD_CELL_LIMIT_S = 180.0  # issue 18: with load cells, every condition within 3 min


def test_the_truth_hull_tables_are_symmetric_and_oppose_a_head_current():
    hull = Hull.load()
    cx, cy, cn = hull.coefficients(math.pi)  # head current: the water flows toward the stern
    assert cx < 0.0
    assert (cy, cn) == pytest.approx((0.0, 0.0), abs=1e-12)
    for alpha in (0.3, 1.2, 2.5):
        a, b = hull.coefficients(alpha), hull.coefficients(-alpha)
        assert (b[0], b[1], b[2]) == pytest.approx((a[0], -a[1], -a[2]), rel=1e-12)
    assert hull.coefficients(math.pi / 2)[1] > 0.5  # beam flow: the lateral peak (~0.65)


def test_the_slowly_varying_current_stays_in_its_band_and_is_keyed_by_its_seed():
    drift = SlowCurrent(seed=3)
    at = drift.function(1.0, 180.0)
    t = np.arange(-300.0, 21600.0, 30.0)
    speed, direction = np.array([at(x) for x in t]).T
    assert np.all(np.abs(speed - 1.0) <= 0.12 + 1e-12)
    assert np.all(np.abs(direction - 180.0) <= 12.0 + 1e-9)
    assert speed.max() - speed.min() > 0.08  # it does drift
    # and slowly: no faster than its shortest period allows (20 min: 3.8 % a minute)
    assert np.abs(np.diff(speed)).max() <= 30.0 * 0.12 * 2.0 * math.pi / 1200.0
    assert at(1234.5) == SlowCurrent(seed=3).function(1.0, 180.0)(1234.5)

    # the truth's cache key: the drift's seed is in it, the sensors' noise is not
    def key(drift, noise=SensorNoise()):
        return _key('paper-g2', INTACT, 600.0, 21600.0, None, TruthSettings(noise=noise), drift)
    assert key(drift) == key(SlowCurrent(seed=3), SensorNoise(position=3.0))
    assert key(drift) != key(SlowCurrent(seed=4)) and key(None) != key(drift)


def test_a_moordyn_line_failure_is_identified_with_load_cells_and_bagged(tmp_path):
    truth = trajectory('paper-g2', 'line3', AT_S, DURATION_S)
    before = truth.eta[truth.t < AT_S]
    after = truth.eta[-1]
    # the intact truth has settled (the start is its own equilibrium): < 0.5 m drift
    assert abs(before[-1, 0] - before[0, 0]) < 0.5
    # losing the stern line3 lets the bow lines pull the vessel ahead, against the current
    # (slowly: the moored surge period is ~20 min): metres within 200 s; its load cell reads 0
    assert after[0] - before[-1, 0] > 5.0
    k = list(truth.names).index('line3')
    assert truth.tensions[-1, k] == 0.0 and truth.tensions[0, k] > 5e5

    samples = run_case('paper-g2', 'line3', AT_S, DURATION_S, seed=1, load_cells=True)
    outcome = identify('paper-g2', samples, Condition.from_spec('line3'), AT_S)
    assert (outcome.verdict, outcome.correct, outcome.false) == ('line3 failed', True, 0)
    assert 0.0 < outcome.delay < LOAD_CELL_LIMIT_S

    raw = run_case('paper-g2', 'line3', AT_S, DURATION_S, seed=1, load_cells=True, raw=True)
    counts = write_bag(tmp_path / 'truth', raw)
    assert counts[ODOM] == counts[TENSION] == len(raw)
    reader = BagReader(tmp_path / 'truth')
    last = None
    for message in reader.messages(topics=[ODOM]):
        last = message
    assert reader.status.complete
    odom = deserialize_message(last.data, Odometry)
    assert odom.header.stamp.sec == int(DURATION_S)
    assert odom.pose.pose.position.x == pytest.approx(raw[-1].pose[0], abs=1e-9)


@pytest.mark.xdist_group('ros_realtime')  # conftest.py: never alongside the other live tests
def test_the_truth_bag_replayed_into_the_monitor_identifies_the_line(tmp_path):
    """The issue's path: the bag through ``moor_replay --rate 20`` into ``moor_monitor``."""
    raw = run_case('paper-g2', 'line3', LIVE_AT_S, LIVE_DURATION_S, seed=1, load_cells=True,
                   raw=True)
    write_bag(tmp_path / 'truth', raw)
    conditions = []
    with closing(Listener()) as listener:
        listener.node.create_subscription(
            String, f'{topics.NAMESPACE}/{topics.INTEGRITY_CONDITION}',
            lambda m: conditions.append(m.data), topics.LATCHED)
        mon = node_process('moor_ros.ros.monitor_node', '-p', 'scenario:=paper-g2',
                           '-p', 'use_sim_time:=true', '-p', 'distance_rate:=0.0')
        with processes(mon):
            time.sleep(3.0)  # the monitor's subscriptions before the first message
            replay = _replay(tmp_path / 'truth')
            with processes(replay):
                assert listener.spin_until(lambda: 'line3 failed' in conditions
                                           or replay.poll() is not None, 180.0)
                listener.spin_until(lambda: _declared(listener), 30.0)  # its status too
            assert mon.poll() is None
        statuses = [(st.name, st.message, {v.key: v.value for v in st.values})
                    for _, array in listener.diagnostics for st in array.status]
    assert 'line3 failed' in conditions, (conditions, statuses[-4:])
    assert set(conditions) <= {'unknown', 'intact', 'line3 failed'}, conditions
    declared = _declared(listener)
    # the verdict's declaration, on sensor time: after the failure, within the bag
    assert declared and LIVE_AT_S < declared[0] <= LIVE_DURATION_S, (declared, statuses[-4:])


def _declared(listener) -> list:
    """Return the ``declared_s`` of the integrity statuses saying ``identified``."""
    return [float(v.value) for _, array in listener.diagnostics for st in array.status
            if st.name == 'moor_monitor: integrity'
            and any(k.key == 'state' and k.value == 'identified' for k in st.values)
            for v in st.values if v.key == 'declared_s']


def _replay(bag):
    """Start ``moor_replay BAG --rate 20`` (waiting for the monitor's subscriptions)."""
    return subprocess.Popen([sys.executable, '-m', 'moor_ros.ros.replay', str(bag), '--rate',
                             '20', '--wait-for-subscribers'], env=loopback_environment(),
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
