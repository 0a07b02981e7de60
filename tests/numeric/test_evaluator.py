"""A model.py compiled twice: math for one state, numpy for batches, and the fallback."""

import math

import numpy as np
import pytest

from formac.numeric.evaluator import MathNumpy, ModelCode, ModelCodeError
from formac.numeric.solve import fast_solver
from formac.numeric.status import NonFinite

SOURCE = '''\
import numpy as np


def rhs(t, y, p):
    q, u = y[0], y[1]
    a = p[0]
    X = np.array([[-1.0]])
    Y = np.array([a * np.sin(q) + np.arccos(u) + t])
    return X, Y, [u], [np.sqrt(q)]


def outputs(t, y, p):
    return (np.log(y[0]), 1.0 / y[1], np.sin.__module__)
'''


@pytest.fixture
def code():
    return ModelCode(SOURCE, "test_model.py")


def test_one_state_uses_math_and_batches_numpy(code):
    X, Y, R, I = code.rhs(0.5, [0.25, 0.5], [2.0])
    assert Y[0] == pytest.approx(2 * math.sin(0.25) + math.acos(0.5) + 0.5)
    assert X.tolist() == [[-1.0]] and R == [0.5] and I == [0.5]
    assert code.outputs(0.0, [1.0, 2.0], [0.0])[2] == "math"  # np.sin is math.sin here
    y = np.array([[0.25, 1.0], [0.5, 0.1]])
    out = code.batch_outputs(0.0, y, [0.0])
    np.testing.assert_allclose(out[0], np.log([0.25, 1.0]))
    assert out[2] == "numpy"


def test_where_math_raises_numpy_gives_nan_or_inf(code):
    # acos(2) and sqrt(-1) raise in math; numpy gives NaN
    _, Y, _, I = code.rhs(0.0, [-1.0, 2.0], [1.0])
    assert math.isnan(Y[0]) and math.isnan(I[0])
    lg, inv, _ = code.outputs(0.0, [0.0, 0.0], [1.0])  # log(0), 1/0
    assert lg == -math.inf and inv == math.inf


def test_the_function_raises_non_finite(code):
    f = code.function([1.0], fast_solver(1, True), integrals=[0])
    np.testing.assert_allclose(f(0.0, np.array([0.25, 0.5, 0.0])),
                               [0.5, -(math.sin(0.25) + math.acos(0.5)), 0.5])
    with pytest.raises(NonFinite, match=r"non-finite at t = 0\.5"):
        f(0.5, np.array([0.25, 2.0, 0.0]))
    assert f.finite_checked


def test_time_dependent_parameters(code):
    f = code.function([1.0], fast_solver(1, True), dynamic=[((0,), lambda t: [10 * t])])
    assert f(2.0, np.array([0.0, 0.5]))[1] == pytest.approx(-(math.acos(0.5) + 2.0))


def test_a_model_py_without_the_functions_is_refused():
    with pytest.raises(ModelCodeError, match="defines no function outputs"):
        ModelCode("def rhs(t, y, p):\n    return 0\n", "bad.py")


def test_math_numpy_falls_back_to_numpy():
    ns = MathNumpy()
    assert ns.sin is math.sin and ns.array is np.array and ns.arctan2 is math.atan2
