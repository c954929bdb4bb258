# Copyright 2026 moor_ros maintainers
# Licensed under the Apache License, Version 2.0
"""`moor report`: PNG plots and a summary of a recorded bag."""

import json
from pathlib import Path

from moor_ros.tools.outputs import OutputError

DESCRIPTION = ('Read a recorded bag (rosbag2 directory with MCAP) and write PNG plots and a '
               'summary.')


def add_arguments(parser):
    """Add the options of `moor report`."""
    parser.add_argument('bag', help='bag directory')
    parser.add_argument('--output', help='folder for the plots (default BAG/report)')
    parser.add_argument('--json', action='store_true', help='print the summary as JSON')
    parser.add_argument('--force', action='store_true', help='replace an earlier report')


def main(args) -> int:
    """Run `moor report`; returns the exit status."""
    from moor_ros.tools.report import check_outputs, plot, read_run, summary, summary_text
    from moor_ros.tools.report import write_summary
    run = read_run(args.bag)
    folder = Path(args.output) if args.output else Path(args.bag) / 'report'
    if folder.exists() and not folder.is_dir():
        raise OutputError(f'{folder} exists and is not a folder')
    check_outputs(folder, args.force)
    doc = summary(run)
    doc['plots'] = [str(p) for p in plot(run, folder, args.force)]
    doc['summary'] = str(write_summary(folder, doc, args.force))
    print(json.dumps(doc, indent=2) if args.json else
          summary_text(doc) + '\nplots: ' + ', '.join(doc['plots']))
    return 0
