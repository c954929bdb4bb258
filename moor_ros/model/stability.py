# Copyright 2026 moor_ros maintainers
# Licensed under the Apache License, Version 2.0
"""Eigenvalues of the linearised system, margin and region; bifurcation test functions.

Margin and region as in docs/model.md §6. The two test functions of docs/model.md §7 locate
where the region changes: :func:`static_test` (det J) vanishes where a real eigenvalue crosses
zero, :func:`hopf_test` (the determinant of the bialternate product 2J (.) I, whose eigenvalues
are all sums lambda_i + lambda_j, i < j) vanishes where a complex pair crosses the imaginary axis.
"""

from dataclasses import dataclass, field
import functools

import numpy as np

REGIONS = ('I', 'II', 'III', 'unknown')


@dataclass(frozen=True)
class Stability:
    """Linear stability of an equilibrium.

    Attributes:
        region: ``'I'`` stable, ``'II'`` static loss (a real eigenvalue crossed zero), ``'III'``
            dynamic loss (a complex pair crossed); when both kinds are unstable, the kind of the
            eigenvalue with the largest real part.
        margin: -max Re(lambda) [1/s]; > 0 stable.
        eigenvalues: all eigenvalues, sorted by real part, largest first [1/s].
        static_loss: a real eigenvalue has a positive real part.
        dynamic_loss: a complex pair has a positive real part.
        jacobian: the Jacobian the eigenvalues are of.

    The eigenvector of the critical eigenvalue, :attr:`critical_vector`, is computed when first
    asked for: the live monitor needs only the eigenvalues (an eigenvalue-only solve costs 60 %
    of one with vectors).
    """

    region: str
    margin: float
    eigenvalues: np.ndarray
    static_loss: bool
    dynamic_loss: bool
    jacobian: np.ndarray = field(default=None, repr=False, compare=False)

    @functools.cached_property
    def critical_vector(self) -> np.ndarray:
        """Eigenvector of the eigenvalue with the largest real part (unit 2-norm)."""
        values, vectors = np.linalg.eig(self.jacobian)
        return vectors[:, int(np.argmin(np.abs(values - self.eigenvalues[0])))]

    @property
    def critical(self) -> complex:
        """The eigenvalue with the largest real part [1/s]."""
        return complex(self.eigenvalues[0])


def is_real(value: complex, scale: float = 1.0) -> bool:
    """Return True for an eigenvalue LAPACK returned as real (no conjugate partner)."""
    return abs(value.imag) <= 1e-12 * max(scale, abs(value))


def analyse(jacobian: np.ndarray) -> Stability:
    """Classify the equilibrium whose Jacobian is given."""
    values = np.linalg.eigvals(jacobian)
    values = values[np.lexsort((-np.abs(values.imag), -values.real))]
    unstable = values.real > 0.0
    real = np.abs(values.imag) <= 1e-12 * np.maximum(1.0, np.abs(values))  # is_real, vectorised
    static = bool(np.any(unstable & real))
    dynamic = bool(np.any(unstable & ~real))
    if not (static or dynamic):
        region = 'I'
    else:
        region = 'II' if real[0] else 'III'
    return Stability(region=region, margin=float(-values[0].real), eigenvalues=values,
                     static_loss=static, dynamic_loss=dynamic,
                     jacobian=np.array(jacobian, dtype=float))


def unstable_counts(eigenvalues) -> tuple:
    """Numbers of unstable real eigenvalues and of unstable complex pairs.

    Args:
        eigenvalues: eigenvalues of a real matrix [1/s].

    Returns:
        ``(real, pairs)``: eigenvalues with Re > 0 that are real, and conjugate pairs with
        Re > 0.
    """
    values = np.asarray(eigenvalues)
    unstable = values[values.real > 0.0]
    real = sum(1 for v in unstable if is_real(v))
    return real, (len(unstable) - real) // 2


@functools.lru_cache(maxsize=8)
def _bialternate_pattern(n: int):
    """Sparsity pattern of 2A (.) I for n x n matrices: rows, cols, source entries and signs."""
    p, q = np.tril_indices(n, -1)  # index pairs (p, q) with p > q, rows and columns alike
    rp, rq = p[:, None], q[:, None]
    cp, cq = p[None, :], q[None, :]
    shape = (len(p), len(p))
    terms = (((cp == rp) & (cq == rq), rp, rp, 1.0), ((cp == rp) & (cq == rq), rq, rq, 1.0),
             ((cp == rp) & (cq != rq), rq, cq, 1.0), ((cp != rp) & (cq == rq), rp, cp, 1.0),
             (cp == rq, rp, cq, -1.0), (cq == rp, rq, cp, -1.0))
    rows, cols, src_i, src_j, signs = [], [], [], [], []
    for mask, i, j, sign in terms:
        r, c = np.nonzero(mask)
        rows.append(r)
        cols.append(c)
        src_i.append(np.broadcast_to(i, shape)[r, c])
        src_j.append(np.broadcast_to(j, shape)[r, c])
        signs.append(np.full(len(r), sign))
    return (len(p), np.concatenate(rows), np.concatenate(cols), np.concatenate(src_i),
            np.concatenate(src_j), np.concatenate(signs))


def bialternate(matrix: np.ndarray) -> np.ndarray:
    """Return the bialternate product 2A (.) I, of size n(n-1)/2 (Govaerts 2000, section 4.4).

    Its eigenvalues are lambda_i + lambda_j (i < j) for the eigenvalues lambda of A, so it is
    singular exactly where a complex pair of A sits on the imaginary axis (Hopf) or two real
    eigenvalues are opposite (neutral saddle).

    Args:
        matrix: square real matrix A (n >= 2).
    """
    a = np.asarray(matrix, dtype=float)
    m, flat, src_i, src_j, signs = _bialternate_scatter(a.shape[0])
    # np.add.at(out, (rows, cols), ...) as one bincount (the same sums, in the same order)
    return np.bincount(flat, signs * a[src_i, src_j], minlength=m * m).reshape(m, m)


@functools.lru_cache(maxsize=8)
def _bialternate_scatter(n: int):
    m, rows, cols, src_i, src_j, signs = _bialternate_pattern(n)
    return m, rows * m + cols, src_i, src_j, signs


def static_test(jacobian: np.ndarray, eigenvalues=None) -> float:
    """Test function of static loss: det J, signed so that it is > 0 for a stable J [1/s].

    The sign is that of (-1)^n det J (positive when every eigenvalue has Re < 0), the magnitude
    the smallest eigenvalue modulus, so the function is continuous, scaled like an eigenvalue
    and crosses zero linearly where a simple real eigenvalue does.

    Args:
        jacobian: J, n x n.
        eigenvalues: its eigenvalues [1/s], if already known.
    """
    values = np.linalg.eigvals(jacobian) if eigenvalues is None else np.asarray(eigenvalues)
    sign, _ = np.linalg.slogdet(jacobian)
    return float((-1.0) ** jacobian.shape[0] * sign * np.abs(values).min())


def hopf_test(jacobian: np.ndarray, eigenvalues=None) -> float:
    """Test function of dynamic loss: det(2J (.) I), signed so that it is > 0 for a stable J [1/s].

    The determinant of the bialternate product is the product of all lambda_i + lambda_j, of
    sign (-1)^(n(n-1)/2) for a stable J; the magnitude returned is the smallest |lambda_i +
    lambda_j|, i.e. twice the distance of the nearest complex pair from the imaginary axis near
    a Hopf point. It also vanishes at a neutral saddle (two real eigenvalues summing to zero),
    which is no bifurcation: check the eigenvalues at a root.

    Args:
        jacobian: J, n x n (n >= 2).
        eigenvalues: its eigenvalues [1/s], if already known.
    """
    values = np.linalg.eigvals(jacobian) if eigenvalues is None else np.asarray(eigenvalues)
    n = jacobian.shape[0]
    sign, _ = np.linalg.slogdet(bialternate(jacobian))
    i, j = np.tril_indices(n, -1)
    return float((-1.0) ** (n * (n - 1) // 2) * sign * np.abs(values[i] + values[j]).min())
