"""A small model shared by the tests: a mass on a spring, and a damper as an
effect file.  X*UDOT = Y from E = -K*Q - M*UD (- C*U with the damper)."""

SPRING_HEAD = """\
PARAMETER(M = 2; K = 8);
COORDINATE(Q = U);
SPEED(U);
LET(E = -K*Q - M*UD);
APPLY(FORCES);
LET(X(1,1) = COEFF(E, UD); Y(1) = -REPLACE(E, UD, 0));
DYNAMICS(X, Y, SPD);
"""

DAMPER = """\
FORCES: EFFECT;
    PARAMETER(C = 1/10);
    LET(E = E - C*U);
END FORCES;
"""
