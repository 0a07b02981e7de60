"""Appendix A's derivation done step by step through the Python API, checked
entry by entry against the punched output of Appendix B.

This pins the kernel's semantics (automatic simplification, DERIV with
DIFF/CHAIN, sequential REPLACE, EXPAND, COEFF, the CQ**2 divisibility rule)
independently of the script interpreter: every X(J,K) and Y(2) must be the
*same canonical term* as the one parsed from appendix_b.f.
"""

import re

import pytest

from formac import ONE, ZERO, ChainRules, coeff, deriv, expand, fn, impl, parse, replace, sym
from tests.conftest import appendix_b_statements

T = sym("T")


def U(j):
    return sym("U", (j,))


def UD(j):
    return sym("UD", (j,))


def Ut(j):
    return impl(U(j), [T])  # U(J).(T)


def vec(name):
    return {j: sym(name, (j,)) for j in (1, 2, 3)}


def derive():
    Qt = impl(sym("Q"), [T])
    SQ, CQ = sym("SQ"), sym("CQ")
    rules = ChainRules()
    for j in range(1, 8):
        rules.declare(U(j), UD(j))  # DIFF(U(J)) = CHAIN(UD(J))
    rules.declare(sym("Q"), Ut(4))  # DIFF(Q) = CHAIN(U(4).(T))

    def d(e, x):
        return deriv(e, x, rules=rules)

    def squish(s):
        s = replace(s, fn("SIN", Qt), SQ, fn("COS", Qt), CQ)
        for j in range(1, 8):
            s = replace(s, Ut(j), U(j))
        return s

    P1, P2 = {1: 2, 2: 3, 3: 1}, {1: 3, 2: 1, 3: 2}
    B, R, RHO, BETA, F, TT = (vec(n) for n in ("B", "R", "RHO", "BETA", "F", "T"))
    MB, MR = sym("MB"), sym("MR")
    OB = {j: Ut(j) for j in (1, 2, 3)}  # Eq. 3
    OR = dict(OB)
    OR[1] = OR[1] + Ut(4)  # Eq. 4
    ALR = {j: d(OR[j], T) + OB[P1[j]] * OR[P2[j]] - OB[P2[j]] * OR[P1[j]] for j in (1, 2, 3)}
    c, s = fn("COS", Qt), fn("SIN", Qt)
    CR = {(1, 1): ONE, (1, 2): ZERO, (1, 3): ZERO, (2, 1): ZERO, (2, 2): c, (2, 3): -s,
          (3, 1): ZERO, (3, 2): s, (3, 3): c}
    P = {j: B[j] - (R[1] * CR[j, 1] + R[2] * CR[j, 2] + R[3] * CR[j, 3]) for j in (1, 2, 3)}
    VB, VR, AB, AR = {}, {}, {}, {}
    for j in (1, 2, 3):  # Eqs. 11-12
        VB[j] = Ut(j + 4)
        VR[j] = VB[j] + d(P[j], T) + OB[P1[j]] * P[P2[j]] - OB[P2[j]] * P[P1[j]]
    for j in (1, 2, 3):  # Eqs. 13-14
        AB[j] = d(VB[j], T) + OB[P1[j]] * VB[P2[j]] - OB[P2[j]] * VB[P1[j]]
        AR[j] = d(VR[j], T) + OB[P1[j]] * VR[P2[j]] - OB[P2[j]] * VR[P1[j]]
    for j in (1, 2, 3):
        VB[j], VR[j], AB[j], AR[j] = squish(VB[j]), squish(VR[j]), squish(AB[j]), squish(AR[j])
    IR = {}
    for j in (1, 2, 3):  # Eq. 16
        for k in (1, 2, 3):
            IR[j, k] = ZERO
            for m in (1, 2, 3):
                IR[j, k] = IR[j, k] + RHO[m] * CR[j, m] * CR[k, m]
    TB, TR = {}, {}
    for j in (1, 2, 3):  # Eqs. 19-20
        TB[j] = U(P1[j]) * U(P2[j]) * (BETA[P1[j]] - BETA[P2[j]]) - UD(j) * BETA[j]
        TR[j] = ZERO
        for k in (1, 2, 3):
            TR[j] = (TR[j] + (IR[P1[j], k] * OR[k]) * OR[P2[j]]
                     - (IR[P2[j], k] * OR[k]) * OR[P1[j]] - IR[j, k] * ALR[k])
    for j in (1, 2, 3):
        OB[j], OR[j], TB[j], TR[j] = squish(OB[j]), squish(OR[j]), squish(TB[j]), squish(TR[j])
    X, Y = {}, {}
    for j in range(1, 8):  # Eqs. 23-25
        E = ZERO
        for k in (1, 2, 3):
            E = (E + (F[k] - MB * AB[k]) * d(VB[k], U(j)) - MR * AR[k] * d(VR[k], U(j))
                 + (TT[k] + TB[k]) * d(OB[k], U(j)) + TR[k] * d(OR[k], U(j)))
        XE = expand(E)
        for k in range(1, 8):  # Eq. 26
            x = coeff(XE, UD(k))
            x = expand(replace(x, CQ * CQ, 1 - SQ * SQ))
            X[j, k] = replace(x, MR, 0) + MR * coeff(x, MR)
        y = -E
        for k in range(1, 8):
            y = replace(y, UD(k), 0)
        Y[j] = y
    return X, Y


@pytest.fixture(scope="module")
def derived():
    return derive()


def test_every_punched_entry_is_the_same_canonical_term(derived):
    X, Y = derived
    statements = appendix_b_statements()
    assert len(statements) == 50  # 49 X entries and Y(2)
    for lhs, rhs in statements:
        m = re.fullmatch(r"([XY])\((\d)(?:,(\d))?\)", lhs)
        got = X[int(m[2]), int(m[3])] if m[1] == "X" else Y[int(m[2])]
        assert got is parse(rhs), f"{lhs}: {got}  !=  {rhs}"


def test_x_is_symmetric(derived):
    X, _ = derived
    for j in range(1, 8):
        for k in range(1, 8):
            assert X[j, k] is X[k, j]
