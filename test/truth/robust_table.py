# Copyright 2026 moor_ros maintainers
# Licensed under the Apache License, Version 2.0
"""Offline: the identifier on MoorDyn-truth sensor streams, over seeds (docs/validation.md §8).

``python test/truth/robust_table.py SCENARIO OUT.jsonl CASE[,CASE...] SEEDS [DIRECTION_DEG]
[DURATION_S] [no,yes]``: for each load-cell setting, case (``line3``, ``line1.buoy1``,
``intact``) and seed 0 ... SEEDS-1, :func:`truth.harness.run_case` (failure at 600 s) decimated
to 1 Hz (intact runs keep 10 Hz), driven through the monitor's policy as ``moor field-eval``
does; one JSON line per run. The current is ``table.py``'s (the scenario's head current as
(speed, direction), or DIRECTION_DEG), so the truths ``table.py`` cached
(``MOOR_TRUTH_CACHE``) are reused; a duration other than 1800 s (2400 s intact) is a new truth.
"""

import json
import math
from pathlib import Path
import sys
import time

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from moor_ros.model.integrity.conditions import Condition, INTACT  # noqa: E402
from moor_ros.model.integrity.settings import IdentifySettings  # noqa: E402
from moor_ros.model.integrity.signatures import with_current  # noqa: E402
from moor_ros.model.scenario import load  # noqa: E402
from moor_ros.monitor.integrity import InProcess, Integrity, replay  # noqa: E402
from truth.harness import run_case  # noqa: E402
from truth.table import _current  # noqa: E402

AT_S = 600.0
DECIMATE = 10


def identify(name, samples, failure):
    """Return the outcome of one stream as a dict (verdict, delay, residuals, message)."""
    scenario = load(name)
    integrity = Integrity(compute=InProcess)
    integrity.use(scenario, IdentifySettings(heading_length=0.5 * scenario.vessel.hull.length))

    def scenario_for(sample):
        cx, cy = sample.current
        return with_current(scenario, math.hypot(cx, cy), math.atan2(cy, cx))

    verdict = previous = None
    out = {'label': None, 'correct': False, 'delay': None, 'false': 0}
    for sample, verdict, _ in replay(integrity, iter(samples), scenario_for):
        if verdict.state == 'identified' and previous != 'identified':
            out['label'] = verdict.label
            truth_then = failure if verdict.first_reached >= AT_S else INTACT
            out['correct'] = failure.damaged and verdict.label == truth_then.label
            if out['correct']:
                out['delay'] = sample.t - AT_S
            else:
                out['false'] += 1
        previous = verdict.state
    ranked = sorted(((k, v) for k, v in verdict.residuals.items() if math.isfinite(v)),
                    key=lambda kv: kv[1])
    out.update(state=verdict.state, located=list(verdict.located), message=verdict.message,
               best=[(k, round(v, 2)) for k, v in ranked[:3]])
    return out


def main(argv):
    """Run the table's cases; one JSON line per run appended to OUT."""
    name, out_path, cases, seeds = argv[0], argv[1], argv[2].split(','), int(argv[3])
    direction = float(argv[4]) if len(argv) > 4 and argv[4] else None
    duration = float(argv[5]) if len(argv) > 5 else 1800.0
    cells = [c == 'yes' for c in argv[6].split(',')] if len(argv) > 6 else [False, True]
    for load_cells in cells:
        for case in cases:
            failure = INTACT if case == 'intact' else Condition.from_spec(case)
            for seed in range(seeds):
                started = time.monotonic()
                samples = run_case(name, None if case == 'intact' else case, at_s=AT_S,
                                   duration_s=duration, seed=seed, load_cells=load_cells,
                                   current=_current(name, 'head') if direction is None
                                   else (1.0289, direction))
                if case != 'intact':
                    samples = samples[::DECIMATE]
                result = identify(name, samples, failure)
                result.update(scenario=name, case=case, cells=load_cells, seed=seed,
                              direction=direction, wall=round(time.monotonic() - started, 1))
                with open(out_path, 'a', encoding='utf-8') as out:
                    out.write(json.dumps(result) + '\n')
                print(case, load_cells, seed, result['state'], result['label'], result['delay'],
                      result['best'], flush=True)


if __name__ == '__main__':
    main(sys.argv[1:])
