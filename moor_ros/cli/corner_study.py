# Copyright 2026 moor_ros maintainers
# Licensed under the Apache License, Version 2.0
"""Define `moor corner-study`: what gives the forward suspended segment its sag point.

The study: :mod:`moor_ros.model.catastrophe.corner`.
"""

from moor_ros.model.errors import UsageError

DESCRIPTION = ('Print, for each candidate explanation of why the forward suspended segment '
               'has no sag point at small D_B and short l_w2 in deep water, the sag s* (arc '
               "length from the buoy to the segment's lowest point; < 0: none) of a forward "
               'and an aft line and the stability, for paper-g2 and paper-g2-published.')


def add_arguments(parser):
    """Add the options of `moor corner-study`."""
    parser.add_argument('--depths', default='750,800', help='water depths [m] (default 750,800)')
    parser.add_argument('--at', default='5,600', help='D_B [m],l_w2 [m] (default 5,600)')


def parse_point(args) -> tuple:
    """Return ``(depths, diameter, length)`` of ``--depths`` and ``--at``."""
    try:
        depths = tuple(float(v) for v in args.depths.split(','))
        diameter, length = (float(v) for v in args.at.split(','))
    except ValueError:
        raise UsageError(f'--depths {args.depths!r} / --at {args.at!r}: comma-separated numbers '
                         f'expected') from None
    return depths, diameter, length


def main(args) -> int:
    """Run `moor corner-study`; returns the exit status."""
    from moor_ros.model.catastrophe.corner import corner_rows
    depths, diameter, length = parse_point(args)
    print(f'{"candidate":34} {"h":>5} | paper-g2: s* fwd / aft [m], region | '
          f'paper-g2-published: s* fwd / aft, region (pairs), forward Re [1/s]')
    for row in corner_rows(depths, diameter, length):
        a, b = row.points
        print(f'{row.candidate:34} {row.depth:5g} | {a.sag_forward:+7.1f} / {a.sag_aft:+7.1f}, '
              f'{a.region:3} | {b.sag_forward:+7.1f} / {b.sag_aft:+7.1f}, {b.region} '
              f'({b.unstable_pairs}), {b.forward_real:+.4f}')
    return 0
