"""The integrators: SciPy's, and three fixed-step ``OdeSolver`` subclasses.

Every method is a :class:`scipy.integrate.OdeSolver` run step by step by the
one driver (:mod:`formac.numeric.driver`); :data:`METHODS` lists them:

``RK45``, ``DOP853``, ``RK23``, ``Radau``, ``BDF``, ``LSODA``
    SciPy's adaptive methods (``rtol``, ``atol``).
``RK4`` (:class:`RK4`)
    The classical fourth-order Runge-Kutta method with a fixed ``step``, the
    kind of integrator the paper's FORTRAN decks were run with.
``LieRK4`` (:class:`LieRK4`)
    The commutator-free Lie-group RK4 of Celledoni, Marthinsen & Owren
    (2003) on ``R^(n-4k) x (S^3)^k``: each quaternion block is moved only by
    quaternion products with exact exponentials, so ``|eps| = 1`` holds to
    rounding at every step without projection, while every other state is
    advanced by the stages of the classical RK4 (on a vector space the
    method *is* RK4).  With ``F_i = h f(Y_i)`` the frozen vector fields,

        Y1 = y0,                     Y2 = exp(F1 / 2) . y0,
        Y3 = exp(F2 / 2) . y0,       Y4 = exp(F3 - F1 / 2) . Y2,
        y1 = exp((-F1 + 2 F2 + 2 F3 + 3 F4) / 12) . exp((3 F1 + 2 F2 + 2 F3 - F4) / 12) . y0.

    The frozen field of a block is its angular velocity, recovered from the
    right-hand side itself: ``(w, 0) = 2 conj(eps) (x) eps' / |eps|^2``.
``Midpoint`` (:class:`Midpoint`)
    The implicit midpoint rule ``y1 = y0 + h f(t + h/2, (y0 + y1)/2)``,
    second order, solved by a simplified Newton iteration with a
    finite-difference Jacobian (kept while it converges).  It preserves every
    quadratic invariant of the equations (a rigid body's energy and ``|H|^2``,
    a quaternion's norm) to the tolerance of the iteration.

The fixed-step methods take ``step`` (the last step is shortened to end
exactly at ``t_bound``), ``quaternions`` (the state's blocks) and
``project``: they normalise the blocks themselves before the derivative at
the step's end is computed, so a projection costs no extra right-hand side.
Their dense output is the cubic Hermite interpolant of the step.  A failure
inside a step is raised as a :class:`formac.numeric.status.Stop` (status
``-4`` for ``check_stability``), which the driver turns into a status.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy import linalg
from scipy.integrate import BDF, DOP853, LSODA, RK23, RK45, DenseOutput, OdeSolver, Radau

from formac.numeric import stability, validate
from formac.numeric.quaternion import Blocks, quat_exp, quat_mul, rate_omega
from formac.numeric.status import NonFinite, Stop, Unstable

__all__ = ["METHODS", "RK4", "FixedStep", "Hermite", "LieRK4", "Method", "Midpoint",
           "method_and_step"]


class Hermite(DenseOutput):
    """The cubic Hermite interpolant of one step, from its end values and slopes."""

    def __init__(self, t_old, t, y_old, y, f_old, f) -> None:
        super().__init__(t_old, t)
        self.y_old, self.y_new, self.f_old, self.f_new = y_old, y, f_old, f

    def _call_impl(self, t):
        h = self.t - self.t_old
        s = (np.asarray(t, dtype=float) - self.t_old) / h
        h00 = (1 + 2 * s) * (1 - s) ** 2
        h10 = s * (1 - s) ** 2
        h01 = s**2 * (3 - 2 * s)
        h11 = s**2 * (s - 1)
        return (np.multiply.outer(self.y_old, h00) + np.multiply.outer(h * self.f_old, h10)
                + np.multiply.outer(self.y_new, h01) + np.multiply.outer(h * self.f_new, h11))


class FixedStep(OdeSolver):
    """A fixed-step method: steps of ``step`` from ``t0``, the last one shortened
    to end exactly at ``t_bound``.  Subclasses implement :meth:`advance`."""

    #: the RK4 stability polynomial applies (the simulation's stability guard)
    rk4_stability = False

    def __init__(self, fun, t0, y0, t_bound, step=None, *, quaternions=(), project=False,
                 check_stability=False, vectorized=False, **extraneous) -> None:
        if extraneous:
            raise ValueError(f"`{next(iter(extraneous))}` is not an option of "
                             f"{type(self).__name__}")
        step = validate.number("step", step, positive=True)
        if check_stability and not self.rk4_stability:
            raise ValueError(f"`check_stability` is not used by {type(self).__name__}")
        super().__init__(fun, t0, y0, t_bound, vectorized)
        if not t_bound > t0:
            raise ValueError("`t_bound` must be after `t0`")
        self.h = float(step)
        self.steps = max(1, math.ceil((t_bound - t0) / self.h - 1e-9))
        self.k = 0
        self.t0 = t0
        self.blocks = Blocks(quaternions, self.n)
        self.project = bool(project) and bool(self.blocks)
        if self.project:
            self.y = self.blocks.normalize(self.y)
        self.check_stability = check_stability
        self.f = self.fun(self.t, self.y)
        self.y_old = self.f_old = None

    def _step_impl(self):
        t, y = self.t, self.y
        t_new = self.t_bound if self.k + 1 >= self.steps else self.t0 + (self.k + 1) * self.h
        with np.errstate(over="ignore", invalid="ignore"):  # a blow-up is a status
            y_new = self.advance(t, y, t_new - t)
        if not np.all(np.isfinite(y_new)):
            raise NonFinite(t_new)
        if self.project:
            y_new = self.blocks.normalize(y_new, copy=False)
        self.y_old, self.f_old = y, self.f
        self.f = self.end_derivative(t_new, y_new)
        self.t, self.y = t_new, y_new
        self.k += 1
        return True, None

    def end_derivative(self, t, y):
        """``f(t, y)`` at the step's end (the next step's first stage)."""
        f = self.fun(t, y)
        if not np.all(np.isfinite(f)):
            raise NonFinite(t)
        return f

    def advance(self, t, y, h):  # pragma: no cover - abstract
        raise NotImplementedError

    def _dense_output_impl(self):
        return Hermite(self.t_old, self.t, self.y_old, self.y, self.f_old, self.f)

    def _stages_checked(self, h, t, k1, k2, k3):
        if self.check_stability and stability.beyond_boundary(h, k1, k2, k3):
            raise Unstable(stability.unstable_message(h, t), t)


class RK4(FixedStep):
    """The classical fourth-order Runge-Kutta method with a fixed step."""

    rk4_stability = True

    def advance(self, t, y, h):
        f = self.fun
        k1 = self.f
        k2 = f(t + h / 2, y + h / 2 * k1)
        k3 = f(t + h / 2, y + h / 2 * k2)
        self._stages_checked(h, t, k1, k2, k3)
        k4 = f(t + h, y + h * k3)
        return y + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)


class LieRK4(FixedStep):
    """The commutator-free Lie-group RK4: quaternion blocks by exact rotations."""

    rk4_stability = True

    def __init__(self, fun, t0, y0, t_bound, step=None, *, quaternions=(), **options) -> None:
        if not quaternions:
            raise ValueError("`quaternions`: method 'LieRK4' moves quaternion blocks and the "
                             "state has none (use 'RK4')")
        options.pop("project", None)  # the blocks stay on the sphere by construction
        y0 = Blocks(quaternions, np.size(y0)).normalize(y0)
        super().__init__(fun, t0, y0, t_bound, step, quaternions=quaternions, **options)

    def _rotate(self, base, frozen):
        """``exp(c w) . e`` of every block: ``frozen = [(c, w per block)]``."""
        out = []
        for i in range(len(self.blocks)):
            e = base[i]
            for c, ws in frozen:
                e = quat_mul(e, quat_exp(*(c * wk for wk in ws[i])))
            out.append(e)
        return out

    def _omegas(self, es, k):
        return [rate_omega(e, [k[j] for j in b]) for e, b in zip(es, self.blocks, strict=True)]

    def _place(self, y, es):
        for e, b in zip(es, self.blocks, strict=True):
            y[list(b)] = e
        return y

    def advance(self, t, y, h):
        f = self.fun
        k1 = self.f
        e1 = [y[list(b)].tolist() for b in self.blocks]
        w1 = self._omegas(e1, k1)
        e2 = self._rotate(e1, [(0.25 * h, w1)])
        k2 = f(t + 0.5 * h, self._place(y + (0.5 * h) * k1, e2))
        w2 = self._omegas(e2, k2)
        e3 = self._rotate(e1, [(0.25 * h, w2)])
        k3 = f(t + 0.5 * h, self._place(y + (0.5 * h) * k2, e3))
        self._stages_checked(h, t, k1, k2, k3)
        w3 = self._omegas(e3, k3)
        w31 = [[c - 0.5 * a for a, c in zip(a1, c1, strict=True)] for a1, c1 in
               zip(w1, w3, strict=True)]
        e4 = self._rotate(e2, [(0.5 * h, w31)])
        k4 = f(t + h, self._place(y + h * k3, e4))
        w4 = self._omegas(e4, k4)
        wa, wb = [], []
        for a1, b1, c1, d1 in zip(w1, w2, w3, w4, strict=True):
            wa.append([(3 * a + 2 * b + 2 * c - d) / 12 for a, b, c, d in
                       zip(a1, b1, c1, d1, strict=True)])
            wb.append([(-a + 2 * b + 2 * c + 3 * d) / 12 for a, b, c, d in
                       zip(a1, b1, c1, d1, strict=True)])
        y_new = y + (h / 6.0) * (k1 + 2.0 * (k2 + k3) + k4)
        return self._place(y_new, self._rotate(e1, [(0.5 * h, wa), (0.5 * h, wb)]))


class Midpoint(FixedStep):
    """The implicit midpoint rule, simplified Newton with a finite-difference
    Jacobian.  ``newton_tol``: relative size of the last correction at which
    the iteration stops; ``max_newton``: iterations allowed per attempt."""

    def __init__(self, fun, t0, y0, t_bound, step=None, *, newton_tol=1e-15, max_newton=30,
                 **options) -> None:
        super().__init__(fun, t0, y0, t_bound, step, **options)
        self.newton_tol = float(newton_tol)
        self.max_newton = int(max_newton)
        self._lu = None  # (h, LU of I - h/2 J)

    def _factor(self, t, z, h):
        J = _forward_jacobian(self.fun, t, z)
        self._lu = (h, linalg.lu_factor(np.eye(self.n) - 0.5 * h * J, check_finite=False))

    def _newton(self, tm, y, z, h):
        """The midpoint ``z = y + h/2 f(tm, z)``, or None if the iteration fails."""
        prev = math.inf
        for _ in range(self.max_newton):
            g = z - y - 0.5 * h * self.fun(tm, z)
            dz = linalg.lu_solve(self._lu[1], g, check_finite=False)
            z = z - dz
            if not np.all(np.isfinite(z)):
                return None
            size = float(np.abs(dz).max())
            scale = float(np.abs(z).max()) or 1.0
            if size <= self.newton_tol * scale:
                return z
            if size >= 0.5 * prev:  # no longer contracting
                return z if size <= 1e-12 * scale else None  # (at the rounding floor: done)
            prev = size
        return None

    def advance(self, t, y, h):
        tm = t + 0.5 * h
        if self.y_old is None:  # explicit Euler to the midpoint
            z0 = y + 0.5 * h * self.f
        else:  # the last step extrapolated to this step's midpoint
            z0 = y + (0.5 * h / (t - self.t_old)) * (y - self.y_old)
        for fresh in (False, True):  # the kept Jacobian first, then a new one
            if fresh or self._lu is None or self._lu[0] != h:
                self._factor(tm, z0, h)
            z = self._newton(tm, y, z0, h)
            if z is not None:
                return 2.0 * z - y
        raise Stop(f"Newton's iteration of the implicit midpoint rule did not converge at "
                   f"t = {t + h:.6g}.", t + h)

    def end_derivative(self, t, y):
        return None  # computed only when the dense output asks for it

    def _dense_output_impl(self):
        if self.f is None:
            self.f = self.fun(self.t, self.y)
        if self.f_old is None:
            self.f_old = self.fun(self.t_old, self.y_old)
        return super()._dense_output_impl()


def _forward_jacobian(fun, t, y, rel_step: float = 1.5e-8) -> np.ndarray:
    """Forward-difference Jacobian at ``(t, y)`` (n + 1 calls)."""
    f0 = np.asarray(fun(t, y))
    J = np.empty((y.size, y.size))
    for j in range(y.size):
        d = rel_step * max(1.0, abs(y[j]))
        yp = y.copy()
        yp[j] += d
        J[:, j] = (np.asarray(fun(t, yp)) - f0) / d
    return J


@dataclass(frozen=True)
class Method:
    """One integrator: its solver class and how the driver runs it."""

    name: str
    solver: type
    fixed_step: bool = False
    quaternions: bool = False  # needs quaternion blocks
    projected: bool = True  # the driver projects the blocks between steps
    rk4_stability: bool = False  # the RK4 stability guard applies
    summary: str = ""


#: Every integrator, by name.
METHODS = {m.name: m for m in (
    Method("RK45", RK45, summary="explicit Runge-Kutta 5(4), Dormand-Prince (SciPy)"),
    Method("DOP853", DOP853, summary="explicit Runge-Kutta 8(5,3), Dormand-Prince (SciPy)"),
    Method("RK23", RK23, summary="explicit Runge-Kutta 3(2), Bogacki-Shampine (SciPy)"),
    Method("Radau", Radau, summary="implicit Runge-Kutta, Radau IIA order 5 (SciPy)"),
    Method("BDF", BDF, summary="backward differentiation formulas (SciPy)"),
    Method("LSODA", LSODA, projected=False,
           summary="Adams/BDF with stiffness switching (SciPy); outputs normalised afterwards"),
    Method("RK4", RK4, fixed_step=True, rk4_stability=True,
           summary="classical Runge-Kutta 4, fixed step"),
    Method("LieRK4", LieRK4, fixed_step=True, quaternions=True, rk4_stability=True,
           summary="commutator-free Lie-group RK4, fixed step, quaternions on the sphere"),
    Method("Midpoint", Midpoint, fixed_step=True,
           summary="implicit midpoint, fixed step: conserves quadratic invariants"),
)}


def method_and_step(method, step):
    """``(Method, step)`` of a method's name and its step: required by the
    fixed-step methods, refused by the others (ValueErrors naming them)."""
    m = METHODS.get(method) if isinstance(method, str) else None
    if m is None:
        raise ValueError(f"`method` must be one of {', '.join(METHODS)}; got {method!r}")
    if m.fixed_step:
        if step is None:
            raise ValueError(f"`step` is required by method {method!r}")
        return m, validate.number("step", step, positive=True)
    if step is not None:
        raise ValueError(f"`step` is only used by the fixed-step methods "
                         f"({', '.join(k for k, v in METHODS.items() if v.fixed_step)})")
    return m, None
