# Copyright 2026 moor_ros maintainers
# Licensed under the Apache License, Version 2.0
"""One error hierarchy, and one line with exit status 2 for each error of `moor`.

Every error moor_ros raises on purpose derives from MoorError, and the `moor` command line ends
every one of them that way.
"""

import importlib
import inspect
from pathlib import Path
import pkgutil
import re

import moor_ros
from moor_ros.cli import equilibrium, main as cli
from moor_ros.model import errors
import pytest


def _exception_classes():
    """Return (module, class) of every public exception class defined in the package."""
    out = []
    for info in pkgutil.walk_packages(moor_ros.__path__, 'moor_ros.'):
        module = importlib.import_module(info.name)
        for name, value in vars(module).items():
            if (inspect.isclass(value) and issubclass(value, BaseException)
                    and value.__module__ == info.name and not name.startswith('_')):
                out.append((info.name, value))
    return out


def test_every_public_exception_derives_from_moor_error():
    classes = _exception_classes()
    assert len(classes) >= 10
    assert [f'{m}.{c.__name__}' for m, c in classes if not issubclass(c, errors.MoorError)] == []
    names = [c.__name__ for _, c in classes]
    assert len(names) == len(set(names)), names  # no two classes of the same name
    assert issubclass(errors.ModelError, ValueError)


def test_the_bag_and_output_errors_are_the_shared_ones(tmp_path):
    from moor_ros.bag import BagError
    from moor_ros.tools.outputs import OutputError
    from moor_ros.tools.report import read_run
    assert BagError is errors.BagError and OutputError is errors.OutputError
    missing = tmp_path / 'none'
    with pytest.raises(errors.BagError) as caught:  # the report raises the shared error
        read_run(missing)
    assert str(caught.value) == f'{missing}: unreadable bag (bag {missing} does not exist)'


def test_the_cli_ends_any_moor_error_with_one_line_and_exit_2(monkeypatch, capsys):
    class Refused(errors.MoorError):
        pass

    def refuse(args):
        raise Refused('first line\n  second line')

    monkeypatch.setattr(equilibrium, 'main', refuse)
    assert cli.main(['equilibrium']) == 2
    assert capsys.readouterr().err == 'moor equilibrium: error: first line second line\n'


def misplaced(classes) -> list:
    """Return the exception classes of ``(module, class)`` defined outside the errors module."""
    return [f'{m}.{c.__name__}' for m, c in classes if c.__module__ != errors.__name__]


def test_every_error_class_is_defined_in_the_errors_module():
    classes = _exception_classes()
    assert misplaced(classes) == []
    planted = type('PlantedError', (errors.MoorError,), {'__module__': 'moor_ros.tools.sweep'})
    assert misplaced(classes + [('moor_ros.tools.sweep', planted)]) == [
        'moor_ros.tools.sweep.PlantedError']


def test_each_error_has_the_base_of_its_kind():
    model = (errors.ScenarioError, errors.LineSolveError, errors.Cancelled,
             errors.CatastropheError, errors.TaskError, errors.DistanceError,
             errors.DistanceCancelled)
    assert all(issubclass(c, errors.ModelError) for c in model)
    assert issubclass(errors.TaskError, errors.CatastropheError)
    assert issubclass(errors.DistanceCancelled, errors.Cancelled)
    assert issubclass(errors.MonitorSetupError, errors.SetupError)
    for kind in (errors.UsageError, errors.OutputError, errors.BagError, errors.SweepError,
                 errors.SetupError):  # not the model's
        assert issubclass(kind, errors.MoorError) and not issubclass(kind, errors.ModelError)


def test_a_bad_sweep_option_is_a_usage_error():
    from moor_ros.cli.arguments import parse_axis, parse_depths, parse_resolution
    for parse, text in ((parse_axis, ('buoy_diameter:7:5', '--x', 3)),
                        (parse_resolution, ('1x5', (2, 2))), (parse_depths, ('700,x',))):
        with pytest.raises(errors.UsageError):
            parse(*text)


def test_one_line_joins_the_message_and_names_the_type_when_asked():
    err = ValueError('first line\n  second\tline ')
    assert errors.one_line(err) == 'first line second line'
    assert errors.one_line(err, named=True) == 'ValueError: first line second line'
    assert errors.one_line(KeyError('k')) == "'k'"
    assert errors.one_line(err, named=True, first_line=True) == 'ValueError: first line'
    assert errors.one_line(KeyError(), named=True) == 'KeyError'
    from moor_ros.bag.metadata import one_line_reason  # the bag's reading errors use it
    assert one_line_reason(err) == 'ValueError: first line'


ONE_LINE = re.compile(r"""['"] ['"]\.join\(str\(""")


def own_one_liners(sources) -> list:
    """Return the modules of ``{module: source}`` that make an error one line by themselves."""
    return sorted(name for name, source in sources.items()
                  if name != errors.__name__ and ONE_LINE.search(source))


def test_only_the_errors_module_makes_an_error_one_line():
    root = Path(moor_ros.__file__).parent
    sources = {'.'.join(p.relative_to(root.parent).with_suffix('').parts): p.read_text()
               for p in root.rglob('*.py')}
    assert len(sources) > 50
    assert own_one_liners(sources) == []
    sources['moor_ros.tools.planted'] = """print(f'{" ".join(str(err).split())}')"""
    sources['moor_ros.ros.planted'] = "reason = ' '.join(str(err).split())"
    assert own_one_liners(sources) == ['moor_ros.ros.planted', 'moor_ros.tools.planted']


def test_ctrl_c_ends_moor_with_130_and_one_line(monkeypatch, capsys):
    def interrupted(args):
        raise KeyboardInterrupt

    monkeypatch.setattr(equilibrium, 'main', interrupted)
    assert cli.main(['equilibrium']) == 130
    assert capsys.readouterr().err == 'moor equilibrium: interrupted\n'
