# Copyright 2026 moor_ros maintainers
# Licensed under the Apache License, Version 2.0
"""`moor bench`'s ``memory`` entry (peak RSS of a `moor demo` process) and ``machine`` entry."""

from datetime import datetime, timezone
import json
import os
import platform
import subprocess
import sys
import tempfile
import time

from moor_ros.bench.harness import DEMO_DURATION_S, moorpy_version, stop_process
from moor_ros.ros.dds import child_environment


# --- memory ---------------------------------------------------------------------------------

def bench_memory(quick: bool, progress) -> dict:
    """Measure the ``memory`` entry: peak RSS of a `moor demo` process."""
    duration = DEMO_DURATION_S
    with tempfile.TemporaryDirectory(prefix='moor_bench_') as folder:
        bag = os.path.join(folder, 'demo_bag')
        cmd = [sys.executable, '-m', 'moor_ros.cli', 'demo', '--duration',
               f'{duration:g}', '--output', bag, '--force', '--json']
        progress(f'memory: moor demo --duration {duration:g} (paper-g2, default time scale)')
        begin = time.monotonic()
        proc = subprocess.Popen(cmd, env=child_environment(), stdout=subprocess.PIPE,
                                stderr=subprocess.PIPE, text=True)
        try:
            # wait4 reports this child's own peak RSS (RUSAGE_CHILDREN would be the largest
            # of every child this process ever waited for)
            deadline = time.monotonic() + 600.0
            while True:
                pid, status, usage = os.wait4(proc.pid, os.WNOHANG)
                if pid:
                    break
                if time.monotonic() > deadline:
                    raise RuntimeError('moor demo did not finish in 600 s')
                time.sleep(0.1)
            proc.returncode = os.waitstatus_to_exitcode(status)
            output, errors = proc.communicate(timeout=10.0)
        finally:
            stop_process(proc)
        wall = time.monotonic() - begin
    if proc.returncode != 0:
        last = (errors or '').strip().splitlines()[-1:] or ['']
        raise RuntimeError(f'moor demo exited with {proc.returncode}: {last[0]}')
    try:
        simulated = json.loads(output).get('simulated_s')
    except ValueError:
        simulated = None
    return {'demo_peak_rss_mib': usage.ru_maxrss / 1024.0, 'demo_duration_s': duration,
            'simulated_s': simulated, 'wall_s': wall, 'scenario': 'paper-g2',
            'measured': 'ru_maxrss of the moor demo process (wait4)'}


# --- machine --------------------------------------------------------------------------------

def machine() -> dict:
    """Return the ``machine`` entry."""
    import numpy
    import scipy
    cpu = None
    try:
        with open('/proc/cpuinfo', encoding='utf-8') as stream:
            for line in stream:
                if line.startswith('model name'):
                    cpu = line.split(':', 1)[1].strip()
                    break
    except OSError:
        pass
    try:
        usable = len(os.sched_getaffinity(0))
    except AttributeError:
        usable = os.cpu_count()
    try:
        load = [round(v, 2) for v in os.getloadavg()]
    except OSError:
        load = None
    return {'cpu_count': os.cpu_count(), 'usable_cpus': usable, 'cpu': cpu,
            'python': platform.python_version(), 'numpy': numpy.__version__,
            'scipy': scipy.__version__, 'moorpy': moorpy_version(),
            'platform': platform.platform(), 'load_average_at_start': load,
            'date': datetime.now(timezone.utc).strftime('%Y-%m-%dT%H:%M:%SZ')}
