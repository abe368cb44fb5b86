!----------------------------------------------------------------------
! The reduced 1-D coverage game (paper, Section 4, eq. 2d) as an AUTO-07p
! model, written independently of covgame's C++ code:
!   p' = k_p (c^p - p),  s' = k_s (c^s - s),  k_p = gamma k_s,
! on [a, b] with the Gaussian density phi(x; s) = N(s, sigma^2) and
! f(x) = (x - p)^2:
!   c^p = int x phi / int phi,
!   c^s = int x (x - p)^2 phi / int (x - p)^2 phi.
! With z = (x - s)/sigma, alpha = (a - s)/sigma, beta = (b - s)/sigma and
! I_k = int_alpha^beta z^k psi(z) dz (psi the standard normal density):
!   I0 = (erf(beta/sqrt2) - erf(alpha/sqrt2))/2,   I1 = psi(alpha) - psi(beta),
!   I_k = (k-1) I_{k-2} + alpha^{k-1} psi(alpha) - beta^{k-1} psi(beta),
! and with d = s - p:
!   c^p = s + sigma I1/I0,
!   mhat = d^2 I0 + 2 d sigma I1 + sigma^2 I2,
!   c^s = s + sigma (d^2 I1 + 2 d sigma I2 + sigma^2 I3) / mhat.
! Parameters: PAR(1) = gamma, PAR(2) = a, PAR(3) = b, PAR(4) = sigma,
! PAR(5) = k_s; PAR(11) = period (AUTO's convention).
!----------------------------------------------------------------------
SUBROUTINE FUNC(NDIM,U,ICP,PAR,IJAC,F,DFDU,DFDP)
  IMPLICIT NONE
  INTEGER, INTENT(IN) :: NDIM, ICP(*), IJAC
  DOUBLE PRECISION, INTENT(IN) :: U(NDIM), PAR(*)
  DOUBLE PRECISION, INTENT(OUT) :: F(NDIM)
  DOUBLE PRECISION, INTENT(INOUT) :: DFDU(NDIM,NDIM), DFDP(NDIM,*)
  DOUBLE PRECISION :: p, s, gamma, a, b, sigma, ks, al, be, pa, pb
  DOUBLE PRECISION :: i0, i1, i2, i3, d, mhat, cp, cs
  DOUBLE PRECISION, PARAMETER :: rt2 = 1.4142135623730951D0
  DOUBLE PRECISION, PARAMETER :: rt2pi = 2.5066282746310002D0
  p = U(1); s = U(2)
  gamma = PAR(1); a = PAR(2); b = PAR(3); sigma = PAR(4); ks = PAR(5)
  al = (a - s)/sigma; be = (b - s)/sigma
  pa = EXP(-0.5D0*al*al)/rt2pi; pb = EXP(-0.5D0*be*be)/rt2pi
  i0 = 0.5D0*(ERF(be/rt2) - ERF(al/rt2))
  i1 = pa - pb
  i2 = i0 + al*pa - be*pb
  i3 = 2.0D0*i1 + al*al*pa - be*be*pb
  d = s - p
  cp = s + sigma*i1/i0
  mhat = d*d*i0 + 2.0D0*d*sigma*i1 + sigma*sigma*i2
  cs = s + sigma*(d*d*i1 + 2.0D0*d*sigma*i2 + sigma*sigma*i3)/mhat
  F(1) = gamma*ks*(cp - p)
  F(2) = ks*(cs - s)
END SUBROUTINE FUNC

SUBROUTINE STPNT(NDIM,U,PAR,T)
  IMPLICIT NONE
  INTEGER, INTENT(IN) :: NDIM
  DOUBLE PRECISION, INTENT(INOUT) :: U(NDIM), PAR(*)
  DOUBLE PRECISION, INTENT(IN) :: T
  ! [a, b] = [-1, 1], sigma = 0.5 (epsilon = 2 > epsilon_c), k_s = 1;
  ! the midpoint p = s = (a + b)/2 is an equilibrium for every gamma.
  PAR(1) = 2.0D0
  PAR(2) = -1.0D0; PAR(3) = 1.0D0; PAR(4) = 0.5D0; PAR(5) = 1.0D0
  U(1) = 0.5D0*(PAR(2) + PAR(3)); U(2) = U(1)
END SUBROUTINE STPNT

SUBROUTINE BCND
END SUBROUTINE BCND
SUBROUTINE ICND
END SUBROUTINE ICND
SUBROUTINE FOPT
END SUBROUTINE FOPT
SUBROUTINE PVLS
END SUBROUTINE PVLS
