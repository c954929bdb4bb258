# Copyright 2026 moor_ros maintainers
# Licensed under the Apache License, Version 2.0
"""`moor field-eval`: options, runs and output (the runs: :mod:`moor_ros.tools.field_eval`)."""

import dataclasses
import json
import math
import sys

from moor_ros.cli.arguments import add_common, check_seconds, overrides
from moor_ros.model.errors import UsageError
from moor_ros.model.integrity.conditions import Condition

DESCRIPTION = ("Run the monitor's failure identification on the simulated sensor stream of a "
               'real vessel (noise, model error, injected failures), without the ROS graph, '
               'and report what it identified and when.')


def add_arguments(parser):
    """Add the options of `moor field-eval`."""
    add_common(parser)
    parser.add_argument('--fail', action='append', default=[],
                        metavar=f'{Condition.SPEC_METAVAR}@SECONDS',
                        help=f'{Condition.SPEC_HELP} at that simulated time; repeatable (one '
                             f'run)')
    parser.add_argument('--all', action='store_true',
                        help='one run per single line failure and per single buoy loss, at '
                             '--at')
    parser.add_argument('--at', type=float, default=600.0, help='failure time of --all [s]')
    parser.add_argument('--intact', action='store_true', help='one run with no failure')
    parser.add_argument('--duration', type=float, default=2400.0,
                        help='simulated time per run [s]')
    parser.add_argument('--rate', type=float, default=10.0,
                        help=('sensor samples per simulated second [Hz] (default 10, as the '
                              'simulator publishes; 1 is faster but filters the current '
                              "meter's noise less, which the current correction can turn into a "
                              'false event)'))
    parser.add_argument('--model-error', default='none', metavar='none|hull=H,weight=W,...',
                        help='how the real vessel differs from the model: hull=factor, '
                             'weight=chain weight factor, surge=N, sway=N, yaw=N m (default '
                             'none)')
    parser.add_argument('--weather', default='steady', metavar='steady|gust=G,turn=DEG,...',
                        help="wind and current varying slowly about the scenario's, seeded "
                             'with --seed: gust=share of the mean wind speed, gust_time=s, '
                             'turn=deg, turn_time=s (the wind direction), current=m/s, '
                             'current_turn=deg, current_time=s, step=s (default steady; '
                             'docs/validation.md, "Slowly varying weather")')
    parser.add_argument('--no-load-cells', action='store_true',
                        help='the identifier gets no fairlead tensions')
    parser.add_argument('--seed', type=int, default=0, help='noise seed (default 0)')
    parser.add_argument('--seeds', type=int, default=1, metavar='N',
                        help='repeat every run with the noise seeds --seed ... --seed+N-1 '
                             '(default 1)')
    parser.add_argument('--output', metavar='FILE.jsonl',
                        help='append one JSON line per run to FILE as each run finishes')


def _plan(args, scenario):
    from moor_ros.tools.demo_field import parse_failures
    from moor_ros.tools.field_eval import every_single_failure
    if not 1 <= args.seeds <= 1000:
        raise UsageError(f'--seeds {args.seeds}: must lie in [1, 1000]')
    if sum((bool(args.fail), args.all, args.intact)) != 1:
        raise UsageError('give exactly one of --fail, --all or --intact')
    check_seconds(args.duration, '--duration')
    if not (math.isfinite(args.rate) and 0.1 <= args.rate <= 100.0):
        raise UsageError(f'--rate {args.rate}: must lie in [0.1, 100] Hz')
    if args.intact:
        return ((),)
    if args.all:
        if not (math.isfinite(args.at) and 0.0 <= args.at < args.duration):
            raise UsageError(f'--at {args.at}: must lie in [0, {args.duration:g}) s (the '
                             f'--duration)')
        return every_single_failure(scenario, args.at)
    return (parse_failures(args.fail, scenario, args.duration),)


def main(args) -> int:
    """Run `moor field-eval`; returns the exit status (1: a run stopped early, 130: Ctrl-C)."""
    from moor_ros.model.integrity.field import FieldVessel
    from moor_ros.model.scenario import load
    from moor_ros.tools.field_eval import (number_text, parse_model_error, parse_weather,
                                           result_dict, run_one, RunSettings, summary_text)
    scenario = load(args.scenario, overrides(args.set))
    base = _plan(args, scenario)
    plans = [(injections, seed) for seed in range(args.seed, args.seed + args.seeds)
             for injections in base]
    settings = RunSettings(duration=args.duration, rate=args.rate,
                           model_error=parse_model_error(args.model_error),
                           load_cells=not args.no_load_cells, seed=args.seed,
                           weather=parse_weather(args.weather))
    FieldVessel(scenario.source, settings.model_error, settings.noise, settings.seed)
    if args.output:  # refuse an output that cannot be appended to before the first run
        with open(args.output, 'a', encoding='utf-8'):
            pass
    results, interrupted = [], False
    try:
        for k, (injections, seed) in enumerate(plans, 1):
            run_settings = dataclasses.replace(settings, seed=seed)
            result = run_one(scenario, injections, run_settings)
            results.append(result)
            print(f'moor field-eval: run {k}/{len(plans)} {scenario.name} '
                  f'{", ".join(c for _, c in result.injected) or "intact"} seed {seed}: '
                  f'{result.final_state} {result.identified or ""} delay '
                  f'{number_text(result.delay)} s, '
                  f'{result.simulated:.0f} s simulated in {result.wall:.1f} s wall',
                  file=sys.stderr, flush=True)
            if args.output:
                with open(args.output, 'a', encoding='utf-8') as out:
                    out.write(json.dumps({'scenario': scenario.name,
                                          'overrides': list(args.set),
                                          'settings': _settings_dict(run_settings),
                                          'run': result_dict(result)}) + '\n')
    except KeyboardInterrupt:
        interrupted = True
        print(f'moor field-eval: interrupted after {len(results)} of {len(plans)} runs',
              file=sys.stderr)
    if args.json:
        print(json.dumps({'scenario': scenario.name, 'overrides': list(args.set),
                          'settings': _settings_dict(settings),
                          'runs': [result_dict(r) for r in results],
                          'interrupted': interrupted}, indent=2))
    else:
        print(summary_text(results, settings, scenario.name))
    failed = [r.failure for r in results if r.failure]
    if failed:
        print(f'moor field-eval: integration stopped early: {failed[0]}', file=sys.stderr)
    return 130 if interrupted else (1 if failed else 0)


def _settings_dict(settings) -> dict:
    from moor_ros.tools.field_eval import model_error_text, weather_text
    doc = dataclasses.asdict(settings)
    doc['model_error'] = model_error_text(settings.model_error)
    doc['weather'] = weather_text(settings.weather)
    return doc
