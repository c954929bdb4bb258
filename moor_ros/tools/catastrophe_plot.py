# Copyright 2026 moor_ros maintainers
# Licensed under the Apache License, Version 2.0
"""The catastrophe-set chart in the style of the paper's Figure 4 (matplotlib, Agg)."""

from moor_ros.model.parameters import PARAMETERS
import numpy as np

STYLES = ('-', '--', '-.', ':')
MARKERS = {'static': None, 'dynamic': 'o'}
NAMES = {'I': 'I stable', 'II': 'II static loss', 'III': 'III dynamic loss'}


def figure4(results):
    """One chart of every set's boundaries: colour by depth, line style by scenario.

    Static boundaries (I <-> II) are plain lines, dynamic ones (I <-> III) carry dots. The
    regions of each scenario with boundaries are labelled at the centre of their grid nodes; a
    set without any boundary is named in the legend with the region it lies in. Grid points
    without an equilibrium (region none: the model failed there) are grey crosses.

    Args:
        results: finished :class:`moor_ros.model.catastrophe.plane.CatastropheSet` s sharing axes.

    Returns:
        The matplotlib Figure (Agg canvas).
    """
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure
    from matplotlib.lines import Line2D

    fig = Figure(figsize=(8.0, 6.2))
    FigureCanvasAgg(fig)
    ax = fig.add_subplot(1, 1, 1)
    spec0 = results[0].spec
    labels = list(dict.fromkeys(r.spec.label for r in results))
    depths = sorted({r.spec.depth for r in results if r.spec.depth is not None})
    colours = {d: f'C{k}' for k, d in enumerate(depths)}
    handles = []
    for r in results:
        colour = colours.get(r.spec.depth, 'k')
        style = STYLES[labels.index(r.spec.label) % len(STYLES)]
        depth = '' if r.spec.depth is None else f', h = {r.spec.depth:g} m'
        if not r.curves:
            region = max(r.fractions, key=r.fractions.get) if r.fractions else '?'
            handles.append(Line2D([], [], color=colour, ls=style, alpha=0.5,
                                  label=f'{r.spec.label}{depth}: no boundary (all {region})'))
        for kind in ('static', 'dynamic'):
            curves = [c for c in r.curves if c.kind == kind]
            for c in curves:
                ax.plot(c.points[:, 0], c.points[:, 1], color=colour, ls=style, lw=1.8,
                        marker=MARKERS[kind], markersize=3, markevery=3)
            if curves:
                handles.append(Line2D([], [], color=colour, ls=style, lw=1.8,
                                      marker=MARKERS[kind], markersize=3,
                                      label=f'{r.spec.label}{depth}: {kind}'))
    failed = [spec0.values(p.s, p.t) for r in results for row in r.grid for p in row
              if not p.converged]
    if failed:
        xy = np.array(failed)
        ax.plot(xy[:, 0], xy[:, 1], ls='none', marker='x', color='0.5', markersize=6,
                clip_on=False, zorder=5)  # visible on the border of the plane too
        handles.append(Line2D([], [], ls='none', marker='x', color='0.5', markersize=6,
                              label=f'no equilibrium (region none): {len(failed)} point(s)'))
    bounded = [label for label in labels
               if any(r.curves for r in results if r.spec.label == label)]
    for label in bounded:
        _label_regions(ax, [r for r in results if r.spec.label == label],
                       label if len(bounded) > 1 else '')
    ax.set_xlim(spec0.x.minimum, spec0.x.maximum)
    ax.set_ylim(spec0.y.minimum, spec0.y.maximum)
    ax.set_xlabel(PARAMETERS[spec0.x.name].axis_label())
    ax.set_ylabel(PARAMETERS[spec0.y.name].axis_label())
    ax.set_title(f'Catastrophe sets: {", ".join(labels)}')
    ax.grid(True, lw=0.3, alpha=0.5)
    ax.legend(handles=handles, fontsize=7.5, loc='upper left', bbox_to_anchor=(1.01, 1.0),
              borderaxespad=0.0, title='regions: ' + ', '.join(NAMES.values()),
              title_fontsize=7.5)
    fig.tight_layout()
    return fig


def _label_regions(ax, results, suffix):
    """Write I / II / III at the centre of the grid nodes in that region (all depths)."""
    spec = results[0].spec
    for region in ('I', 'II', 'III'):
        points = [spec.values(p.s, p.t) for r in results for row in r.grid for p in row
                  if p.region == region]
        if not points:
            continue
        x, y = np.mean(points, axis=0)
        text = f'{region} ({suffix})' if suffix else region
        ax.text(x, y, text, ha='center', va='center', fontsize=13, fontweight='bold',
                color='0.35', alpha=0.8)
