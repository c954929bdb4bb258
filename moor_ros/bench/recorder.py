# Copyright 2026 moor_ros maintainers
# Licensed under the Apache License, Version 2.0
"""`moor bench`'s recorder step: sustained messages per second into a bag, and what was lost.

A trial starts ``moor_recorder`` (``python -m moor_ros.ros.recorder``, default settings,
recording only :data:`TOPIC`) in one process and :mod:`moor_ros.bench.publisher` in
another, both on loopback DDS with a random domain id. The publisher sends numbered
``std_msgs/msg/Float64MultiArray`` messages (reliable, keep-last 1000) at a fixed rate, or as
fast as it can (rate 0), for the trial's duration and waits until the recorder acknowledged
everything; the recorder is then stopped with SIGINT, which finishes the bag. The bag is read
back with :class:`moor_ros.bag.BagReader`: ``recorded`` = distinct sequence numbers in it,
``lost`` = published - recorded, ``msgs_per_s`` = recorded / publishing time.

Full run: a 30 s trial at the 20,000 msg/s target; then, if nothing was lost, a 30 s trial
as fast as the publisher can, else a 30 s trial at 75 % of the rate offered. The reported
numbers are those of the fastest trial without loss (the highest rate found with zero loss),
else of the first trial; every trial is listed. Quick run: one 3 s trial at 5,000 msg/s.

On Linux, each trial also reports how many UDP datagrams the kernel dropped for want of
socket buffer (``/proc/net/snmp`` ``RcvbufErrors``, system-wide): that, not the recorder's
Python, is where messages go missing once the machine is saturated.
"""

import os
from pathlib import Path
import signal
import struct
import subprocess
import sys
import tempfile
import threading
import time

import yaml

TOPIC = '/moor/bench/seq'
FULL_DURATION_S = 30.0
QUICK_RATE_HZ = 5000.0
QUICK_DURATION_S = 3.0
TARGET_HZ = 20000.0
START_S = 60.0  # [s] longest wait for a process to come up
STOP_S = 30.0  # [s] longest wait for the recorder to finish its bag


class _Child:
    """A child process whose stdout and stderr lines are collected by a thread."""

    def __init__(self, cmd, env):
        self.lines = []
        self.proc = subprocess.Popen(cmd, env=env, stdout=subprocess.PIPE,
                                     stderr=subprocess.STDOUT, text=True)
        self._thread = threading.Thread(target=self._read, daemon=True)
        self._thread.start()

    def _read(self):
        for line in self.proc.stdout:
            if len(self.lines) < 10000:
                self.lines.append(line.rstrip('\n'))

    def find(self, prefix):
        return [line for line in list(self.lines) if line.startswith(prefix)]

    def wait_for(self, predicate, timeout) -> bool:
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            if predicate():
                return True
            if self.proc.poll() is not None:
                time.sleep(0.2)  # the reader thread may still hold the last lines
                return predicate()
            time.sleep(0.05)
        return predicate()

    def cpu_seconds(self):
        """User + system CPU time so far [s] (Linux), or None."""
        try:
            fields = Path(f'/proc/{self.proc.pid}/stat').read_text().rsplit(')', 1)[1].split()
            return (int(fields[11]) + int(fields[12])) / os.sysconf('SC_CLK_TCK')
        except (OSError, IndexError, ValueError):
            return None

    def stop(self, sig=signal.SIGINT, timeout=STOP_S):
        """Stop by PID (``sig``, then SIGKILL after ``timeout``); returns the exit code."""
        if self.proc.poll() is None:
            try:
                os.kill(self.proc.pid, sig)
                self.proc.wait(timeout=timeout)
            except subprocess.TimeoutExpired:
                os.kill(self.proc.pid, signal.SIGKILL)
                self.proc.wait(timeout=10.0)
            except ProcessLookupError:
                pass
        self._thread.join(timeout=5.0)
        return self.proc.returncode

    def tail(self, count=3) -> str:
        return ' | '.join(self.lines[-count:])


def _udp_rcvbuf_errors():
    try:
        rows = [line.split() for line in Path('/proc/net/snmp').read_text().splitlines()
                if line.startswith('Udp:')]
        return int(rows[1][rows[0].index('RcvbufErrors')])
    except (OSError, IndexError, ValueError):
        return None


def _on_disk(bag: Path) -> int:
    try:
        meta = yaml.safe_load((bag / 'metadata.yaml').read_text())
        return int(meta['rosbag2_bagfile_information']['message_count'])
    except (OSError, yaml.YAMLError, KeyError, TypeError, ValueError):
        return 0


def run_trial(rate: float, duration: float, env: dict, folder: Path) -> dict:
    """One recorder trial (see the module docstring); raises RuntimeError when it cannot run."""
    from moor_ros.bag import BagReader
    bag = folder / f'bench_bag_{int(rate)}_{time.monotonic_ns()}'
    recorder = _Child([sys.executable, '-m', 'moor_ros.ros.recorder', '-o', str(bag),
                       '--topics', TOPIC], env)
    publisher = None
    try:
        if not recorder.wait_for(lambda: recorder.find('[INFO]'), START_S):
            raise RuntimeError(f'the recorder did not start: {recorder.tail()}')
        udp_before = _udp_rcvbuf_errors()
        publisher = _Child([sys.executable, '-m', 'moor_ros.bench.publisher', TOPIC,
                            f'{rate:g}', f'{duration:g}'], env)
        if not publisher.wait_for(lambda: publisher.find('DONE'), START_S + 3 * duration + 60):
            raise RuntimeError(f'the publisher did not finish: {publisher.tail()}')
        if publisher.find('NOSUBSCRIBER'):
            raise RuntimeError('the recorder never subscribed to the publisher')
        _, sent, elapsed, acked = publisher.find('DONE')[0].split()
        sent, elapsed = int(sent), float(elapsed)
        udp_after = _udp_rcvbuf_errors()
        # everything acknowledged has reached the recorder; let it reach the disk (bounded:
        # until all of it is there, or the count stood still for 2 s, or 15 s)
        deadline = time.monotonic() + 15.0
        last, still = -1, time.monotonic()
        while time.monotonic() < deadline:
            count = _on_disk(bag)
            if count >= sent:
                break
            if count != last:
                last, still = count, time.monotonic()
            elif time.monotonic() - still >= 2.0:
                break
            time.sleep(0.25)
        cpu = recorder.cpu_seconds()
        code = recorder.stop(signal.SIGINT)
        if code != 0:
            raise RuntimeError(f'the recorder exited with {code}: {recorder.tail()}')
        reader = BagReader(bag)
        seqs = set()
        for message in reader.messages():
            if len(message.data) >= 16:
                seqs.add(struct.unpack_from('<d', message.data, len(message.data) - 16)[0])
        recorded = len(seqs)
        return {'rate_hz': rate, 'duration_s': duration, 'published': sent,
                'recorded': recorded, 'lost': sent - recorded,
                'offered_msgs_per_s': sent / elapsed if elapsed > 0 else None,
                'msgs_per_s': recorded / elapsed if elapsed > 0 else None,
                'publish_s': elapsed, 'acked': acked == '1', 'bag_complete': reader.indexed,
                'recorder_cpu_s': cpu,
                'udp_rcvbuf_errors': (udp_after - udp_before
                                      if udp_before is not None and udp_after is not None
                                      else None)}
    finally:
        if publisher is not None:
            publisher.stop()
        recorder.stop()


def _describe(trial) -> str:
    rate = 'as fast as possible' if trial['rate_hz'] == 0 else f'{trial["rate_hz"]:.0f} msg/s'
    return (f'{rate} for {trial["duration_s"]:g} s: published {trial["published"]}, '
            f'recorded {trial["recorded"]} ({trial["msgs_per_s"]:.0f} msg/s), '
            f'lost {trial["lost"]}')


def bench_recorder(quick: bool, progress) -> dict:
    """Return the ``recorder`` entry of `moor bench`."""
    from moor_ros.ros.dds import child_environment
    trials = []
    with tempfile.TemporaryDirectory(prefix='moor_bench_rec_') as tmp:
        folder = Path(tmp)

        def trial(rate, duration, label):
            progress(f'recorder: {label}: '
                     f'{"as fast as possible" if rate == 0 else f"{rate:.0f} msg/s"} for '
                     f'{duration:g} s')
            result = run_trial(rate, duration, child_environment(), folder)
            result['label'] = label
            trials.append(result)
            progress(f'recorder: {_describe(result)}')
            return result

        if quick:
            chosen = trial(QUICK_RATE_HZ, QUICK_DURATION_S, 'quick')
        else:
            first = trial(TARGET_HZ, FULL_DURATION_S, 'at the target rate')
            if first['lost'] == 0:
                trial(0.0, FULL_DURATION_S, 'as fast as possible')
            else:
                # the publisher's own pace, if it could not offer the target, else 75 %
                base = min(TARGET_HZ, first['offered_msgs_per_s'] or TARGET_HZ)
                trial(max(1000.0, 1000.0 * int(0.75 * base / 1000.0)), FULL_DURATION_S,
                      'at a lower rate')
            clean = [t for t in trials if t['lost'] == 0]
            chosen = max(clean, key=lambda t: t['msgs_per_s']) if clean else first
    out = {'msgs_per_s': chosen['msgs_per_s'], 'lost': chosen['lost'],
           'published': chosen['published'], 'recorded': chosen['recorded'],
           'rate_hz': chosen['rate_hz'], 'duration_s': chosen['duration_s'],
           'topic': TOPIC, 'target_msgs_per_s': TARGET_HZ, 'trials': trials,
           'measured': ('moor_recorder process (defaults) recording numbered '
                        'std_msgs/Float64MultiArray messages (2 doubles) from a publisher '
                        'process (reliable, keep-last 1000) over loopback UDP; msgs_per_s = '
                        'distinct messages in the finished bag / publishing time of the '
                        f'reported trial ({_describe(chosen)}); lost = published - recorded'
                        + ('' if quick else '; reported trial = the fastest without loss')
                        + ('; rate_hz 0 = as fast as the publisher could'
                           if chosen['rate_hz'] == 0 else ''))}
    if quick:
        out['note'] = (f'quick: recorder at {QUICK_RATE_HZ:.0f} msg/s for '
                       f'{QUICK_DURATION_S:g} s instead of 30 s at the target')
    return out
