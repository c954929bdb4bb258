# Copyright 2026 moor_ros maintainers
# Licensed under the Apache License, Version 2.0
"""One error hierarchy, and one line with exit status 2 for each error of `moor`.

Every error moor_ros raises on purpose derives from MoorError, and the `moor` command line ends
every one of them that way.
"""

import importlib
import inspect
import pkgutil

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
