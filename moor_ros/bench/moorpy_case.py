# Copyright 2026 moor_ros maintainers
# Licensed under the Apache License, Version 2.0
"""The same mooring in MoorPy: the tests' independent oracle and the benchmark's reference.

NREL's MoorPy (PyPI ``moorpy``, installed with the test extras) solves the same anchors, chain
and buoys with the anchors and the fairleads fixed and the buoys free; :func:`build_moorpy`
makes the MoorPy system from a ``moor equilibrium --json`` document and
:func:`solve_with_moorpy` returns the buoy positions and the line tensions it finds.

MoorPy conventions this module relies on (checked against the MoorPy 1.3.0 source):

* ``System(depth=h, rho=, g=)``; z = 0 at the free surface, seabed at z = -h. Its default
  line and point property libraries (YAML files parsed on every ``System()``) are not needed
  here, so empty ones are passed.
* Line wet weight is NOT taken from a ``w`` key: ``Line.staticSolve`` recomputes
  ``w = (m - pi/4*d_vol**2*rho)*g`` on every solve. We therefore give the line type
  ``m = w/g`` and ``d_vol = 0`` (wet weight == dry weight), which reproduces the requested wet
  weight exactly.
* Points: type 1 fixed, 0 free, -1 coupled. A free point gets ``-m*g + v*rho*g`` vertical
  force (the buoyancy only while ``r_z + zSpan[1] < 0``, i.e. fully submerged; default
  zSpan = [-1, 1], here set to [0, diameter] so it means "sphere top below the surface") plus
  a seabed reaction ``max(m - v*rho, 0)*g*...`` that is zero for a buoyant point, plus
  ``fExt`` (zero here) plus the attached line end forces.
* ``Line.fA`` / ``Line.fB`` are the forces the line exerts ON the points at its ends A / B
  (global frame); ``Line.TA`` / ``Line.TB`` are their norms.
* Seabed contact is only modelled at end A, and the friction coefficient passed to
  ``addLine(cb=...)`` is overwritten in ``staticSolve`` by ``-depth - rA_z``; for an anchor
  lying exactly on the seabed this is 0, i.e. frictionless touchdown (what we want). So the
  anchor must be end A of the anchor->buoy line. A suspended line that would dip onto the
  seabed is handled by Catenary's "U" profile.
* ``solveEquilibrium(tol=..., maxIter=..., no_fail=True)`` returns False only when it hits
  maxIter; its other early exits ("going in circles") still return True, so convergence is
  additionally checked via the residual force on the free points.
* MoorPy calls ``breakpoint()`` on some of its error paths. While it runs,
  ``PYTHONBREAKPOINT=0`` is set and ``sys.breakpointhook`` is a no-op that counts the calls
  (reported as ``breakpoints``), so a test never stops in a debugger.
"""

import contextlib
import io
import math
import os
import sys

# Inextensible chain: EA large enough that stretch is negligible (<1e-4 m)
# (0.02 mm vs. the exact inextensible solution in the reference case).
EA_INEXTENSIBLE = 1.0e13

POSITION_TOL = 1.0e-5  # m, step-size tolerance passed to solveEquilibrium
MAX_ITER = 1000
RESIDUAL_TOL_REL = 1.0e-6  # residual force tolerance relative to the load scale

# MoorPy's property libraries, empty: line types and point masses are given explicitly.
_NO_LINE_PROPS = {}
_NO_POINT_PROPS = {'AnchorProps': {}, 'BuoyProps': {}, 'ConnectProps': {}, 'DesignProps': {}}


def _buoy_mass_volume(buoy, rho, g):
    """Return (m [kg], v [m^3]) such that v*rho*g - m*g == net_buoyancy."""
    net = float(buoy['net_buoyancy'])
    d = buoy.get('diameter')
    if d is not None and d > 0:
        v = math.pi * float(d) ** 3 / 6.0
        m = (v * rho * g - net) / g
        if m >= 0.0:
            return m, v
    # no diameter, or buoy lighter than the displaced water allows: lump it all
    # into the volume (m = 0 keeps MoorPy's seabed reaction term at zero)
    return 0.0, net / (rho * g)


@contextlib.contextmanager
def moorpy_guard(counter):
    """Silence MoorPy: no output, ``breakpoint()`` disabled (calls counted in counter[0])."""
    def hook(*args, **kwargs):
        counter[0] += 1

    saved_env = os.environ.get('PYTHONBREAKPOINT')
    saved_hook = sys.breakpointhook
    os.environ['PYTHONBREAKPOINT'] = '0'
    sys.breakpointhook = hook
    sink = io.StringIO()
    try:
        with contextlib.redirect_stdout(sink), contextlib.redirect_stderr(sink):
            yield
    finally:
        sys.breakpointhook = saved_hook
        if saved_env is None:
            os.environ.pop('PYTHONBREAKPOINT', None)
        else:
            os.environ['PYTHONBREAKPOINT'] = saved_env


def build_moorpy(case: dict):
    """Build and initialise the MoorPy system of a case (see :func:`solve_with_moorpy`).

    Call inside :func:`moorpy_guard`. Returns (system, buoy points, AC lines, SC lines, load
    scale [N]).
    """
    import numpy as np
    os.environ.setdefault('MPLBACKEND', 'Agg')  # MoorPy imports matplotlib
    import moorpy as mp

    h = float(case['water_depth'])
    g = float(case.get('g', 9.81))
    rho = float(case.get('rho', 1025.0))
    lines, buoys = case['lines'], case['buoys']
    if len(lines) != len(buoys):
        raise ValueError('one buoy per line is required')
    ms = mp.System(depth=h, rho=rho, g=g, lineProps=_NO_LINE_PROPS, pointProps=_NO_POINT_PROPS)
    buoy_pts, ac_lines, sc_lines = [], [], []
    load_scale = 0.0
    for i, (ln, bu) in enumerate(zip(lines, buoys)):
        w = float(ln['weight_per_length'])
        tname = f'seg{i}'
        # w = (m - pi/4 d_vol^2 rho) g  ->  d_vol = 0, m = w/g
        ms.setLineType(name=tname, lineType={
            'name': tname, 'm': w / g, 'd_vol': 0.0, 'w': w, 'EA': EA_INEXTENSIBLE,
            'material': 'chain', 'd_nom': 0.0, 'MBL': 0.0, 'cost': 0.0})
        anchor = np.array(ln['anchor'], dtype=float)
        anchor[2] = max(anchor[2], -h)  # exactly on the seabed
        fair = np.array(ln['fairlead'], dtype=float)
        m_b, v_b = _buoy_mass_volume(bu, rho, g)

        pa = ms.addPoint(1, anchor)
        pb = ms.addPoint(0, np.array(bu['position'], dtype=float), m=m_b, v=v_b)
        # keep the buoyancy "fully submerged" unless the sphere itself
        # (above its lower attachment point) reaches the surface
        d_b = bu.get('diameter') or 0.0
        pb.zSpan = np.array([0.0, max(float(d_b), 1e-6)])
        pf = ms.addPoint(1, fair)

        # anchor must be end A (only end A gets seabed contact)
        lac = ms.addLine(float(ln['length_ac']), tname, pointA=pa.number,
                         pointB=pb.number)
        lsc = ms.addLine(float(ln['length_sc']), tname, pointA=pb.number,
                         pointB=pf.number)
        buoy_pts.append(pb)
        ac_lines.append(lac)
        sc_lines.append(lsc)
        load_scale = max(load_scale, abs(float(bu['net_buoyancy'])),
                         w * (float(ln['length_ac']) + float(ln['length_sc'])))
    ms.initialize()
    return ms, buoy_pts, ac_lines, sc_lines, load_scale


def solve_with_moorpy(case: dict) -> dict:
    """Solve the buoy equilibrium of a case with MoorPy, anchors and fairleads fixed.

    ``case`` is::

        {'water_depth': h [m], 'g': 9.81, 'rho': 1025.0,
         'lines': [{'name': str, 'anchor': [x, y, z], 'fairlead': [x, y, z],
                    'length_ac': m, 'length_sc': m, 'weight_per_length': N/m}],
         'buoys': [{'diameter': m, 'net_buoyancy': N, 'position': [x, y, z]}]}

    One buoy per line, same order; a buoy's ``position`` is its lower point (where both
    segments attach), used only as the initial guess. z = 0 at the surface, seabed at z = -h,
    anchors on the seabed.

    Returns ``{'converged': bool, 'buoys': [[x, y, z], ...] (attachment points),
    'tension_fairlead': [N per line], 'tension_anchor': [N per line]}`` plus diagnostics:
    ``horizontal_tension_fairlead``, ``vertical_tension_fairlead``, ``tension_buoy_ac``,
    ``tension_buoy_sc``, ``touchdown_length`` (per line), ``residual`` [N], ``breakpoints``
    (MoorPy ``breakpoint()`` calls) and ``error`` (None, or the exception MoorPy raised).
    """
    import numpy as np

    h = float(case['water_depth'])
    lines = case['lines']
    buoys = case['buoys']
    n = len(lines)
    nan = [float('nan')] * n
    out = {
        'converged': False,
        'buoys': [list(map(float, b['position'])) for b in buoys],
        'tension_fairlead': list(nan),
        'tension_anchor': list(nan),
        'horizontal_tension_fairlead': list(nan),
        'vertical_tension_fairlead': list(nan),
        'tension_buoy_ac': list(nan),
        'tension_buoy_sc': list(nan),
        'touchdown_length': list(nan),
        'residual': float('nan'),
        'breakpoints': 0,
        'error': None,
    }

    breakpoints = [0]
    try:
        with moorpy_guard(breakpoints):
            ms, buoy_pts, ac_lines, sc_lines, load_scale = build_moorpy(case)
            ok = ms.solveEquilibrium(tol=POSITION_TOL, maxIter=MAX_ITER, no_fail=True)

            resid = 0.0
            for pb in buoy_pts:
                f = np.array(pb.getForces(), dtype=float)
                if pb.r[2] <= -h + 1e-6 and f[2] < 0.0:
                    # resting on the seabed: the seabed carries Fz (as in MoorPy's solver)
                    f[2] = 0.0
                resid = max(resid, float(np.max(np.abs(f))))
            out['residual'] = resid
            out['converged'] = bool(ok) and resid <= RESIDUAL_TOL_REL * max(load_scale, 1.0)

            for i in range(n):
                lac, lsc = ac_lines[i], sc_lines[i]
                out['buoys'][i] = [float(c) for c in buoy_pts[i].r]
                out['tension_fairlead'][i] = float(lsc.TB)
                out['horizontal_tension_fairlead'][i] = float(np.hypot(lsc.fB[0], lsc.fB[1]))
                # downward pull on the vessel, as positive
                out['vertical_tension_fairlead'][i] = float(-lsc.fB[2])
                out['tension_anchor'][i] = float(lac.TA)
                out['tension_buoy_ac'][i] = float(lac.TB)
                out['tension_buoy_sc'][i] = float(lsc.TA)
                out['touchdown_length'][i] = float(lac.LBot)
    except Exception as exc:  # MoorPy raises on catenary / solver failures
        out['converged'] = False
        out['error'] = f'{type(exc).__name__}: {exc}'
    out['breakpoints'] = breakpoints[0]
    return out
