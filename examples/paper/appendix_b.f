C     Legible transcription of Appendix B ("Listing of Punched Output") of
C     D. A. Levinson, "Equations of Motion for Multiple-Rigid-Body Systems
C     via Symbolic Manipulation", J. Spacecraft and Rockets, 1977, from a
C     scan of the paper: the 49 elements X(i,j) and
C     Y(2) (the only element of Y that the scanned text keeps), one
C     statement per line (72-column card continuations joined).
C     The scan's OCR damage was repaired; every repair beyond the
C     systematic glyph fixes below is recorded in a NOTE comment:
C       X(i+j) / X(i.j)  ->  X(i,j)          (index separator)
C       #  -> *,   ## -> **,  ^{+} -> *,  ^{-} -> -
C       C0/S0/SO/5Q -> CQ/SQ,  8( -> B(,  '=' inside an expression -> '-'
C       leading 'C' of a continuation card removed and the card joined
C     X is symmetric; each repair is backed by the legible transposed entry.
C     Y(2) is printed as FORMAC left it: Y(J) = -E(J) with every UD(K) set
C     to 0 and not expanded.
C
      X(1,1) = -BETA(1)-RHO(1)+MR*(CQ*B(3)*R(3)*2+CQ*R(2)*B(2)*2+SQ*B(3)*R(2)*2-SQ*R(3)*B(2)*2-B(3)**2-R(2)**2-R(3)**2-B(2)**2)
C     NOTE X(1,2): OCR line 1 ends in a hallucinated repetition loop
C       "-R(3)^{-}R(3)^{-}..."; card 1 really ends "-SQ*R(1)*R" and the
C       continuation "(3)+B(1)*B(2)-R(1)*B(2)" completes it; final ")" lost.
      X(1,2) = MR*(-CQ*B(1)*R(2)+CQ*R(1)*R(2)+SQ*B(1)*R(3)-SQ*R(1)*R(3)+B(1)*B(2)-R(1)*B(2))
C     NOTE X(1,3): repetition loop "...-SQ^{+}B(1)^{+}R(3)^{-}..." after
C       "+SQ*R(1)*R"; continuation "(2)+B(3)*B(1)=B(3)*R(1))" ('=' is '-').
      X(1,3) = MR*(-CQ*B(1)*R(3)+CQ*R(1)*R(3)-SQ*B(1)*R(2)+SQ*R(1)*R(2)+B(3)*B(1)-B(3)*R(1))
C     NOTE X(1,4): OCR "SQ*B(3)*R(2)*" / "SQ*R(3)*R(2)": the '*' ending card 1
C       is '-' and the second R(2) is B(2) (both as in the legible X(4,1)).
      X(1,4) = -RHO(1)+MR*(CQ*B(3)*R(3)+CQ*R(2)*B(2)+SQ*B(3)*R(2)-SQ*R(3)*B(2)-R(2)**2-R(3)**2)
      X(1,5) = 0
      X(1,6) = MR*(B(3)-CQ*R(3)-SQ*R(2))
      X(1,7) = MR*(-B(2)+CQ*R(2)-SQ*R(3))
C     NOTE X(2,1): OCR reads B(1) as R(1) in the 1st and 3rd terms
C       ("-CQ*R(1)*R(2)+CQ*R(1)*R(2)+SQ*R(1)*R(3)..." would cancel); card 1 ends
C       "-SQ*R(1)*R" (OCR repeats "(3)-"); final ")" lost.  Same as X(1,2).
      X(2,1) = MR*(-CQ*B(1)*R(2)+CQ*R(1)*R(2)+SQ*B(1)*R(3)-SQ*R(1)*R(3)+B(1)*B(2)-R(1)*B(2))
      X(2,2) = -BETA(2)-RHO(2)+MR*(-CQ*SQ*R(2)*R(3)*2+CQ*B(3)*R(3)*2+SQ*B(3)*R(2)*2+B(1)*R(1)*2-SQ**2*R(2)**2+SQ**2*R(3)**2-B(3)**2-B(1)**2-R(1)**2-R(3)**2)-RHO(3)*SQ**2+RHO(2)*SQ**2
C     NOTE X(2,3): card 2 is garbled ('+' printed for '*', "SQ + 2" for
C       SQ**2, then a repetition loop); it is read as
C       "+SQ*B(3)*R(3)-SQ*R(2)*B(2)+B(3)*B(2)+R(2)*R(3)-SQ**2*R(2)*R(" which is
C       exactly the legible card 2 of X(3,2).  Card 3 "3)#2)+RHO(3)#CQ#SQ=CQ#RHO(2)#5Q".
      X(2,3) = MR*(CQ*SQ*R(2)**2-CQ*SQ*R(3)**2-CQ*B(3)*R(2)-CQ*R(3)*B(2)+SQ*B(3)*R(3)-SQ*R(2)*B(2)+B(3)*B(2)+R(2)*R(3)-SQ**2*R(2)*R(3)*2)+RHO(3)*CQ*SQ-CQ*RHO(2)*SQ
C     NOTE X(2,4): card 1 ends "-SQ*R(1)*R" (OCR adds "(3)^{-}"); card 2 "(3))".
      X(2,4) = MR*(-CQ*B(1)*R(2)+CQ*R(1)*R(2)+SQ*B(1)*R(3)-SQ*R(1)*R(3))
      X(2,5) = MR*(-B(3)+CQ*R(3)+SQ*R(2))
      X(2,6) = 0
      X(2,7) = MR*(B(1)-R(1))
C     NOTE X(3,1): card 1 ends "+SQ*R(1)*R" (OCR adds "(3)"); card 2 "(2)+...";
C       final ")" lost.
      X(3,1) = MR*(-CQ*B(1)*R(3)+CQ*R(1)*R(3)-SQ*B(1)*R(2)+SQ*R(1)*R(2)+B(3)*B(1)-B(3)*R(1))
C     NOTE X(3,2): OCR card 1 "C0*S0*R(2)**2+CQ*S0*R(3)**2+CQ*B(3)*R(2)+CQ*R(3)*R(2)"
C       has three '-' read as '+' and B(2) read as R(2); taken from the legible
C       card 1 of X(2,3).  Cards 2-3 are legible.
      X(3,2) = MR*(CQ*SQ*R(2)**2-CQ*SQ*R(3)**2-CQ*B(3)*R(2)-CQ*R(3)*B(2)+SQ*B(3)*R(3)-SQ*R(2)*B(2)+B(3)*B(2)+R(2)*R(3)-SQ**2*R(2)*R(3)*2)+RHO(3)*CQ*SQ-CQ*RHO(2)*SQ
C     NOTE X(3,3): card 1 prints '+' for '*' inside products ("MR+(CQ+SQ+R(2)+R(3)+2
C       + CQ+R(2)+B(2)+2-"); "F(2)" is B(2).
      X(3,3) = -BETA(3)-RHO(3)+MR*(CQ*SQ*R(2)*R(3)*2+CQ*R(2)*B(2)*2-SQ*R(3)*B(2)*2+B(1)*R(1)*2+SQ**2*R(2)**2-SQ**2*R(3)**2-B(1)**2-R(1)**2-R(2)**2-B(2)**2)+RHO(3)*SQ**2-RHO(2)*SQ**2
C     NOTE X(3,4): card 1 ends "+SQ*R(1)*R" (OCR adds "(3)"); card 2 "(2))".
      X(3,4) = MR*(-CQ*B(1)*R(3)+CQ*R(1)*R(3)-SQ*B(1)*R(2)+SQ*R(1)*R(2))
      X(3,5) = MR*(B(2)-CQ*R(2)+SQ*R(3))
C     NOTE X(3,6): OCR "MR*(+8(1) + R(1))": leading '+' is '-' (as in X(6,3)).
      X(3,6) = MR*(-B(1)+R(1))
      X(3,7) = 0
C     NOTE X(4,1): "CSO#R(3)#H(2)" is "SQ*R(3)*B(2)".
      X(4,1) = -RHO(1)+MR*(CQ*B(3)*R(3)+CQ*R(2)*B(2)+SQ*B(3)*R(2)-SQ*R(3)*B(2)-R(2)**2-R(3)**2)
C     NOTE X(4,2): as X(2,1): B(1) read as R(1) in terms 1 and 3; card 1 ends
C       "-SQ*R(1)*R", card 2 "(3))" (final ")" lost).
      X(4,2) = MR*(-CQ*B(1)*R(2)+CQ*R(1)*R(2)+SQ*B(1)*R(3)-SQ*R(1)*R(3))
C     NOTE X(4,3): repetition loop after "+SQ*R(1)*R"; card 2 " ((2))" -> "(2))".
      X(4,3) = MR*(-CQ*B(1)*R(3)+CQ*R(1)*R(3)-SQ*B(1)*R(2)+SQ*R(1)*R(2))
      X(4,4) = -RHO(1)+MR*(-R(2)**2-R(3)**2)
      X(4,5) = 0
      X(4,6) = MR*(-CQ*R(3)-SQ*R(2))
      X(4,7) = MR*(CQ*R(2)-SQ*R(3))
      X(5,1) = 0
      X(5,2) = MR*(-B(3)+CQ*R(3)+SQ*R(2))
      X(5,3) = MR*(B(2)-CQ*R(2)+SQ*R(3))
      X(5,4) = 0
      X(5,5) = -MB-MR
      X(5,6) = 0
      X(5,7) = 0
      X(6,1) = MR*(B(3)-CQ*R(3)-SQ*R(2))
      X(6,2) = 0
      X(6,3) = MR*(-B(1)+R(1))
      X(6,4) = MR*(-CQ*R(3)-SQ*R(2))
      X(6,5) = 0
      X(6,6) = -MB-MR
      X(6,7) = 0
      X(7,1) = MR*(-B(2)+CQ*R(2)-SQ*R(3))
      X(7,2) = MR*(B(1)-R(1))
      X(7,3) = 0
      X(7,4) = MR*(CQ*R(2)-SQ*R(3))
      X(7,5) = 0
      X(7,6) = 0
      X(7,7) = -MB-MR
C     NOTE Y(2): the OCR ran all cards of Y(2) into one line, leaving the
C       continuation 'C' of column 6 inside the text ("C+ SQ", "SCQ" = S|C|Q,
C       "CCQ" = C|CQ, "CSQ" = C|SQ, " C U(2)", "U(3) C*(", "CQ C*RHO(2)",
C       "B(2) C-CQ"); these are removed.  Two ')' are missing in the OCR
C       and are restored: one closing the first MR*(...)*( ... ) group (the
C       acceleration measure number AR(1) at UD=0) before "+ MR*(-B(1)+R(1))",
C       one closing the second group (AR(3)) before "+ RHO(1)*U(3)".
C       The OCR prints the term (-RHO(3)*CQ*SQ+CQ*RHO(2)*SQ)*(U(1)*U(2)*U(1)*U(2)*(U(1)+U(4)))
C       twice; it is read ONCE, with the factor
C       "(U(1)*U(2)-U(2)*(U(1)+U(4)))" = OB(1)*OR(2)-OB(2)*OR(1) = ALR(3) at UD=0,
C       the analogue of the legible "(-U(1)*U(3)+U(3)*(U(1)+U(4)))" = ALR(2).
      Y(2) = -T(2)+MR*(B(3)-CQ*R(3)-SQ*R(2))*(U(2)*(U(7)-CQ*R(2)*U(4)+SQ*R(3)*U(4)+U(1)*(B(2)-CQ*R(2)+SQ*R(3))-U(2)*(B(1)-R(1)))+U(2)*(-CQ*R(2)*U(4)+SQ*R(3)*U(4))-U(3)*(U(6)+CQ*R(3)*U(4)+SQ*R(2)*U(4)-U(1)*(B(3)-CQ*R(3)-SQ*R(2))+U(3)*(B(1)-R(1)))-U(3)*(CQ*R(3)*U(4)+SQ*R(2)*U(4)))+MR*(-B(1)+R(1))*(CQ*R(3)*U(4)**2+SQ*R(2)*U(4)**2+U(1)*(U(6)+CQ*R(3)*U(4)+SQ*R(2)*U(4)-U(1)*(B(3)-CQ*R(3)-SQ*R(2))+U(3)*(B(1)-R(1)))+U(1)*(CQ*R(3)*U(4)+SQ*R(2)*U(4))-U(2)*(U(5)+U(2)*(B(3)-CQ*R(3)-SQ*R(2))-U(3)*(B(2)-CQ*R(2)+SQ*R(3))))+RHO(1)*U(3)*(U(1)+U(4))-U(1)*U(3)*(BETA(3)-BETA(1))-U(2)*(U(1)+U(4))*(-RHO(3)*CQ*SQ+CQ*RHO(2)*SQ)-U(3)*(U(1)+U(4))*(RHO(3)*CQ**2+RHO(2)*SQ**2)+(-RHO(3)*CQ*SQ+CQ*RHO(2)*SQ)*(U(1)*U(2)-U(2)*(U(1)+U(4)))+(-U(1)*U(3)+U(3)*(U(1)+U(4)))*(RHO(3)*SQ**2+CQ**2*RHO(2))
