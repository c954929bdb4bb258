# Copyright 2026 moor_ros maintainers
# Licensed under the Apache License, Version 2.0
"""Test the live current path of the monitor (no ROS).

A change of the filtered measured current gives one Scenario, which the analysis, the signature
request and the distance request all take; nothing parses the scenario again on the way, in the
node or in a worker.
"""

import math
import pickle

from moor_ros.model import scenario as scenario_module
from moor_ros.model.catastrophe import distances
from moor_ros.model.equilibrium import find_equilibrium
from moor_ros.model.integrity import fit as signature_fit
from moor_ros.model.integrity.conditions import Condition, damaged_scenario, INTACT
from moor_ros.model.scenario import load
from moor_ros.model.system import MooringSystem
from moor_ros.monitor import distances as live_distances, integrity as integrity_module
from moor_ros.monitor.current import CURRENT_REBUILD, CurrentInUse
import pytest


class _Sensors:
    """The two things :class:`CurrentInUse` asks of the sensor inputs."""

    def __init__(self):
        self.current = None  # filtered (cx, cy) [m/s]

    def filtered_current(self):
        return self.current

    def current_age(self):
        return 0.5 if self.current is not None else math.inf


class _Worker:
    """A ModelWorker that keeps the jobs instead of sending them to a process."""

    def __init__(self, serve, done, logger, name, failed=None):
        self.jobs = []
        self.busy = False

    def submit(self, context, job):
        self.jobs.append(pickle.loads(pickle.dumps(job)))  # what the process would receive

    def close(self):
        pass


class _Logger:
    def info(self, text):
        pass

    def warning(self, text):
        pass


@pytest.fixture
def parses(monkeypatch):
    """Return the number of scenario parses so far.

    Every :func:`parse` reads one vessel section.
    """
    count = [0]
    original = scenario_module._parse_vessel

    def counted(*args):
        count[0] += 1
        return original(*args)

    monkeypatch.setattr(scenario_module, '_parse_vessel', counted)
    return count


def _monitor_parts(monkeypatch, source='auto'):
    monkeypatch.setattr(integrity_module, 'ModelWorker', _Worker)
    monkeypatch.setattr(live_distances, 'ModelWorker', _Worker)
    sensors = _Sensors()
    params = {'current_source': source, 'current_timeout': 10.0}
    current = CurrentInUse(sensors, params.__getitem__)
    base = MooringSystem(load('paper-g2'))
    integrity = integrity_module.Integrity(_Logger())
    integrity.use(base)
    found = live_distances.LiveDistances(_Logger(), lambda: None, lambda *answer: None)
    return sensors, current, base, integrity, found


def test_a_current_change_is_one_scenario_that_every_consumer_takes(monkeypatch, parses):
    """Check that a current change is one scenario that every consumer takes.

    Filtered current 0.9 m/s toward 10 deg: the analysis, the signature job and the distance
    job carry the one scenario made for it (equal after the pickling to the workers), with no
    parse on the way, and the workers' answers parse nothing either; a move of half
    :data:`CURRENT_REBUILD` keeps that object, a move of twice it makes the next one.
    """
    sensors, current, base, integrity, found = _monitor_parts(monkeypatch)
    sensors.current = (0.9 * math.cos(math.radians(10.0)), 0.9 * math.sin(math.radians(10.0)))
    parses[0] = 0
    analysed = current.scenario(base.scenario, 'sensors')
    assert analysed.current_speed == pytest.approx(0.9, abs=1e-12)
    assert analysed.current_direction == pytest.approx(math.radians(10.0), abs=1e-12)
    assert analysed.source['current']['speed'] == pytest.approx(0.9, abs=1e-12)
    system = MooringSystem(damaged_scenario(analysed, INTACT))
    assert system.scenario is analysed
    integrity.request(current.scenario(base.scenario, 'sensors'))
    equilibrium = find_equilibrium(system)
    found.request(system, equilibrium, ('current_speed',))
    (signature_job,), (distance_job,) = integrity._worker.jobs, found._worker.jobs
    assert signature_job[0] == analysed and distance_job[0] == analysed
    assert parses[0] == 0

    computed = []
    monkeypatch.setattr(signature_fit, 'compute', lambda sc, *rest: computed.append(sc))
    monkeypatch.setattr(signature_fit, 'SignatureFit', lambda *args: type(
        'Fit', (), {'both_confusions': lambda self: {}})())
    signature_fit._answer(signature_job, None)
    assert computed == [analysed]
    answer = distances._answer(distance_job, type('Pipe', (), {'poll': lambda self: False})())
    # (and an overload: toward 10 deg, paper-g2's line4 reaches 1/1.67 of MBS at ~2.17 m/s)
    assert [d.direction for d in answer if d.kind != 'overload'] == ['increase', 'decrease']
    assert parses[0] == 0  # the continuation in the current re-uses the scenario too

    step = 0.5 * CURRENT_REBUILD
    sensors.current = (sensors.current[0] + step, sensors.current[1])
    assert current.scenario(base.scenario, 'sensors') is analysed
    sensors.current = (sensors.current[0] + 4.0 * step, sensors.current[1])
    moved = current.scenario(base.scenario, 'sensors')
    assert moved is not analysed
    assert moved.current_speed == pytest.approx(math.hypot(*sensors.current), abs=1e-12)
    assert parses[0] == 0


def test_the_scenario_current_and_a_damaged_layout(monkeypatch, parses):
    """Check the scenario's current and a damaged layout.

    Without a fresh measured current (or with ``current_source`` scenario) the analysis takes
    the scenario itself; once line 3 is identified as failed, a current change costs exactly
    one parse: the damaged layout of the one scenario, which keeps its current.
    """
    sensors, current, base, _, _ = _monitor_parts(monkeypatch)
    parses[0] = 0
    assert current.scenario(base.scenario, 'sensors') is base.scenario
    sensors.current = (0.5, 0.2)
    assert current.scenario(base.scenario, 'state') is base.scenario  # a simulator's truth
    measured = current.scenario(base.scenario, 'sensors')
    assert measured is not base.scenario
    assert parses[0] == 0
    damaged = damaged_scenario(measured, Condition(failed_lines=('line3',)))
    assert parses[0] == 1
    assert [line.name for line in damaged.lines] == ['line1', 'line2', 'line4']
    assert (damaged.current_speed, damaged.current_direction) == pytest.approx(
        (math.hypot(0.5, 0.2), math.atan2(0.2, 0.5)), abs=1e-12)
    _, fixed, base, _, _ = _monitor_parts(monkeypatch, source='scenario')
    assert fixed.scenario(base.scenario, 'sensors') is base.scenario
