"""The certificate's dense eigen-solves: eigenvalues first, vectors by inverse iteration.

The certificate's K-search (:func:`.certificate._search_basis`) follows
every branch of its kept modes over a K grid: at every grid point it needs
every eigenvalue with ``Re w > 0`` of ``P(w; K) = C0 + w C1 + w^2 C2(K)``
and its eigenvector (to match the branches by shape, Eq. 15).
:meth:`~.frequency.generalized_model.GeneralizedModel.solve_many` gets both from
numpy's ``eig`` of the ``2m x 2m`` companion matrix; computing the vectors
too costs about 1.8x the eigenvalues alone there (measured: 50 companion
matrices of m = 33 and 63 modes, one BLAS thread).

:func:`solve_many` computes the eigenvalues of the same companion matrices
(one batched ``eigvals``: the whole spectrum, so no eigenvalue is skipped)
and each wanted eigenvector by one step of inverse iteration at its
eigenvalue, ``x = P(w)^-1 b`` (a fixed ``b``; one batched m x m solve per
eigenvalue).  A vector is accepted only if its backward error is small,
``||P(w) x|| <= RESIDUAL ||P(w)||_F ||x||`` (an eigenpair of a matrix within
that relative distance of ``P(w)``, as accurate as ``eig``'s), and only where
no two wanted eigenvalues are closer than :data:`CLUSTER` relative (where one
inverse-iteration step cannot separate their vectors).  A K where either
fails, or where ``C2`` is ill-conditioned, or the polynomial is cubic, is
solved by ``GeneralizedModel.solve_many`` itself.  So every K gets the
eigenvalues ``solve_many`` gets (to round-off) and vectors of the same
quality.
"""
from __future__ import annotations

from dataclasses import dataclass, fields
from functools import lru_cache

import numpy as np

from .frequency.generalized_model import GeneralizedModel, companion_batches

#: largest accepted backward error ||P(w) x|| / (||P(w)||_F ||x||) of a vector
RESIDUAL = 1e-10
#: wanted eigenvalues closer than this (relative) are solved with vectors by ``eig``
CLUSTER = 1e-6
#: the right-hand side of the inverse iteration (fixed: reproducible to the last bit)
_SEED = 20261220


@lru_cache(maxsize=64)
def _rhs(m):
    g = np.random.default_rng(_SEED)
    b = g.standard_normal(m) + 1j * g.standard_normal(m)
    b = b / np.linalg.norm(b)
    b.flags.writeable = False
    return b


def _wanted(w):
    """The eigenvalues with ``Re w > 0`` (finite) of one K, or None when two
    of them are within :data:`CLUSTER` (relative)."""
    wk = w[np.isfinite(w) & (w.real > 0)]
    if len(wk) > 1:
        gap = np.abs(wk[:, None] - wk[None, :]) + np.diag(np.full(len(wk), np.inf))
        if np.any(gap.min(axis=1) <= CLUSTER * np.abs(wk)):
            return None
    return wk


def _pencil(C, wk, owner):
    """``P(w_i)`` of each eigenvalue ``wk[i]`` at the K ``owner[i]``, shape
    (p, m, m); ``C``: the coefficients, each (m, m) (the same at every K) or
    (n, m, m)."""
    P = None
    for p, Cp in enumerate(C):
        Cp = np.asarray(Cp)
        term = (Cp[owner] if Cp.ndim == 3 else Cp[None]) * (wk ** p)[:, None, None]
        P = term if P is None else P + term
    return P


def _vectors(C, wk, owner):
    """Unit eigenvectors by one inverse-iteration step for the eigenvalues
    ``wk`` (p,), each of the K ``owner`` (p,), in one batched solve; returns
    ``X`` (p, m) and whether each vector's backward error is accepted (p,)."""
    P = _pencil(C, wk, owner)
    m = P.shape[-1]
    ok = np.ones(len(wk), bool)
    try:
        X = np.linalg.solve(P, np.broadcast_to(_rhs(m)[:, None], (len(wk), m, 1)))[..., 0]
    except np.linalg.LinAlgError:
        return np.zeros((len(wk), m), complex), ~ok
    nrm = np.linalg.norm(X, axis=1)
    ok &= np.isfinite(nrm) & (nrm > 0)
    X = X / np.where(ok, nrm, 1.0)[:, None]
    res = np.linalg.norm(np.matmul(P, X[..., None])[..., 0], axis=1)
    ok &= res <= RESIDUAL * np.linalg.norm(P, axis=(1, 2))
    return X, ok


def vectors_at(C0, C1, C2, w):
    """``(w, Q)`` of the eigenvalues ``w`` with ``Re w > 0`` (finite), the
    columns of Q unit eigenvectors by one inverse-iteration step; None when
    two of them are within :data:`CLUSTER` or a vector's backward error
    exceeds :data:`RESIDUAL` (see the module docstring).

    C0, C1, C2 : complex ndarray, shape (m, m);  w : complex ndarray, shape (2m,)
    """
    m = C0.shape[0]
    wk = _wanted(w)
    if wk is None:
        return None
    if len(wk) == 0:
        return wk, np.zeros((m, 0), complex)
    X, ok = _vectors((C0, C1, C2), wk, np.zeros(len(wk), int))
    return (wk, X.T) if ok.all() else None


def solve_many(model: GeneralizedModel, K):
    """:meth:`~.frequency.generalized_model.GeneralizedModel.solve_many` (a list of
    ``(w, Q)``, one per K of the 1-D array) with the vectors by inverse
    iteration where that is accepted (module docstring): the eigenvalues of
    every K in batched ``eigvals``, then the vectors of every K in one
    batched solve."""
    K = np.asarray(K, float)
    C = model.coefficients(K) if len(K) else []
    if len(K) == 0 or len(C) == 4:
        return GeneralizedModel.solve_many(model, K)
    m = model.Mg.shape[0]
    wanted = [None] * len(K)
    for idx, A in companion_batches(C, len(K)):
        try:
            w = np.linalg.eigvals(A)
        except np.linalg.LinAlgError:
            continue                         # these K by ``eig`` below
        for i, k in enumerate(idx):
            wanted[k] = _wanted(w[i])
    out = [None] * len(K)
    todo = [k for k, wk in enumerate(wanted) if wk is not None]
    if todo:
        owner = np.concatenate([np.full(len(wanted[k]), k, int) for k in todo])
        wk = np.concatenate([wanted[k] for k in todo])
        chunk = max(1, int(1e5 // m ** 2))
        X, ok = np.zeros((len(wk), m), complex), np.zeros(len(wk), bool)
        for lo in range(0, len(wk), chunk):
            sl = slice(lo, lo + chunk)
            X[sl], ok[sl] = _vectors(C, wk[sl], owner[sl])
        for k in todo:
            at = owner == k
            if ok[at].all():
                out[k] = (wanted[k], X[at].T.copy())
    rest = [k for k, o in enumerate(out) if o is None]
    if rest:
        for k, sol in zip(rest, GeneralizedModel.solve_many(model, K[rest])):
            out[k] = sol
    return out


@dataclass
class ValuesFirst(GeneralizedModel):
    """A :class:`~.frequency.generalized_model.GeneralizedModel` whose batched solve
    is :func:`solve_many` (eigenvalues first); everything else unchanged."""

    def solve_many(self, K):
        return solve_many(self, K)


def values_first(model: GeneralizedModel) -> ValuesFirst:
    """The same model, solved eigenvalues first (:class:`ValuesFirst`)."""
    return ValuesFirst(**{f.name: getattr(model, f.name) for f in fields(GeneralizedModel)})
