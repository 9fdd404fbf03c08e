"""Kinematic (strain-free) motions of a structure: the mechanism check's test.

A structure is a mechanism when it can move without straining any element.
That is a property of its kinematics, not of its stiffness values, and it is
decided here on the *deformation operator* ``B`` (element deformations from
nodal displacements, dimensionless rows: strains and relative rotations),
whose null space is the null space of the stiffness ``K = B^T D B`` for
elements of positive stiffness.  Working on ``B`` rather than on ``K`` is
what makes the test independent of the mesh fineness: the smallest singular
value of ``B`` of a sound beam falls like ``(h/L)^2`` (the lowest eigenvalue
of ``K`` like ``(h/L)^4``, which is below double-precision round-off from
about 5000 elements on, so that no test on ``K`` alone, eigenvalue or pivot,
can tell a fine sound mesh from a mechanism), while a mechanism's is at
round-off.  Stiffness values only decide which rows exist (a beam with
``GJ = 0`` has no torsion row, a truss without tension no transverse rows),
so the test is also independent of units and of the stiffness scale.
"""
from __future__ import annotations

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from .model import Beam, Structure, Truss

#: smallest singular value of the column-normalised deformation operator
#: below which the structure is a mechanism.  Measured: mechanisms of 20 to
#: 12 000 beam elements (free twist, free swing, free lateral motion, no
#: supports) give 5e-17 to 1.7e-16; sound simply supported decks of 12 000 and
#: 24 000 elements 4.9e-8 and 1.2e-8, a cantilever of 6000 elements 6.9e-8 (it
#: falls like (h/L)^2, so that a sound span reaches this threshold only at
#: about 800 000 elements).
MECHANISM_SINGULAR_VALUE = 1e-11


def deformation_operator(structure: Structure) -> sp.csr_matrix:
    """Element deformations from the model's displacements, shape (m, 6 n).

    Rows (dimensionless; each vanishes exactly for a rigid motion of its
    element): per beam, the axial strain ``e_x . (u_j - u_i) / L`` (if EA >
    0), the relative twist ``e_x . (t_j - t_i)`` (GJ > 0) and, per bending
    plane with positive EI, the relative rotation and the chord rotation
    relative to the mean end rotation; per truss, the axial strain (EA > 0)
    and, in tension (geometric stiffness), the two transverse chord
    rotations; per spring, each component of positive stiffness
    (translations divided by the median element length).
    """
    X = np.asarray(structure.nodes, float)
    blocks = []                      # (row count, i, j, translation coefficients
    lengths = []                     # on u_j - u_i, rotation coefficients on t_j - t_i
    #                                  and on (t_i + t_j) / 2), one row per entry
    beams = [e for e in structure.elements if isinstance(e, Beam)]
    if beams:
        i = np.array([e.i for e in beams]); j = np.array([e.j for e in beams])
        d = X[j] - X[i]
        L = np.linalg.norm(d, axis=1)
        ex = d / L[:, None]
        ey = np.cross(np.array([e.orientation for e in beams], float), ex)
        ey /= np.linalg.norm(ey, axis=1)[:, None]
        ez = np.cross(ex, ey)
        sec = np.array([(e.section.EA, e.section.GJ, e.section.EI_y, e.section.EI_z)
                        for e in beams], float) > 0
        z = np.zeros_like(ex)
        inv = (1 / L)[:, None]
        # per row: (which beams, translation, relative rotation, mean rotation)
        for has, tr, rr, mr in ((sec[:, 0], ex * inv, z, z),            # axial strain
                                (sec[:, 1], z, ex, z),                  # twist
                                (sec[:, 2], z, ey, z),                  # x'-z' bending
                                (sec[:, 2], ez * inv, z, ey),           # chord vs mean
                                (sec[:, 3], z, ez, z),                  # x'-y' bending
                                (sec[:, 3], ey * inv, z, -ez)):
            blocks.append((i[has], j[has], tr[has], rr[has], mr[has]))
        lengths.append(L)
    trusses = [e for e in structure.elements if isinstance(e, Truss)]
    if trusses:
        i = np.array([e.i for e in trusses]); j = np.array([e.j for e in trusses])
        d = X[j] - X[i]
        L = np.linalg.norm(d, axis=1)
        ex = d / L[:, None]
        inv = (1 / L)[:, None]
        # two unit vectors normal to each truss (transverse chord rotations,
        # resisted by the geometric stiffness of a truss in tension)
        a = np.eye(3)[np.argmin(np.abs(ex), axis=1)]
        p1 = np.cross(ex, a)
        p1 /= np.linalg.norm(p1, axis=1)[:, None]
        p2 = np.cross(ex, p1)
        z = np.zeros_like(ex)
        axial = np.array([e.EA > 0 for e in trusses], bool)
        taut = np.array([e.tension > 0 for e in trusses], bool)
        for has, tr in ((axial, ex * inv), (taut, p1 * inv), (taut, p2 * inv)):
            blocks.append((i[has], j[has], tr[has], z[has], z[has]))
        lengths.append(L)
    rows, cols, vals = [], [], []
    count = 0
    for i, j, tr, rr, mr in blocks:
        r = count + np.arange(len(i))
        count += len(i)
        for a in range(3):
            for node, c, v in ((j, a, tr[:, a]), (i, a, -tr[:, a]),
                               (j, 3 + a, rr[:, a] + mr[:, a] / 2),
                               (i, 3 + a, -rr[:, a] + mr[:, a] / 2)):
                rows.append(r); cols.append(6 * node + c); vals.append(v)
    ell = float(np.median(np.concatenate(lengths))) if lengths else 1.0
    for spring in structure.springs:
        for c, k in enumerate(np.asarray(spring.stiffness, float)):
            if k > 0:
                rows.append([count]); cols.append([6 * spring.node + c])
                vals.append([1 / ell if c < 3 else 1.0])
                count += 1
    if rows:
        rows, cols, vals = np.concatenate(rows), np.concatenate(cols), np.concatenate(vals)
    B = sp.coo_matrix((vals, (rows, cols)), shape=(count, structure.n_dofs)).tocsr()
    B.eliminate_zeros()
    return B


def strain_free_motions(Bq, k: int = 6, max_iter: int = 40, rtol: float = 1e-2):
    """Smallest singular values and right singular vectors of a deformation
    operator on the independent DOFs.

    Parameters
    ----------
    Bq : sparse matrix, shape (m, nq)
        :func:`deformation_operator` times the constraint map ``T``.
    k : int
        Number of singular triplets.

    Returns
    -------
    sigma : ndarray, shape (k,)
        Smallest singular values of ``Bq`` with its columns normalised to unit
        length (dimensionless, ascending).
    V : ndarray, shape (nq, k)
        The corresponding motions of the independent DOFs (unit columns in the
        normalised coordinates, divided back to the DOFs' own).

    Block inverse iteration on ``Bs^T Bs`` (``Bs`` the column-normalised
    operator), each step one solve with the augmented matrix
    ``[[I, Bs], [Bs^T, -mu I]]``, whose condition is that of ``Bs`` (not its
    square, as ``K``'s would be); the singular values are read from the SVD of
    ``Bs V`` (accurate to round-off, not to its square root).  A column without
    any deformation row is a free DOF (singular value 0).
    """
    m, n = Bq.shape
    k = min(k, n)
    c = np.sqrt(np.asarray(Bq.multiply(Bq).sum(axis=0)).ravel())
    free = c == 0
    c[free] = 1.0
    Bs = (Bq @ sp.diags(1 / c)).tocsr()
    mu = (0.1 * MECHANISM_SINGULAR_VALUE) ** 2
    A = sp.bmat([[sp.identity(m), Bs], [Bs.T, -mu * sp.identity(n)]], format="csc")
    lu = spla.splu(A)
    X = np.random.default_rng(0).standard_normal((n, k))
    last = None
    rhs = np.zeros((m + n, k))
    for it in range(max_iter):
        rhs[m:] = X
        X, _r = np.linalg.qr(lu.solve(rhs)[m:])
        if it == 0:
            continue          # the first step only filters the random start
        _u, sigma, Wt = np.linalg.svd(Bs @ X, full_matrices=False)
        sigma, W = sigma[::-1], Wt[::-1].T
        if last is not None and np.all(np.abs(sigma - last) <=
                                       rtol * last + 0.1 * MECHANISM_SINGULAR_VALUE):
            break
        last = sigma
    V = (X @ W) / c[:, None]
    return sigma, V
