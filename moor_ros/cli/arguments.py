# Copyright 2026 moor_ros maintainers
# Licensed under the Apache License, Version 2.0
"""Options and argument checks more than one `moor` subcommand shares."""

import math

from moor_ros.model.errors import ModelError, UsageError
from moor_ros.model.parameters import keys_text
from moor_ros.model.scenario import builtin_names, CANONICAL, DEFAULT_SCENARIO, load
from moor_ros.model.scenario import parse_override
from moor_ros.tools.catastrophe_run import DEFAULT_X, DEFAULT_Y
from moor_ros.tools.sweep import SCHEDULER_VARIABLE


def add_common(parser):
    """``--scenario``, repeated ``--set`` and ``--json``."""
    parser.add_argument('--scenario', default=DEFAULT_SCENARIO,
                        help=f'built-in scenario ({", ".join(builtin_names())}) or a YAML file '
                             f'(default {DEFAULT_SCENARIO})')
    parser.add_argument('--set', action='append', default=[], metavar='KEY=VALUE',
                        help=f'override, repeatable; keys: {keys_text()}')
    parser.add_argument('--json', action='store_true', help='print results as JSON')


def add_sweep(parser, scenarios: str, depths: str, resolution: str, out: str):
    """Add the options of a sweep over a plane of two parameters on Dask.

    For `moor catastrophe` and `moor sensitivity`, with the defaults the help names:
    ``scenarios``, ``depths``, ``resolution`` and the output folder ``out``.
    """
    parser.add_argument('--scenario', action='append', default=None, metavar='NAME|FILE',
                        help=f'scenario, repeatable or comma-separated (default {scenarios})')
    parser.add_argument('--set', action='append', default=[], metavar='KEY=VALUE',
                        help=f'override for every scenario, repeatable; keys: '
                             f'{", ".join(CANONICAL)}')
    parser.add_argument('--x', default=DEFAULT_X, metavar='NAME:MIN:MAX',
                        help=f'horizontal axis (default {DEFAULT_X})')
    parser.add_argument('--y', default=DEFAULT_Y, metavar='NAME:MIN:MAX',
                        help=f'vertical axis (default {DEFAULT_Y})')
    parser.add_argument('--depths', metavar='H1,H2,...',
                        help=f'water depths [m], comma-separated (default: {depths})')
    parser.add_argument('--resolution', default=None, metavar='NXxNY',
                        help=f'grid nodes along x and y, e.g. 21x16, or one number for both '
                             f'(default {resolution})')
    parser.add_argument('--out', default=out, metavar='DIR',
                        help=f'output folder (created if missing; default {out})')
    parser.add_argument('--workers', type=int, default=None,
                        help='worker processes of the local Dask cluster (default: one per '
                             'CPU)')
    parser.add_argument('--scheduler', default=None, metavar='ADDRESS',
                        help=f'run on an existing Dask cluster, e.g. tcp://10.0.0.5:8786 '
                             f'(default: ${SCHEDULER_VARIABLE} if set, else a local cluster '
                             f'on 127.0.0.1)')
    parser.add_argument('--force', action='store_true', help='overwrite existing output files')
    parser.add_argument('--json', action='store_true', help='print results as JSON')


def overrides(items) -> dict:
    """Repeated ``--set KEY=VALUE`` to ``{key: value}``."""
    return dict(parse_override(item) for item in items)


def scenario_system(args):
    """Return the :class:`~moor_ros.model.system.MooringSystem` of ``--scenario`` and ``--set``."""
    from moor_ros.model.system import MooringSystem
    return MooringSystem(load(args.scenario, overrides(args.set)))


def check_seconds(value: float, option: str):
    """Refuse a time [s] that is not a positive finite number."""
    if not (math.isfinite(value) and value > 0):
        raise UsageError(f'{option} {value}: must be a positive number of seconds')


def perturbation(system, items) -> list:
    """Turn repeated ``--perturb LABEL=VALUE`` into one offset per state entry.

    The labels are as in the CSV header of `moor simulate`.
    """
    labels = system.labels()
    delta = [0.0] * len(labels)
    for item in items:
        key, sep, value = item.partition('=')
        if not sep or key.strip() not in labels:
            raise UsageError(f'--perturb {item!r}: expected LABEL=VALUE with LABEL one of '
                             f'{", ".join(labels[:6])}, ... (see the CSV header)')
        try:
            number = float(value)
        except ValueError:
            raise UsageError(f'--perturb {item!r}: {value!r} is not a number') from None
        if not math.isfinite(number):
            raise UsageError(f'--perturb {item!r}: must be finite')
        delta[labels.index(key.strip())] += number
    return delta


def equilibrium_start(system, items):
    """Return the principal equilibrium plus the ``--perturb`` offsets; ModelError if none."""
    import numpy as np

    from moor_ros.model.equilibrium import find_equilibrium
    delta = np.array(perturbation(system, items))
    eq = find_equilibrium(system)
    if not eq.converged:
        raise ModelError(f'no equilibrium to start from: {eq.message}')
    return eq.state + delta
