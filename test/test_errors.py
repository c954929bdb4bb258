# Copyright 2026 moor_ros maintainers
# Licensed under the Apache License, Version 2.0
"""One error hierarchy, and one line with exit status 2 for each error of `moor`.

One error hierarchy: every error moor_ros raises on purpose derives from MoorError, and the
`moor` command line ends every one of them with one line and exit status 2.
"""

import importlib
import inspect
import pkgutil

import moor_ros
from moor_ros.model import errors
from moor_ros.tools import cli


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


def test_the_bag_and_output_errors_are_the_shared_ones():
    from moor_ros.ros.bag import BagError
    from moor_ros.tools.outputs import OutputError
    from moor_ros.tools.report import BagReadError
    assert BagError is errors.BagError and OutputError is errors.OutputError
    assert issubclass(BagReadError, errors.BagError)


def test_the_cli_ends_any_moor_error_with_one_line_and_exit_2(monkeypatch, capsys):
    class Refused(errors.MoorError):
        pass

    def refuse(args):
        raise Refused('first line\n  second line')

    monkeypatch.setitem(cli.COMMANDS, 'equilibrium', refuse)
    assert cli.main(['equilibrium']) == 2
    assert capsys.readouterr().err == 'moor equilibrium: error: first line second line\n'
