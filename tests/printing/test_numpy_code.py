"""The numpy printer's text: plain numpy, its names, its errors.  (The code
it writes is compiled and checked against EVAL in tests/numeric/test_routine.py.)"""

from __future__ import annotations

import pytest

from formac import NoRuleError, parse, sym
from formac.printing import numpy_code


def test_source_is_plain_numpy():
    src = numpy_code.function_source([("Z", parse("SIN(A)**2+SQRT(B)+A**(1/3)+Q(1).(T)/C(2)"))],
                                     name="f")
    assert "np.sin(A)**2" in src and "np.sqrt(B)" in src and "np.power(A, 1/3)" in src
    assert "QD1T/C_2" in src and "C_2 = C[1]" in src
    assert "# Operation count with CSE:" in src and "return (Z,)" in src
    compile(src, "<test>", "exec")


def test_unknown_function_is_an_error(unknown_function):
    with pytest.raises(NoRuleError, match="FOO"):
        numpy_code.function_source([("Z", unknown_function)])


def test_python_names():
    with pytest.raises(NoRuleError, match="reserved"):
        numpy_code.function_source([("Z", sym("lambda") + 1)])
    with pytest.raises(NoRuleError, match="both"):
        numpy_code.function_source([("Z", sym("B_1") + sym("B", (1,)))])
