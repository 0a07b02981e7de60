"""Kinematical equations of the rotor spacecraft (Levinson 1977, Eqs. 27-43).

The attitude of body B in the Newtonian frame N is carried by the Euler
parameters ``eps = (e1, e2, e3, e4)`` (``e4`` is the scalar part), its position
by the N-coordinates ``x`` of B*.  The dynamical equations (Eq. 26) give the
generalized speeds ``u``; the functions below turn them into the rates of
``eps`` and ``x`` and compute the plotted angle ``theta`` between n1 and b1.

Every function accepts a leading batch axis: ``eps`` of shape ``(..., 4)``,
``C`` of shape ``(..., 3, 3)``, ``u123``/``u567`` of shape ``(..., 3)``.
"""

import numpy as np


def euler_param_rates(u123, eps):
    """Return the Euler-parameter rates (Eqs. 27-30).

    Parameters
    ----------
    u123 : array_like, shape (..., 3)
        ``u1, u2, u3``: b-frame measure numbers of the angular velocity of B.
    eps : array_like, shape (..., 4)
        Euler parameters ``e1, e2, e3, e4`` (``e4`` the scalar part).

    Returns
    -------
    ndarray, shape (..., 4)
        ``d eps / dt``.  ``eps . deps = 0``, so the norm of ``eps`` is
        preserved to first order.
    """
    u1, u2, u3 = np.moveaxis(np.asarray(u123, dtype=float), -1, 0)
    e1, e2, e3, e4 = np.moveaxis(np.asarray(eps, dtype=float), -1, 0)
    return 0.5 * np.stack(
        [
            u1 * e4 - u2 * e3 + u3 * e2,
            u1 * e3 + u2 * e4 - u3 * e1,
            -u1 * e2 + u2 * e1 + u3 * e4,
            -u1 * e1 - u2 * e2 - u3 * e3,
        ],
        axis=-1,
    )


def direction_cosines(eps):
    """Return the direction-cosine matrix ``C[i, j] = n_i . b_j`` (Eqs. 34-42).

    Parameters
    ----------
    eps : array_like, shape (..., 4)
        Euler parameters ``e1, e2, e3, e4`` (``e4`` the scalar part); they are
        used as given, not normalized.

    Returns
    -------
    ndarray, shape (..., 3, 3)
        ``C @ v_b`` gives the N-components of a vector whose b-components are
        ``v_b``.
    """
    e1, e2, e3, e4 = np.moveaxis(np.asarray(eps, dtype=float), -1, 0)
    rows = [
        [1 - 2 * e2**2 - 2 * e3**2, 2 * (e1 * e2 - e3 * e4), 2 * (e3 * e1 + e2 * e4)],
        [2 * (e1 * e2 + e3 * e4), 1 - 2 * e3**2 - 2 * e1**2, 2 * (e2 * e3 - e1 * e4)],
        [2 * (e3 * e1 - e2 * e4), 2 * (e2 * e3 + e1 * e4), 1 - 2 * e1**2 - 2 * e2**2],
    ]
    return np.stack([np.stack(row, axis=-1) for row in rows], axis=-2)


def position_rates(u567, C):
    """Return the N-frame velocity of B* (Eqs. 31-33).

    Parameters
    ----------
    u567 : array_like, shape (..., 3)
        ``u5, u6, u7``: b-frame measure numbers of the velocity of B*.
    C : array_like, shape (..., 3, 3)
        Direction cosines ``C[i, j] = n_i . b_j``.

    Returns
    -------
    ndarray, shape (..., 3)
        ``xdot_i = sum_j C[i, j] u_{j+4}``.
    """
    return np.einsum("...ij,...j->...i", np.asarray(C, dtype=float), np.asarray(u567, dtype=float))


def theta(C):
    """Return the angle between n1 and b1, ``arccos(C11)`` (Eq. 43).

    Parameters
    ----------
    C : array_like, shape (..., 3, 3)
        Direction cosines ``C[i, j] = n_i . b_j``.

    Returns
    -------
    float or ndarray, shape (...)
        Angle in radians, in ``[0, pi]``.  ``C11`` is clipped into
        ``[-1, 1]`` first, so rounding never produces NaN.
    """
    angle = np.arccos(np.clip(np.asarray(C, dtype=float)[..., 0, 0], -1.0, 1.0))
    return float(angle) if np.ndim(angle) == 0 else angle
