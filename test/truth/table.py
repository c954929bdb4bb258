# Copyright 2026 moor_ros maintainers
# Licensed under the Apache License, Version 2.0
"""The MoorDyn-truth table of issue 18, offline: every case, with and without load cells, seeds.

Run by path from the repository root (``test`` is also the name of Python's own test package,
so ``-m`` cannot reach it)::

    PYTHONPATH=$PWD python test/truth/table.py --scenario paper-g2 --seeds 0 1 --out runs.jsonl
    PYTHONPATH=$PWD python test/truth/table.py --summary runs.jsonl

One MoorDyn truth per (scenario, current, condition) serves every seed and both load-cell
settings (the noise does not change the physics). Each run appends one JSON line to ``--out``
as soon as it is done, and runs already there are skipped, so an interrupted table resumes.
``--summary`` prints the Markdown table of a runs file. ``--truth-only`` computes the truths
(into ``MOOR_TRUTH_CACHE``) without identifying; ``--drift SEED`` lets the current drift slowly
(:class:`truth.harness.SlowCurrent` of that seed; the case is then named e.g. ``head-drift0``);
``--cached-only`` skips the cases whose truth is not cached yet (no MoorDyn run).
"""

import argparse
import json
import math
from pathlib import Path
import sys
import time

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # the folder holding truth/

from moor_ros.model.integrity.conditions import INTACT, single_conditions  # noqa: E402
from moor_ros.model.integrity.lowpass import LowPass  # noqa: E402
from moor_ros.model.integrity.sample import filter_current  # noqa: E402
from moor_ros.model.scenario import load  # noqa: E402
from moor_ros.monitor.current import CURRENT_TIME_CONSTANT  # noqa: E402
from truth.evaluate import identify  # noqa: E402
from truth.harness import cached, sensed, SlowCurrent, trajectory  # noqa: E402
from truth.harness import truth_scenario, TruthSettings  # noqa: E402

CURRENTS = {'head': 0.0, 'oblique': 30.0}
"""Current cases: degrees the current is turned from the scenario's own (head) direction."""


def _current(scenario_name: str, case: str) -> tuple:
    """Return (speed [m/s], direction toward [deg]) of a current case."""
    _, sc = truth_scenario(scenario_name)
    return sc.current_speed, math.degrees(sc.current_direction) + CURRENTS[case]


def _conditions(scenario_name: str, names) -> list:
    """Return the conditions asked for: ``all`` (intact and each single one) or names."""
    every = single_conditions(load(scenario_name))
    if names == ['all']:
        return list(every)
    by_key = {c.key: c for c in every}
    by_key.update({c.label: c for c in every})
    out = []
    for name in names:
        if name == 'intact':
            out.append(INTACT)
        elif name in by_key:
            out.append(by_key[name])
        else:
            from moor_ros.model.integrity.conditions import Condition
            out.append(Condition.from_spec(name))
    return out


def _done(path: Path) -> set:
    if not path.exists():
        return set()
    keys = set()
    for line in path.read_text().splitlines():
        if line.strip():
            doc = json.loads(line)
            keys.add(_key(doc['scenario'], doc['current'], doc['condition'],
                          doc['load_cells'], doc['seed']))
    return keys


def _key(scenario, current, condition, load_cells, seed):
    return f'{scenario}|{current}|{condition}|{int(bool(load_cells))}|{seed}'


def _num(value):
    return None if isinstance(value, float) and not math.isfinite(value) else value


def run(args) -> None:
    """Run the cases and append one JSON line each to ``args.out``."""
    out = Path(args.out)
    done = _done(out)
    drift = None if args.drift is None else SlowCurrent(seed=args.drift)
    settings = TruthSettings() if args.dt_moordyn is None else \
        TruthSettings(dt_moordyn=args.dt_moordyn)
    for scenario_name in args.scenario:
        for steady in args.current:
            current = _current(scenario_name, steady)
            case = steady if drift is None else f'{steady}-drift{drift.seed}'
            for condition in _conditions(scenario_name, args.conditions):
                pending = [(lc, seed) for lc in args.load_cells for seed in args.seeds
                           if _key(scenario_name, case, condition.label, lc, seed) not in done]
                if not pending:
                    continue
                duration = args.intact_duration if not condition.damaged else args.duration
                if args.cached_only and not cached(scenario_name, condition, args.at, duration,
                                                   current, settings, drift):
                    print(f'{scenario_name} {case} {condition.label}: not cached, skipped',
                          flush=True)
                    continue
                started = time.monotonic()
                truth = trajectory(scenario_name, condition, args.at, duration, current,
                                   settings, drift)
                sim_wall = time.monotonic() - started
                if args.truth_only:
                    print(f'{scenario_name} {case} {condition.label}: truth in {sim_wall:.0f} s '
                          'wall', flush=True)
                    continue
                x0, y0, psi0 = truth.eta[truth.t < args.at][-1] if condition.damaged \
                    else truth.eta[0]
                x1, y1, psi1 = truth.eta[-1]
                for lc, seed in pending:
                    started = time.monotonic()
                    samples = sensed(truth, seed, lc)
                    low = LowPass(CURRENT_TIME_CONSTANT)
                    samples = [filter_current(s, low) for s in samples]
                    outcome = identify(scenario_name, samples, condition,
                                       args.at if condition.damaged else math.inf)
                    ranked = sorted(((k, r) for k, r in outcome.residuals.items()
                                     if math.isfinite(r)), key=lambda kv: kv[1])
                    doc = {'scenario': scenario_name, 'current': case,
                           'current_deg': current[1], 'condition': condition.label,
                           'key': condition.key, 'load_cells': bool(lc), 'seed': seed,
                           'at_s': args.at if condition.damaged else None,
                           'duration_s': duration, 'verdict': outcome.verdict,
                           'correct': outcome.correct, 'delay_s': _num(outcome.delay),
                           'false': outcome.false, 'first_event_s': _num(outcome.first_event),
                           'dt_moordyn': settings.dt_moordyn,
                           'final_state': outcome.final_state, 'events': outcome.events,
                           'event_s': outcome.event_s,
                           'residual_true': _num(outcome.residuals.get(condition.key,
                                                                       math.nan)),
                           'best': [[k, round(r, 3)] for k, r in ranked[:3]],
                           'moved_m': math.hypot(x1 - x0, y1 - y0),
                           'turned_deg': math.degrees(psi1 - psi0),
                           'sim_wall_s': sim_wall, 'id_wall_s': time.monotonic() - started}
                    with open(out, 'a') as handle:
                        handle.write(json.dumps(doc) + '\n')
                    print(f'{scenario_name} {case} {condition.label} lc={int(lc)} seed={seed}: '
                          f'{outcome.verdict} delay={outcome.delay:.0f} '
                          f'state={outcome.final_state} best={doc["best"]}', flush=True)
                    sim_wall = 0.0


def summary(path: Path) -> str:
    """Return the Markdown table of a runs file (one row per case and load-cell setting)."""
    rows = {}
    for line in Path(path).read_text().splitlines():
        if line.strip():
            doc = json.loads(line)
            key = (doc['scenario'], doc['current'], doc['condition'], doc['load_cells'])
            rows.setdefault(key, []).append(doc)
    out = ['| scenario | current | truth | load cells | moved | identified (seeds) | '
           'after the failure [s] | false | final residuals (best three) |',
           '|---|---|---|---|---|---|---|---|---|']

    def order(key):  # by system and current; line failures, buoy losses, intact; cells first
        scenario, current, condition, lc = key
        kind = 2 if condition == 'intact' else 1 if 'buoy' in condition else 0
        return scenario, current, kind, condition, not lc

    for (scenario, current, condition, lc), docs in sorted(rows.items(),
                                                           key=lambda kv: order(kv[0])):
        docs.sort(key=lambda d: d['seed'])
        n = len(docs)
        good = [d for d in docs if d['correct']]
        delays = sorted(d['delay_s'] for d in good)
        delay = (f'{delays[0]:.0f}-{delays[-1]:.0f}' if len(delays) > 1 else
                 f'{delays[0]:.0f}') if delays else '–'
        false = sum(d['false'] for d in docs)
        states = sorted({d['final_state'] for d in docs if not d['correct']})
        verdict = f'{len(good)}/{n}' + (f' (others: {", ".join(states)})' if states else '')
        if condition == 'intact' and all('events' in d for d in docs):
            verdict += (f'; {sum(d["events"] for d in docs)} events, '
                        f'{sum(d["event_s"] for d in docs):.0f} s in event')
        best = docs[0]['best']
        residuals = ', '.join(f'{k} {r:.2f}' for k, r in best)
        moved = f'{docs[0]["moved_m"]:.0f} m, {docs[0]["turned_deg"]:.1f}°'
        out.append(f'| {scenario} | {current} | {condition} | {"yes" if lc else "no"} | '
                   f'{moved} | {verdict} | {delay} | {false} | {residuals} (seed '
                   f'{docs[0]["seed"]}) |')
    return '\n'.join(out)


def main(argv=None) -> int:
    """Parse the arguments; run the cases or print the summary."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--scenario', nargs='+', default=['paper-g2', 'paper-g1'])
    parser.add_argument('--current', nargs='+', default=['head', 'oblique'],
                        choices=sorted(CURRENTS))
    parser.add_argument('--conditions', nargs='+', default=['all'],
                        help='all, intact, or condition keys/labels/specs (line3, line1.buoy1)')
    parser.add_argument('--load-cells', nargs='+', type=int, default=[1, 0], choices=[0, 1])
    parser.add_argument('--seeds', nargs='+', type=int, default=[0, 1, 2, 3, 4])
    parser.add_argument('--at', type=float, default=600.0, help='failure time [s]')
    parser.add_argument('--duration', type=float, default=1800.0, help='failure runs [s]')
    parser.add_argument('--intact-duration', type=float, default=2400.0, help='intact runs [s]')
    parser.add_argument('--drift', type=int, metavar='SEED',
                        help='the current drifts slowly (SlowCurrent of this seed)')
    parser.add_argument('--dt-moordyn', type=float, metavar='S',
                        help="MoorDyn's time step (default TruthSettings': 0.005 s)")
    parser.add_argument('--truth-only', action='store_true',
                        help='compute the truths (into MOOR_TRUTH_CACHE) without identifying')
    parser.add_argument('--cached-only', action='store_true',
                        help='skip the cases whose truth is not in MOOR_TRUTH_CACHE yet')
    parser.add_argument('--out', default='truth_runs.jsonl')
    parser.add_argument('--summary', metavar='RUNS', help='print the table of a runs file')
    args = parser.parse_args(argv)
    if args.summary:
        if not Path(args.summary).is_file():
            print(f'table: {args.summary}: no such runs file', file=sys.stderr)
            return 2
        print(summary(Path(args.summary)))
        return 0
    run(args)
    return 0


if __name__ == '__main__':
    sys.exit(main())
