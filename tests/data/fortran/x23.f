      X(2,3) = -CQ*RHO(2)*SQ+CQ*RHO(3)*SQ+MR*(B(2)*B(3)-B(2)*CQ*R(3)
     C-B(2)*R(2)*SQ-B(3)*CQ*R(2)+B(3)*R(3)*SQ+CQ*R(2)**2*SQ
     C-CQ*R(3)**2*SQ+R(2)*R(3)-2*R(2)*R(3)*SQ**2)
