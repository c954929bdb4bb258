# Copyright 2026 moor_ros maintainers
# Licensed under the Apache License, Version 2.0
"""The order in which pytest-xdist hands out the work (test/conftest.py): longest unit first."""

from pathlib import Path

from conftest import DURATIONS, read_durations, schedule


class Mark:
    def __init__(self, name):
        self.args, self.kwargs = (name,), {}


class Item:
    """A collected test: its node id and, maybe, its ``xdist_group``."""

    def __init__(self, nodeid, group=None):
        self.nodeid, self.group = nodeid, group

    def get_closest_marker(self, name):
        return Mark(self.group) if name == 'xdist_group' and self.group else None


def test_the_longest_unit_goes_first_a_group_stays_together_and_the_load_tests_last():
    items = [Item('a'), Item('b', 'g'), Item('c'), Item('d', 'ros_load'), Item('e', 'g'),
             Item('f'), Item('h')]
    durations = {'a': 5.0, 'b': 3.0, 'c': 40.0, 'd': 100.0, 'e': 4.0, 'f': 5.0}
    schedule(items, durations)
    # c 40 s; the group g 7 s (b, e in their order); a and f 5 s each, in their order; h
    # unknown (0.5 s); the load test, however long, last
    assert [i.nodeid for i in items] == ['c', 'b', 'e', 'a', 'f', 'h', 'd']


def test_the_durations_file_names_tests_that_exist(tmp_path):
    durations = read_durations()
    assert len(durations) >= 20 and all(s > 0.0 for s in durations.values())
    root = Path(DURATIONS).parents[1]
    for nodeid in durations:
        path, name = nodeid.split('::', 1)
        assert f'def {name.split("[")[0]}(' in (root / path).read_text(), nodeid
    (tmp_path / 'd.txt').write_text('# a comment\n2.5 x.py::t  # the same test twice\n1 x.py::t\n')
    assert read_durations(tmp_path / 'd.txt') == {'x.py::t': 3.5}
    assert read_durations(tmp_path / 'missing.txt') == {}
