"""Recursive least squares as DSFI: discrete square-root filtering in information form.

Model ``y(k) = psi(k)^T theta + e(k)``; estimate (paper, section 3.3)

    theta(N) = argmin sum_k lambda^(N-k) (y(k) - psi(k)^T theta)^2

The information matrix is kept as its upper-triangular square root,
``P^-1 = S^T S``, with ``S theta = b``. One update stacks

    [ sqrt(lambda) S   sqrt(lambda) b ]
    [     psi^T              y        ]

and zeroes the last row with n Givens rotations (Peterka 1975; Isermann &
Muenchhof 2011), giving ``[S', b'; 0, w]`` and the loss ``V' = lambda V + w^2``.
Then ``S'^T S' = lambda S^T S + psi psi^T`` exactly, P stays positive
definite by construction, and cond(S) = sqrt(cond(P^-1)). The parameters
come from back substitution of ``S theta = b``, done only when asked for.

Start: S = 0; no estimate (zeros, as the paper's Fig. 7) until ``n_min``
data pairs have entered and S has full rank. Updates whose regressor carries
no information (``|psi|^2 <= min_info``) are skipped, so S does not decay
while the axis stands still (estimator wind-up). An update with
``forget=False`` adds its data pair without discounting the past
(``S'^T S' = S^T S + psi psi^T``, ``V' = V + w^2``): data that excite only
one direction of theta (the axis at rest) then refine that direction without
ageing out what earlier data taught about the others.

Regularised forgetting (prior information). With forgetting, a direction of
theta that the data stop exciting loses its information as lambda^N, and its
estimate follows the noise (wind-up: a constant-speed motion shows the valve
one opening only, and the cubic through it is undetermined). The standard
remedy keeps a minimum information P_0 = R_0^T R_0 about a prior theta_0
(``R_0 theta_0 = c_0``):

    P^-1(N) = lambda P^-1(N-1) + psi psi^T + (1 - lambda) P_0,   P^-1(0) = P_0
    P^-1(N) theta(N) = lambda (...)(N-1) + psi y + (1 - lambda) P_0 theta_0

(updates without forgetting: ``+ psi psi^T`` only). Started from the prior,
this is exactly the forgotten data plus the constant prior,

    P^-1(N) = S^T S + R_0^T R_0,   theta(N) = argmin |S theta - b|^2 + |R_0 theta - c_0|^2,

so :meth:`set_prior` stores (R_0, c_0) and :attr:`theta` rotates its rows into a
copy of [S, b] before the back substitution (the running S, b, loss stay those
of the data alone). Where the data excite theta they outweigh the prior; in the
directions they do not, the prior holds.

Pure Python floats in fixed-size lists: this runs every sample.
"""

from collections.abc import Iterable, Sequence
from math import sqrt


def _rotate_in(S: list[list[float]], b: list[float], r: list[float], ry: float, sl: float, n: int) -> float:
    """Zero the row [r, ry] under [sl S, sl b] with n Givens rotations (in place); returns w."""
    for i in range(n):
        Si = S[i]
        sii = Si[i] * sl
        ri = r[i]
        if ri == 0.0:
            # no rotation: only the forgetting scale of row i
            Si[i] = sii
            for j in range(i + 1, n):
                Si[j] *= sl
            b[i] *= sl
            continue
        rho = sqrt(sii * sii + ri * ri)
        c = sii / rho
        s = ri / rho
        Si[i] = rho
        for j in range(i + 1, n):
            sij = Si[j] * sl
            rj = r[j]
            Si[j] = c * sij + s * rj
            r[j] = c * rj - s * sij
        bi = b[i] * sl
        b[i] = c * bi + s * ry
        ry = c * ry - s * bi
    return ry


class DSFI:
    """Recursive weighted least squares in square-root information form.

    Parameters
    ----------
    n : number of parameters.
    lambda_ : forgetting factor, 0 < lambda_ <= 1.
    n_min : data pairs before the first estimate (default n).
    min_info : updates with ``psi . psi <= min_info`` are skipped.
    rank_tol : S counts as full rank when every diagonal element exceeds
        ``rank_tol`` times the largest one.
    """

    #: class default: states pickled before the prior existed
    prior: tuple[list[list[float]], list[float]] | None = None

    def __init__(
        self, n: int, lambda_: float = 1.0, n_min: int | None = None, min_info: float = 0.0, rank_tol: float = 1e-10
    ) -> None:
        if n < 1:
            raise ValueError("n must be >= 1")
        if not 0.0 < lambda_ <= 1.0:
            raise ValueError("lambda_ must be in (0, 1]")
        self.n = n
        self.lambda_ = float(lambda_)
        self._sl = sqrt(self.lambda_)
        self.n_min = n if n_min is None else int(n_min)
        self.min_info = float(min_info)
        self.rank_tol = float(rank_tol)
        self.reset()

    def reset(self) -> None:
        n = self.n
        self.S = [[0.0] * n for _ in range(n)]  # row i holds S[i][j], j >= i (below: zeros)
        self.b = [0.0] * n
        self.loss = 0.0
        self.count = 0  # data pairs used
        self._theta = [0.0] * n
        self._dirty = False
        self.prior = None  # (rows of R_0, c_0), see set_prior

    def set_prior(self, rows: Iterable[Iterable[float]] | None, targets: Iterable[float] | None) -> None:
        """Prior information: theta minimises ``|S theta - b|^2 + sum_i (rows_i . theta - targets_i)^2``.

        ``rows`` (each n floats) and ``targets`` are R_0 and c_0 of the module docstring (any
        number of rows; None clears the prior). Takes effect at the next :attr:`theta`."""
        # targets: given whenever rows is (mypy cannot tie the two)
        self.prior = None if rows is None else ([list(map(float, r)) for r in rows], [float(c) for c in targets])  # type: ignore[union-attr]
        self._dirty = True

    def update(self, psi: Sequence[float], y: float, forget: bool = True) -> bool:
        """One data pair. Returns False (and changes nothing) if psi carries no information.

        ``forget=False``: this pair enters with lambda = 1 (the past is not discounted)."""
        n = self.n
        info = 0.0
        for v in psi:
            info += v * v
        if not info > self.min_info:  # also catches NaN
            return False
        sl = self._sl if forget else 1.0
        S = self.S
        b = self.b
        ry = _rotate_in(S, b, list(psi), float(y), sl, n)
        self.loss = (self.lambda_ if forget else 1.0) * self.loss + ry * ry
        self.count += 1
        self._dirty = True
        return True

    def update6(
        self, r0: float, r1: float, r2: float, r3: float, r4: float, r5: float, ry: float, forget: bool = True
    ) -> bool:
        """:meth:`update` for n = 6 with the regressor as six floats and ``y`` a float.

        The same floating-point operations in the same order as :meth:`update` (so the
        same bits), unrolled: no regressor list, no loop, S's rows and b held in locals.
        The estimator calls this every sample; ``update`` stays the reference.
        A written-out hot path: pinned bit for bit against ``update`` by
        tests/test_core_dsfi.py::test_update6_is_bit_identical_to_update.
        """
        if self.n != 6:
            raise ValueError("update6 needs n == 6")
        info = r0 * r0 + r1 * r1 + r2 * r2 + r3 * r3 + r4 * r4 + r5 * r5
        if not info > self.min_info:  # also catches NaN
            return False
        sl = self._sl if forget else 1.0
        S0, S1, S2, S3, S4, S5 = self.S
        b = self.b
        b0, b1, b2, b3, b4, b5 = b
        # rows 0 to 5 repeat one Givens rotation each, deliberately (the loop of _rotate_in unrolled,
        # each row one column shorter): the written-out hot path of the docstring, pinned bit for bit
        # by tests/test_core_dsfi.py::test_update6_is_bit_identical_to_update
        # row 0
        sii = S0[0] * sl
        if r0 == 0.0:
            S0[0] = sii
            S0[1] *= sl
            S0[2] *= sl
            S0[3] *= sl
            S0[4] *= sl
            S0[5] *= sl
            b0 *= sl
        else:
            rho = sqrt(sii * sii + r0 * r0)
            c = sii / rho
            s = r0 / rho
            S0[0] = rho
            t = S0[1] * sl
            S0[1] = c * t + s * r1
            r1 = c * r1 - s * t
            t = S0[2] * sl
            S0[2] = c * t + s * r2
            r2 = c * r2 - s * t
            t = S0[3] * sl
            S0[3] = c * t + s * r3
            r3 = c * r3 - s * t
            t = S0[4] * sl
            S0[4] = c * t + s * r4
            r4 = c * r4 - s * t
            t = S0[5] * sl
            S0[5] = c * t + s * r5
            r5 = c * r5 - s * t
            t = b0 * sl
            b0 = c * t + s * ry
            ry = c * ry - s * t
        # row 1
        sii = S1[1] * sl
        if r1 == 0.0:
            S1[1] = sii
            S1[2] *= sl
            S1[3] *= sl
            S1[4] *= sl
            S1[5] *= sl
            b1 *= sl
        else:
            rho = sqrt(sii * sii + r1 * r1)
            c = sii / rho
            s = r1 / rho
            S1[1] = rho
            t = S1[2] * sl
            S1[2] = c * t + s * r2
            r2 = c * r2 - s * t
            t = S1[3] * sl
            S1[3] = c * t + s * r3
            r3 = c * r3 - s * t
            t = S1[4] * sl
            S1[4] = c * t + s * r4
            r4 = c * r4 - s * t
            t = S1[5] * sl
            S1[5] = c * t + s * r5
            r5 = c * r5 - s * t
            t = b1 * sl
            b1 = c * t + s * ry
            ry = c * ry - s * t
        # row 2
        sii = S2[2] * sl
        if r2 == 0.0:
            S2[2] = sii
            S2[3] *= sl
            S2[4] *= sl
            S2[5] *= sl
            b2 *= sl
        else:
            rho = sqrt(sii * sii + r2 * r2)
            c = sii / rho
            s = r2 / rho
            S2[2] = rho
            t = S2[3] * sl
            S2[3] = c * t + s * r3
            r3 = c * r3 - s * t
            t = S2[4] * sl
            S2[4] = c * t + s * r4
            r4 = c * r4 - s * t
            t = S2[5] * sl
            S2[5] = c * t + s * r5
            r5 = c * r5 - s * t
            t = b2 * sl
            b2 = c * t + s * ry
            ry = c * ry - s * t
        # row 3
        sii = S3[3] * sl
        if r3 == 0.0:
            S3[3] = sii
            S3[4] *= sl
            S3[5] *= sl
            b3 *= sl
        else:
            rho = sqrt(sii * sii + r3 * r3)
            c = sii / rho
            s = r3 / rho
            S3[3] = rho
            t = S3[4] * sl
            S3[4] = c * t + s * r4
            r4 = c * r4 - s * t
            t = S3[5] * sl
            S3[5] = c * t + s * r5
            r5 = c * r5 - s * t
            t = b3 * sl
            b3 = c * t + s * ry
            ry = c * ry - s * t
        # row 4
        sii = S4[4] * sl
        if r4 == 0.0:
            S4[4] = sii
            S4[5] *= sl
            b4 *= sl
        else:
            rho = sqrt(sii * sii + r4 * r4)
            c = sii / rho
            s = r4 / rho
            S4[4] = rho
            t = S4[5] * sl
            S4[5] = c * t + s * r5
            r5 = c * r5 - s * t
            t = b4 * sl
            b4 = c * t + s * ry
            ry = c * ry - s * t
        # row 5
        sii = S5[5] * sl
        if r5 == 0.0:
            S5[5] = sii
            b5 *= sl
        else:
            rho = sqrt(sii * sii + r5 * r5)
            c = sii / rho
            s = r5 / rho
            S5[5] = rho
            t = b5 * sl
            b5 = c * t + s * ry
            ry = c * ry - s * t
        b[0] = b0
        b[1] = b1
        b[2] = b2
        b[3] = b3
        b[4] = b4
        b[5] = b5
        self.loss = (self.lambda_ if forget else 1.0) * self.loss + ry * ry
        self.count += 1
        self._dirty = True
        return True

    @property
    def ready(self) -> bool:
        """True once enough data pairs have entered and S has full rank."""
        if self.count < self.n_min:
            return False
        S = self.S
        dmax = 0.0
        for i in range(self.n):
            if S[i][i] > dmax:
                dmax = S[i][i]
        if dmax <= 0.0:
            return False
        tol = self.rank_tol * dmax
        for i in range(self.n):
            if not S[i][i] > tol:
                return False
        return True

    @property
    def theta(self) -> list[float]:
        """Parameter estimate (back substitution of S theta = b); zeros until ready."""
        if self._dirty:
            self._dirty = False
            n = self.n
            if self.ready:
                S = self.S
                b = self.b
                if self.prior is not None:
                    # the constant prior of regularised forgetting, rotated into a copy
                    S = [row[:] for row in S]
                    b = b[:]
                    for r, c in zip(*self.prior):
                        _rotate_in(S, b, r[:], c, 1.0, n)
                th = [0.0] * n
                for i in range(n - 1, -1, -1):
                    Si = S[i]
                    acc = b[i]
                    for j in range(i + 1, n):
                        acc -= Si[j] * th[j]
                    th[i] = acc / Si[i]
                self._theta = th
            else:
                self._theta = [0.0] * n
        return list(self._theta)

    def information(self) -> list[list[float]]:
        """P^-1 = S^T S (a new n x n list of lists)."""
        n = self.n
        S = self.S
        return [[sum(S[k][i] * S[k][j] for k in range(min(i, j) + 1)) for j in range(n)] for i in range(n)]
