# Copyright 2026 moor_ros maintainers
# Licensed under the Apache License, Version 2.0
"""Eigenvalues of the linearised system, margin and region (MODEL §6)."""

from dataclasses import dataclass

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
        critical_vector: eigenvector of the eigenvalue with the largest real part.
    """

    region: str
    margin: float
    eigenvalues: np.ndarray
    static_loss: bool
    dynamic_loss: bool
    critical_vector: np.ndarray

    @property
    def critical(self) -> complex:
        """The eigenvalue with the largest real part [1/s]."""
        return complex(self.eigenvalues[0])


def is_real(value: complex, scale: float = 1.0) -> bool:
    """True for an eigenvalue LAPACK returned as real (no conjugate partner)."""
    return abs(value.imag) <= 1e-12 * max(scale, abs(value))


def analyse(jacobian: np.ndarray) -> Stability:
    """Classify the equilibrium whose Jacobian is given."""
    values, vectors = np.linalg.eig(jacobian)
    order = np.lexsort((-np.abs(values.imag), -values.real))
    values, vectors = values[order], vectors[:, order]
    unstable = values.real > 0.0
    real = np.array([is_real(v) for v in values])
    static = bool(np.any(unstable & real))
    dynamic = bool(np.any(unstable & ~real))
    if not (static or dynamic):
        region = 'I'
    else:
        region = 'II' if real[0] else 'III'
    return Stability(region=region, margin=float(-values[0].real), eigenvalues=values,
                     static_loss=static, dynamic_loss=dynamic,
                     critical_vector=vectors[:, 0])
