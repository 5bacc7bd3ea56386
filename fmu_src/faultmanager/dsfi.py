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
while the axis stands still (estimator wind-up).

Pure Python floats in fixed-size lists: this runs every sample.
"""
from math import sqrt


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

    def __init__(self, n, lambda_=1.0, n_min=None, min_info=0.0, rank_tol=1e-10):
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

    def reset(self):
        n = self.n
        self.S = [[0.0] * n for _ in range(n)]   # row i holds S[i][j], j >= i (below: zeros)
        self.b = [0.0] * n
        self.loss = 0.0
        self.count = 0           # data pairs used
        self._theta = [0.0] * n
        self._dirty = False

    def update(self, psi, y):
        """One data pair. Returns False (and changes nothing) if psi carries no information."""
        n = self.n
        info = 0.0
        for v in psi:
            info += v * v
        if not info > self.min_info:     # also catches NaN
            return False
        sl = self._sl
        S = self.S
        b = self.b
        r = list(psi)
        ry = float(y)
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
        self.loss = self.lambda_ * self.loss + ry * ry
        self.count += 1
        self._dirty = True
        return True

    @property
    def ready(self):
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
    def theta(self):
        """Parameter estimate (back substitution of S theta = b); zeros until ready."""
        if self._dirty:
            self._dirty = False
            n = self.n
            if self.ready:
                S = self.S
                b = self.b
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

    def information(self):
        """P^-1 = S^T S (a new n x n list of lists)."""
        n = self.n
        S = self.S
        return [[sum(S[k][i] * S[k][j] for k in range(min(i, j) + 1)) for j in range(n)]
                for i in range(n)]
