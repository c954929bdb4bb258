# Copyright 2026 moor_ros maintainers
# Licensed under the Apache License, Version 2.0
"""`moor report DIR`: offline analysis of a recorded run (a rosbag2 directory with MCAP).

Reads the bag with `mcap-ros2-support` (no ROS graph needed), puts every series on the
simulated time axis (from ``/clock`` where recorded, else message stamps or receive time), and
writes PNG plots plus a text/JSON summary.
"""

from collections import Counter, defaultdict
from dataclasses import dataclass, field
import math
from pathlib import Path

import numpy as np

from moor_ros.tools.outputs import OutputError

NS = '/moor'


class BagError(OutputError):
    """A bag cannot be read (missing, not a bag, corrupt)."""


@dataclass
class Run:
    """The series of a recording, on the simulated time axis [s]."""

    counts: Counter = field(default_factory=Counter)
    track: list = field(default_factory=list)  # (t, x, y, yaw)
    margin: list = field(default_factory=list)  # (t, margin)
    region: list = field(default_factory=list)  # (t, region)
    tension: list = field(default_factory=list)  # (t, values)
    tension_labels: list = field(default_factory=list)
    buoys: list = field(default_factory=list)  # (t, [z...])
    complete: bool = True
    problem: str = ''


def bag_file(path) -> Path:
    """The MCAP file of a bag directory (or the file itself)."""
    p = Path(path)
    if p.is_file() and p.suffix == '.mcap':
        return p
    if not p.is_dir():
        raise BagError(f'{path}: no such bag directory')
    files = sorted(p.glob('*.mcap'))
    if not files:
        raise BagError(f'{path}: not a bag (no .mcap file inside)')
    return files[0]


def read_run(path) -> Run:
    """Read a recording into a :class:`Run`; a truncated file gives what was readable."""
    from mcap.exceptions import McapError
    from mcap_ros2.reader import read_ros2_messages

    source = bag_file(path)
    run = Run()
    clock = []  # (log_time_ns, sim seconds)
    pending = []  # messages without stamps: (log_time_ns, kind, value)
    try:
        with open(source, 'rb') as handle:
            for item in read_ros2_messages(handle, log_time_order=False):
                topic = item.channel.topic
                run.counts[topic] += 1
                msg, log = item.ros_msg, item.log_time_ns
                if topic == '/clock':
                    clock.append((log, msg.clock.sec + msg.clock.nanosec * 1e-9))
                elif topic == f'{NS}/vessel/odom':
                    q = msg.pose.pose.orientation
                    yaw = math.atan2(2.0 * (q.w * q.z + q.x * q.y),
                                     1.0 - 2.0 * (q.y * q.y + q.z * q.z))
                    run.track.append((_stamp(msg), msg.pose.pose.position.x,
                                      msg.pose.pose.position.y, yaw))
                elif topic == f'{NS}/buoys':
                    run.buoys.append((_stamp(msg), [p.position.z for p in msg.poses]))
                elif topic == f'{NS}/stability/margin':
                    pending.append((log, 'margin', msg.data))
                elif topic == f'{NS}/stability/region':
                    pending.append((log, 'region', msg.data))
                elif topic == f'{NS}/lines/tension':
                    if not run.tension_labels and msg.layout.dim:
                        run.tension_labels = msg.layout.dim[0].label.split(',')
                    pending.append((log, 'tension', list(msg.data)))
    except (McapError, EOFError, ValueError, OSError) as err:
        run.complete, run.problem = False, f'{type(err).__name__}: {err}'
    if not any(run.counts.values()) and not run.complete:
        raise BagError(f'{path}: unreadable bag ({run.problem})')
    to_sim = _time_map(clock)
    for log, kind, value in sorted(pending, key=lambda p: p[0]):
        getattr(run, kind).append((to_sim(log), value))
    run.track.sort()
    run.buoys.sort(key=lambda b: b[0])
    return run


def _stamp(msg):
    return msg.header.stamp.sec + msg.header.stamp.nanosec * 1e-9


def _time_map(clock):
    """Receive time [ns] -> simulated time [s], from the recorded /clock."""
    if len(clock) >= 2:
        clock.sort()
        logs = np.array([c[0] for c in clock], dtype=float)
        sims = np.array([c[1] for c in clock])
        return lambda log: float(np.interp(log, logs, sims))
    base = clock[0][0] if clock else None
    return lambda log: (log - (base or 0)) * 1e-9


def summary(run: Run) -> dict:
    """Key figures of a run."""
    out = {'complete': run.complete, 'problem': run.problem,
           'messages': dict(sorted(run.counts.items()))}
    if run.track:
        t, x, y, yaw = (np.array(v) for v in zip(*run.track))
        out['simulated_s'] = float(t[-1] - t[0])
        out['vessel'] = {'x_range': [float(x.min()), float(x.max())],
                         'y_range': [float(y.min()), float(y.max())],
                         'yaw_range_deg': [math.degrees(yaw.min()), math.degrees(yaw.max())]}
    if run.region:
        regions = Counter(r for _, r in run.region)
        out['regions_seen'] = dict(regions)
        out['final_region'] = run.region[-1][1]
    if run.margin:
        values = np.array([m for _, m in run.margin])
        finite = values[np.isfinite(values)]
        out['min_margin'] = float(finite.min()) if finite.size else None
        out['final_margin'] = float(values[-1])
    if run.tension:
        values = np.array([v for _, v in run.tension])
        per = defaultdict(dict)
        for k, label in enumerate(run.tension_labels):
            line, _, kind = label.partition('.')
            per[line][f'max_{kind}'] = float(values[:, k].max())
        out['lines'] = dict(per)
    return out


def summary_text(doc: dict) -> str:
    """A readable version of :func:`summary`."""
    rows = []
    if not doc['complete']:
        rows.append(f"WARNING: bag read only up to a fault ({doc['problem']})")
    if 'simulated_s' in doc:
        rows.append(f"simulated time: {doc['simulated_s']:.1f} s")
    if 'regions_seen' in doc:
        seen = ', '.join(f'{k} x{v}' for k, v in doc['regions_seen'].items())
        rows.append(f"regions seen: {seen}; final region {doc['final_region']}")
    if doc.get('min_margin') is not None:
        rows.append(f"margin: min {doc['min_margin']:.4e} 1/s, final "
                    f"{doc['final_margin']:.4e} 1/s")
    if 'vessel' in doc:
        v = doc['vessel']
        rows.append(f"vessel x {v['x_range'][0]:.2f}..{v['x_range'][1]:.2f} m, "
                    f"y {v['y_range'][0]:.2f}..{v['y_range'][1]:.2f} m, yaw "
                    f"{v['yaw_range_deg'][0]:.3f}..{v['yaw_range_deg'][1]:.3f} deg")
    for line, values in doc.get('lines', {}).items():
        rows.append(f"{line}: max fairlead tension "
                    f"{values.get('max_tension_fairlead', float('nan')) / 1e3:.1f} kN, max anchor "
                    f"tension {values.get('max_tension_anchor', float('nan')) / 1e3:.1f} kN")
    rows.append('messages: ' + ', '.join(f'{k} {v}' for k, v in doc['messages'].items()))
    return '\n'.join(rows)


def plot(run: Run, folder: Path) -> list:
    """Write the PNG plots; returns their paths."""
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt

    folder.mkdir(parents=True, exist_ok=True)
    written = []

    def save(fig, name):
        path = folder / name
        fig.tight_layout()
        fig.savefig(path, dpi=110)
        plt.close(fig)
        written.append(path)

    if run.track:
        t, x, y, yaw = (np.array(v) for v in zip(*run.track))
        fig, ax = plt.subplots(figsize=(6, 5))
        ax.plot(x, y, lw=1.2)
        ax.plot(x[0], y[0], 'o', label='start')
        ax.plot(x[-1], y[-1], 's', label='end')
        ax.set(xlabel='x [m] (odom)', ylabel='y [m] (odom)', title='Vessel track')
        ax.axis('equal')
        ax.legend()
        ax.grid(True, alpha=0.3)
        save(fig, 'vessel_track.png')
        fig, ax = plt.subplots(figsize=(7, 3.5))
        ax.plot(t, np.degrees(yaw))
        ax.set(xlabel='simulated time [s]', ylabel='heading [deg]', title='Vessel heading')
        ax.grid(True, alpha=0.3)
        save(fig, 'heading.png')
    if run.margin or run.region:
        fig, (ax1, ax2) = plt.subplots(2, 1, figsize=(7, 5), sharex=True)
        if run.margin:
            tm, m = zip(*run.margin)
            ax1.plot(tm, m, '.-')
        ax1.axhline(0.0, color='k', lw=0.8)
        ax1.set(ylabel='margin [1/s]', title='Stability margin and region')
        ax1.grid(True, alpha=0.3)
        if run.region:
            order = ['unknown', 'I', 'II', 'III']
            tr, r = zip(*run.region)
            ax2.step(tr, [order.index(v) if v in order else 0 for v in r], where='post')
            ax2.set_yticks(range(4), order)
        ax2.set(xlabel='simulated time [s]', ylabel='region')
        ax2.grid(True, alpha=0.3)
        save(fig, 'margin_region.png')
    if run.tension:
        t = np.array([v[0] for v in run.tension])
        values = np.array([v[1] for v in run.tension])
        fig, ax = plt.subplots(figsize=(7, 4))
        for k, label in enumerate(run.tension_labels):
            if label.endswith('.tension_fairlead'):
                ax.plot(t, values[:, k] / 1e3, label=label.split('.')[0])
        ax.set(xlabel='simulated time [s]', ylabel='fairlead tension [kN]',
               title='Line tensions')
        ax.legend()
        ax.grid(True, alpha=0.3)
        save(fig, 'line_tensions.png')
    if run.buoys:
        t = np.array([b[0] for b in run.buoys])
        z = np.array([b[1] for b in run.buoys])
        fig, ax = plt.subplots(figsize=(7, 4))
        for j in range(z.shape[1]):
            ax.plot(t, -z[:, j], label=f'buoy {j + 1}')
        ax.invert_yaxis()
        ax.set(xlabel='simulated time [s]', ylabel='depth of buoy centre [m]',
               title='Buoy depths')
        ax.legend()
        ax.grid(True, alpha=0.3)
        save(fig, 'buoy_depths.png')
    return written
