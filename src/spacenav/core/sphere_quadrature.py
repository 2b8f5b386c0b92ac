"""Quadrature rules on the unit sphere, for flux integrals over the hard-body sphere.

The default is Lebedev's rule (Lebedev & Laikov, "A quadrature formula for the
sphere of the 131st algebraic order of accuracy", Doklady Mathematics 59(3),
1999), as tabulated by ``scipy.integrate.lebedev_rule`` (SciPy >= 1.15, a
translation of R. Parrish's ``getLebedevSphere``, the table NASA CARA's
``Pc3D_Hall`` uses). With an older SciPy a Gauss-Legendre (in cos colatitude) x
trapezoid (in longitude) product rule of the same algebraic order is used
instead; it needs about 1.5 times as many nodes. No table is read from disk.
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np

#: Orders (algebraic degree of exactness) for which Lebedev rules exist.
LEBEDEV_ORDERS = (3, 5, 7, 9, 11, 13, 15, 17, 19, 21, 23, 25, 27, 29, 31, 35, 41, 47, 53, 59, 65, 71, 77,
                  83, 89, 95, 101, 107, 113, 119, 125, 131)


@lru_cache(maxsize=8)
def sphere_rule(order: int = 131) -> tuple[np.ndarray, np.ndarray]:
    """Nodes and weights integrating polynomials of degree <= ``order`` over the unit sphere exactly.

    Parameters
    ----------
    order : int
        Algebraic order; one of :data:`LEBEDEV_ORDERS` (131 gives Lebedev's
        5810-node rule, CARA's default).

    Returns
    -------
    nodes : (N, 3) array of unit vectors (read-only).
    weights : (N,) array summing to 4 pi (read-only), so that
        ``sum(w * f(nodes))`` approximates the surface integral of f over the unit sphere.
    """
    if order not in LEBEDEV_ORDERS:
        raise ValueError(f"no Lebedev rule of order {order}; choose one of {LEBEDEV_ORDERS}")
    try:
        from scipy.integrate import lebedev_rule
    except ImportError:  # SciPy < 1.15
        return gauss_product_rule(order)
    x, w = lebedev_rule(order)
    nodes, weights = np.ascontiguousarray(np.asarray(x, float).T), np.asarray(w, float)
    nodes.setflags(write=False)
    weights.setflags(write=False)
    return nodes, weights


@lru_cache(maxsize=8)
def gauss_product_rule(order: int) -> tuple[np.ndarray, np.ndarray]:
    """Product rule exact to degree ``order`` (any order >= 1): Gauss-Legendre in z = cos(colatitude)
    (order // 2 + 1 points) times the trapezoid rule in longitude (order + 1 points).

    Returns read-only (N, 3) unit vectors and (N,) weights summing to 4 pi.
    """
    n_z = order // 2 + 1  # Gauss-Legendre with n points is exact to degree 2n - 1
    n_phi = order + 1  # the trapezoid rule in longitude is exact for harmonics below n_phi
    z, wz = np.polynomial.legendre.leggauss(n_z)
    phi = 2.0 * np.pi * np.arange(n_phi) / n_phi
    s = np.sqrt(1.0 - z * z)
    nodes = np.stack([np.outer(s, np.cos(phi)), np.outer(s, np.sin(phi)), np.outer(z, np.ones(n_phi))], axis=-1)
    weights = np.outer(wz, np.full(n_phi, 2.0 * np.pi / n_phi))
    nodes, weights = np.ascontiguousarray(nodes.reshape(-1, 3)), np.ascontiguousarray(weights.reshape(-1))
    nodes.setflags(write=False)
    weights.setflags(write=False)
    return nodes, weights
