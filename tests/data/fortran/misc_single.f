      Z = -2./7.+SQRT(2.)-QD1T*UD1T(3)/(A*B**2)+A**(2./3.)+1./3.*A
     C+1.5E-7*B+3000000000.*C+COS(QT)**2+ALOG(A)/EXP(B)+SIN(2.)+SQRT(A
     C+B)
