"""Compiled kernel of the kinematics (numba, compiled lazily and cached on disk): the composition of two rigid
transforms with their time derivatives (:func:`compose_derivatives`), the product rule of
:meth:`rotornoise.motion.kinematics.Kinematics.then` in one pass over the times instead of one array operation per
pair of derivative orders. Plain IEEE arithmetic (no ``fastmath``), terms summed in the order of the rule.
"""

from __future__ import annotations

from numba import njit

__all__ = ["compose_derivatives"]


@njit(cache=True)
def compose_derivatives(R_outer, T_outer, R_inner, T_inner, binomial, R, T):
    """``outer o inner`` and its derivatives by Leibniz's rule, for every time:
    ``R^(k) = sum_j C(k, j) Ro^(j) Ri^(k-j)``, ``T^(k) = To^(k) + sum_j C(k, j) Ro^(j) Ti^(k-j)``.

    Parameters
    ----------
    R_outer, R_inner : ndarray, shape (n_d, n_t, 3, 3)
        Rotation matrices and their derivatives [1/s^k].
    T_outer, T_inner : ndarray, shape (n_d, n_t, 3)
        Translations and their derivatives [m/s^k].
    binomial : ndarray, shape (n_d, n_d)
        ``C(k, j)`` for ``j <= k``.
    R, T : ndarray, shapes of ``R_inner``, ``T_inner``
        Filled with the composition.
    """
    n_d, n_t = R_inner.shape[0], R_inner.shape[1]
    for k in range(n_d):
        for t in range(n_t):
            for a in range(3):
                for c in range(3):
                    acc = 0.0
                    for j in range(k + 1):
                        s = 0.0
                        for b in range(3):
                            s += R_outer[j, t, a, b] * R_inner[k - j, t, b, c]
                        acc += binomial[k, j] * s
                    R[k, t, a, c] = acc
                acc = T_outer[k, t, a]
                for j in range(k + 1):
                    s = 0.0
                    for b in range(3):
                        s += R_outer[j, t, a, b] * T_inner[k - j, t, b]
                    acc += binomial[k, j] * s
                T[k, t, a] = acc
