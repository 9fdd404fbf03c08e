"""The full-order quadratic pencil ``T(lambda; U, w)`` on one sparse pattern.

The damped eigenproblem of Eq. (7)/(11) at wind speed U and response
frequency w (which fix the aeroelastic matrices) is ``T x = 0`` with::

    T(lambda; U, w) = lambda^2 M + lambda D(U, w) + K - Kae(U, w),
    D = c_C C + c_K Kae + c_D Cae            (see problem.damping_operator)
    Kae = w^2 sum_j d_j(K) P_j (displacement derivatives),
    Cae = w   sum_j d_j(K) P_j (velocity derivatives),    K = B w / U.

Every term is a constant sparse matrix (M, K, C = alpha M + beta K, the 18
derivative patterns P_j) times a scalar coefficient, so :class:`Pencil`
stores the union of their sparsity patterns once, in a bandwidth-reducing
(reverse Cuthill-McKee) order, and assembles ``T`` as one array of
non-zeros: no sparse-matrix arithmetic per evaluation.  The partial
derivatives ``dT/dlambda``, ``dT/dw`` and ``dT/dU`` (through ``K = B w / U``)
act on vectors term by term; the derivatives' slopes ``d_j'(K)`` come from
central differences of the derivative set (smooth for Theodorsen's; an
approximate Jacobian only slows Newton's method down, it never moves its
solution, which is fixed by the exact residual).

Residuals.  For a smooth shape x on a fine mesh, ``K x`` is a sum of terms
up to ``(L/h)^4`` times larger than the result (a beam's stiffness rows
cancel on rigid-body and low-order motion), so in double precision the
residual of the flow-free part has a round-off floor that grows like
``(L/h)^4`` and caps what Newton's method can reach.  :meth:`Pencil.products`
therefore forms ``K x`` (the only product with that cancellation) in
extended precision (``numpy.longdouble``, 64-bit mantissa on x86-64), and
:meth:`Pencil.residual_noise` bounds what is left (``eps |K| |x|`` and the
double-precision terms), from which :func:`.newton.newton` measures the
round-off floor of its steps on the model instead of assuming one (and goes
back to double-precision products where their floor is far below the
tolerance: a coarse mesh).

Nothing here forms a dense N x N array: memory is O(nnz) for the pencil
and O(nnz(L + U)) for a factorisation.
"""
from __future__ import annotations

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla
from scipy.sparse.csgraph import reverse_cuthill_mckee

from ...aero.conventions import DERIVATIVE_NAMES
from ...problem import FlutterProblem, damping_operator

#: relative step of the central differences of the derivatives in K
DERIVATIVE_STEP = 1e-4
#: floating type of the precise products ``K x`` (see the module docstring)
PRECISE = np.longdouble
#: unit round-off of :data:`PRECISE` and of double precision
EPS_PRECISE = float(np.finfo(PRECISE).eps) / 2
EPS_DOUBLE = float(np.finfo(float).eps) / 2
#: non-zeros per block of a precise product (bounds its temporary memory)
PRECISE_BLOCK = 1 << 21


def precise_matvec(A, x, data=None):
    """``A x`` accumulated in :data:`PRECISE` for a CSR matrix A and complex x.

    ``data`` may hold ``A.data`` already converted to :data:`PRECISE`.

    Returns
    -------
    complex ndarray of :data:`PRECISE` parts, shape (N,)
    """
    x = np.asarray(x, complex)
    n = A.shape[0]
    parts = (x.real.astype(PRECISE), x.imag.astype(PRECISE))
    out = np.zeros(n, np.result_type(PRECISE, 1j))
    indptr, indices = A.indptr, A.indices
    data = A.data if data is None else data
    r0 = 0
    while r0 < n:
        # rows [r0, r1) holding about PRECISE_BLOCK non-zeros
        r1 = int(np.searchsorted(indptr, indptr[r0] + PRECISE_BLOCK, side="right")) - 1
        r1 = min(max(r1, r0 + 1), n)
        a, b = indptr[r0], indptr[r1]
        if b > a:
            d = np.asarray(data[a:b], PRECISE)
            idx = indices[a:b]
            full = np.flatnonzero(np.diff(indptr[r0:r1 + 1]) > 0)
            starts = indptr[r0:r1][full] - a
            blk = out[r0:r1]
            blk.real[full] = np.add.reduceat(d * parts[0][idx], starts)
            blk.imag[full] = np.add.reduceat(d * parts[1][idx], starts)
        r0 = r1
    return out


def _probe_damping(problem):
    """Coefficients ``(c_C, c_K, c_D)`` with ``D = c_C C + c_K Kae + c_D Cae``.

    Read off :func:`damping_operator` itself (it is linear in its three
    matrices), so the pencil always follows the problem's damping form.
    """
    one, zero = np.ones((1, 1)), np.zeros((1, 1))
    C = None if problem.damping is None else zero

    def d(c, k, a):
        return float(np.asarray(damping_operator(problem, c, k, a)).ravel()[0])

    base = d(C, zero, zero)
    cC = 0.0 if C is None else d(one, zero, zero) - base
    return cC, d(C, one, zero) - base, d(C, zero, one) - base


class Factor:
    """Sparse LU of ``T`` in the pencil's order; ``solve(b)`` in natural order."""

    def __init__(self, lu, perm, lam, U, omega):
        self.lu, self.perm = lu, perm
        self.lam, self.U, self.omega = lam, U, omega

    def solve(self, b, trans="N"):
        b = np.asarray(b)
        x = np.empty(b.shape, complex)
        x[self.perm] = self.lu.solve(np.ascontiguousarray(b[self.perm], dtype=complex),
                                     trans=trans)
        return x


class Pencil:
    """``T(lambda; U, w)`` of a :class:`FlutterProblem` in physical coordinates.

    Parameters
    ----------
    problem : FlutterProblem

    Attributes
    ----------
    n : int
        Number of DOFs N.
    n_factorizations : int
        Sparse LU factorisations so far.
    """

    def __init__(self, problem: FlutterProblem):
        self.problem = problem
        sysm = problem.system
        self.n = n = sysm.n_dofs
        self.width = problem.width
        self.derivatives = problem.aero.derivatives
        names = DERIVATIVE_NAMES
        self.stiff = np.asarray(problem.aero.kinds(), bool)
        self.cC, self.cK, self.cD = _probe_damping(problem)
        self.M = sysm.M.tocsr()
        self.K = sysm.K.tocsr()
        C = problem.structural_damping()
        self.C = None if C is None or self.cC == 0.0 else sp.csr_matrix(C)
        d = problem.damping
        #: C = alpha M + beta K (C x is formed from the precise K x)
        self.alpha, self.beta = (0.0, 0.0) if d is None else (float(d.alpha), float(d.beta))
        self.K.sum_duplicates()
        self._absK = sp.csr_matrix((np.abs(self.K.data), self.K.indices, self.K.indptr),
                                   shape=self.K.shape)
        self._absM = abs(self.M).tocsr()
        self._K_precise = None
        self._signs = np.where(np.random.default_rng(0).random(n) < 0.5, -1.0, 1.0)
        self.P = [problem.aero.patterns[k].tocsr() for k in names]
        terms = [self.M, self.K] + ([self.C] if self.C is not None else []) + self.P
        union = sum(abs(t) for t in terms).tocsr()
        perm = reverse_cuthill_mckee(union, symmetric_mode=True) if n > 1 else np.arange(n)
        self.perm = np.asarray(perm, dtype=np.intp)
        inv = np.empty(n, np.intp)
        inv[self.perm] = np.arange(n)
        self._inv = inv
        pattern = union[self.perm][:, self.perm].tocsc()
        pattern.sum_duplicates()
        pattern.sort_indices()
        self.indices, self.indptr = pattern.indices, pattern.indptr
        cols = np.repeat(np.arange(n, dtype=np.int64), np.diff(self.indptr))
        keys = cols * n + self.indices
        self.nnz = len(keys)

        def positions(A):
            A = A.tocoo()
            A.sum_duplicates()
            k = inv[A.col].astype(np.int64) * n + inv[A.row]
            pos = np.searchsorted(keys, k)
            return pos, A.data

        def dense(A):
            pos, val = positions(A)
            out = np.zeros(self.nnz)
            out[pos] = val
            return out

        self._Md, self._Kd = dense(self.M), dense(self.K)
        self._Cd = None if self.C is None else dense(self.C)
        self._Pd = [positions(P) for P in self.P]
        # union pattern of the derivative patterns and the map c -> its non-zeros
        Pu = sum(abs(P) for P in self.P).tocsr()
        Pu.sum_duplicates()
        Pu.sort_indices()
        self._Pu = Pu
        self._Pc = sp.csr_matrix((np.zeros(Pu.nnz, complex), Pu.indices, Pu.indptr),
                                 shape=(n, n))
        rows = np.repeat(np.arange(n, dtype=np.int64), np.diff(Pu.indptr))
        ukeys = rows * n + Pu.indices
        wr, wc, wv = [], [], []
        for j, P in enumerate(self.P):
            P = P.tocoo()
            P.sum_duplicates()
            wr.append(np.searchsorted(ukeys, P.row.astype(np.int64) * n + P.col))
            wc.append(np.full(P.nnz, j))
            wv.append(P.data)
        self._Wp = sp.csr_matrix((np.concatenate(wv), (np.concatenate(wr), np.concatenate(wc))),
                                 shape=(Pu.nnz, len(self.P)))
        self.n_factorizations = 0

    # ------------------------------------------------------------ coefficients
    def aero_coefficients(self, lam, U, omega, slopes=False):
        """Coefficients of the patterns ``P_j`` in ``T`` and their partials.

        Returns
        -------
        c : complex ndarray, shape (18,)
        dc : dict of complex ndarray, shape (18,), with keys ``lam``, ``omega``,
            ``U`` (only when ``slopes``)
        """
        nP = len(self.P)
        if U == 0.0:
            z = np.zeros(nP, complex)
            return (z, {"lam": z, "omega": z, "U": z}) if slopes else z
        B = self.width
        K = B * omega / U
        if slopes:
            h = DERIVATIVE_STEP
            d3 = self.derivatives(np.array([K * (1 - h), K, K * (1 + h)]))
            d, dp = d3[:, 1], (d3[:, 2] - d3[:, 0]) / (2 * h * K)
        else:
            d = np.asarray(self.derivatives(K), float)
        s = self.stiff
        fs = -(1.0 - lam * self.cK)                 # stiffness patterns: fs w^2 d_j
        fd = lam * self.cD                           # velocity patterns:  fd w d_j
        c = np.where(s, fs * omega**2 * d, fd * omega * d)
        if not slopes:
            return c
        dK_dw, dK_dU = B / U, -K / U
        dc = {
            "lam": np.where(s, self.cK * omega**2 * d, self.cD * omega * d),
            "omega": np.where(s, fs * (2 * omega * d + omega**2 * dp * dK_dw),
                              fd * (d + omega * dp * dK_dw)),
            "U": np.where(s, fs * omega**2 * dp * dK_dU, fd * omega * dp * dK_dU),
        }
        return c, dc

    # ------------------------------------------------------------ operators
    def matrix_data(self, lam, U, omega):
        """Non-zeros of ``T`` in the pencil's (permuted CSC) pattern."""
        lam = complex(lam)
        data = (lam * lam) * self._Md + self._Kd
        if self._Cd is not None:
            data = data + (lam * self.cC) * self._Cd
        data = data.astype(complex, copy=False)
        for cj, (pos, val) in zip(self.aero_coefficients(lam, U, omega), self._Pd):
            if cj != 0.0:
                data[pos] += cj * val
        return data

    def matrix(self, lam, U, omega):
        """``T`` as a sparse matrix in natural DOF order (for checks and tests)."""
        A = sp.csc_matrix((self.matrix_data(lam, U, omega), self.indices, self.indptr),
                          shape=(self.n, self.n))
        return A[self._inv][:, self._inv].tocsc()

    def factor(self, lam, U, omega) -> Factor:
        """Sparse LU of ``T(lambda; U, w)``."""
        A = sp.csc_matrix((self.matrix_data(lam, U, omega), self.indices, self.indptr),
                          shape=(self.n, self.n))
        try:
            lu = spla.splu(A, permc_spec="NATURAL")
        except RuntimeError:
            # exactly singular (lambda exactly an eigenvalue): nudge the shift
            lam = complex(lam) * (1 + 1e-13) + 1e-13j
            A = sp.csc_matrix((self.matrix_data(lam, U, omega), self.indices, self.indptr),
                              shape=(self.n, self.n))
            lu = spla.splu(A, permc_spec="NATURAL")
        self.n_factorizations += 1
        return Factor(lu, self.perm, complex(lam), float(U), float(omega))

    def products(self, x, precise=True):
        """Structural products ``(x, M x, K x, C x)`` reused by :meth:`apply`.

        ``K x`` (and ``C x = alpha M x + beta K x``) are accumulated in
        extended precision (:func:`precise_matvec`) unless ``precise`` is
        False, ``M x`` in double.
        """
        x = np.asarray(x, complex)
        Mx = self.M @ x
        if precise:
            if self._K_precise is None:
                self._K_precise = self.K.data.astype(PRECISE)
            Kx = precise_matvec(self.K, x, self._K_precise)
        else:
            Kx = self.K @ x
        Cx = self.alpha * Mx + self.beta * Kx if self.C is not None else np.zeros(self.n)
        return x, Mx, Kx, Cx

    def residual_noise(self, prods, lam, precise=True):
        """Bound of the round-off in the residual ``T x`` of :meth:`apply`.

        ``eps_K |K| |x| (1 + |lambda c_C beta|) + eps (|lambda|^2 |M| |x| + |K x|)``
        with ``eps_K`` the unit round-off of the products ``K x`` (extended
        precision, or double when ``precise`` is False), with fixed
        pseudo-random signs (a typical error vector, not a worst case).

        Returns
        -------
        float ndarray, shape (N,)
        """
        x, Mx, Kx, _ = prods
        ax = np.abs(x)
        lam = complex(lam)
        eps_k = EPS_PRECISE if precise else EPS_DOUBLE
        big = (eps_k * (1.0 + abs(lam * self.cC * self.beta))) * (self._absK @ ax)
        small = EPS_DOUBLE * (abs(lam) ** 2 * (self._absM @ ax) + np.abs(Kx).astype(float))
        return self._signs * (big + small)

    def _aero_apply(self, coef, x):
        """``(sum_j coef_j P_j) x`` on the union pattern of the P_j."""
        coef = np.asarray(coef)
        self._Pc.data[:] = self._Wp @ coef.real + 1j * (self._Wp @ coef.imag)
        return self._Pc @ x

    def apply(self, prods, lam, U, omega, which=("T",)):
        """``T x`` and partial derivatives applied to x, from :meth:`products`.

        ``which`` names the wanted vectors among ``T`` (the residual),
        ``lam`` (dT/dlambda x), ``omega`` (dT/dw x at fixed lambda, U) and
        ``U`` (dT/dU x); returns a dict of complex arrays, shape (N,).
        """
        x, Mx, Kx, Cx = prods
        lam = complex(lam)
        need = [k for k in which if k != "T"]
        if need:
            c, dc = self.aero_coefficients(lam, U, omega, slopes=True)
        else:
            c = self.aero_coefficients(lam, U, omega)
        out = {}
        for k in which:
            if k == "T":
                v = (lam * lam) * Mx + Kx + (lam * self.cC) * Cx
                coef = c
            elif k == "lam":
                v = (2 * lam) * Mx + self.cC * Cx
                coef = dc["lam"]
            elif k in ("omega", "U"):
                v = np.zeros(self.n, complex)
                coef = dc[k]
            else:
                raise ValueError(f"unknown operator {k!r}; valid: T, lam, omega, U")
            v = v.astype(complex)       # precise parts (K x) rounded once, here
            if np.any(coef != 0.0):
                v = v + self._aero_apply(coef, x)
            out[k] = v
        return out
