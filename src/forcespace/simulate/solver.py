"""The sparse solve of the resistance matrix (forcespace.simulate.resistance assembles it) and the
probing of its backend and BLAS.

Backends: CHOLMOD (scikit-sparse) with `analyze` once per sparsity pattern and
`cholesky_inplace` per step, or SciPy's SuperLU in symmetric mode (diagonal pivoting, MMD on
A + A^T) when CHOLMOD is not importable or not wanted. Both re-solve a low-rank change of the
factorised matrix (a Coulomb re-solve changes the tangential stiffness of a few contacts) by the
Woodbury identity with the existing factor. `cholmod_blas` finds the BLAS library CHOLMOD calls
(its supernodal mode pays off on a tuned one, `optimised_blas`).
"""

from __future__ import annotations

import ctypes
import functools
import logging
import os

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla

log = logging.getLogger(__name__)


def cholmod_available() -> bool:
    """Whether scikit-sparse's CHOLMOD imports (the 'auto' solver's choice)."""
    try:
        import sksparse.cholmod  # noqa: F401
    except ImportError:
        return False
    return True


@functools.cache
def cholmod_blas() -> str:
    """Real path of the BLAS that CHOLMOD calls (the library its dgemm_ resolves to; Debian picks
    it with the libblas.so.3 alternative), or '' when CHOLMOD is missing or the path is unknown."""
    if not cholmod_available():
        return ""
    try:
        with open("/proc/self/maps") as maps:
            libs = sorted({line.split()[-1] for line in maps if "libcholmod" in line})
        dgemm = ctypes.cast(ctypes.CDLL(libs[0]).dgemm_, ctypes.c_void_p)

        class DlInfo(ctypes.Structure):
            _fields_ = [("fname", ctypes.c_char_p), ("fbase", ctypes.c_void_p)]
            _fields_ += [("sname", ctypes.c_char_p), ("saddr", ctypes.c_void_p)]

        info = DlInfo()
        if not ctypes.CDLL(None).dladdr(dgemm, ctypes.byref(info)):
            return ""
        return os.path.realpath(info.fname.decode())
    except (OSError, IndexError, AttributeError):
        return ""


def optimised_blas(path: str) -> bool:
    """Whether a BLAS library file is a tuned one (OpenBLAS, BLIS, MKL, ATLAS), not the reference."""
    return any(name in path.lower() for name in ("openblas", "blis", "mkl", "atlas"))


def resolve_solver(name: str) -> str:
    """'auto' -> 'cholmod' when scikit-sparse imports, else 'superlu'."""
    if name == "auto":
        name = "cholmod" if cholmod_available() else "superlu"
    if name == "cholmod" and not cholmod_available():
        from forcespace.errors import UserError

        raise UserError("solver 'cholmod' requested but sksparse.cholmod cannot be imported")
    return name


class Solver:
    """Factorise R (one pattern at a time) and solve for several right-hand sides."""

    def __init__(self, name: str = "auto"):
        self.name = resolve_solver(name)
        self._pattern = None
        self._factor = None
        self.matrix = None
        self.factorizations = 0  # numeric factorisations
        self.refinements = 0  # low-rank re-solves that needed a refinement step
        self.blas = cholmod_blas() if self.name == "cholmod" else ""
        self.tuned_blas = optimised_blas(self.blas)
        self.cholmod_mode = ""  # set by the symbolic analysis
        log.debug("linear solver: %s (BLAS %s)", self.name, self.blas or "bundled with SciPy")

    def factorize(self, pattern, matrix):
        """Factorise `matrix`; `pattern` (a resistance.Pattern) says when its sparsity changed."""
        self.factorizations += 1
        self.matrix = matrix  # the residual of a low-rank re-solve needs it
        if self.name == "cholmod":
            from sksparse import cholmod

            if self._pattern is not pattern:
                # measured on this model's matrices (2D contact networks, 3 dof per node; CPU ms of
                # one factorisation, benchmarks/README.md): with the reference BLAS, simplicial with
                # nested dissection is fastest up to a few thousand particles (N = 500: 4.4 vs 3.5-4.0
                # supernodal), supernodal with METIS beyond; with a tuned BLAS (OpenBLAS) supernodal
                # wins from N = 200 on (N = 500: 1.6 vs 3.2, N = 2000: 8.6 vs 32, N = 8000: 47 vs 205)
                small = matrix.shape[0] < 12000
                supernodal = not small or (self.tuned_blas and matrix.shape[0] >= 600)
                self.cholmod_mode = "supernodal" if supernodal else "simplicial"
                self._factor = cholmod.analyze(
                    matrix,
                    mode=self.cholmod_mode,
                    ordering_method="nesdis" if small else "metis",
                )
                self._pattern = pattern
            self._factor.cholesky_inplace(matrix)
        else:
            if self._pattern is not pattern:
                # SuperLU orders the matrix in every call (a third of its time at N = 500): order
                # once per pattern (MMD on A + A^T), then factorise P A P^T in that order. Every
                # factor, the first of a pattern included, is of P A P^T, so a run resumed from a
                # checkpoint repeats the uninterrupted one bit for bit.
                order = np.argsort(spla.splu(matrix, permc_spec="MMD_AT_PLUS_A", **self._SUPERLU).perm_c)
                # where each entry of A goes in P A P^T (values 1..nnz: indexing keeps nonzeros)
                probe = sp.csc_matrix(
                    (np.arange(1.0, matrix.nnz + 1), matrix.indices, matrix.indptr), shape=matrix.shape
                )
                permuted = probe[order][:, order].tocsc()
                permuted.sort_indices()
                self._data_order = permuted.data.astype(np.int64) - 1
                self._permuted, self._order = permuted, order
                self._pattern = pattern
            self._permuted.data = matrix.data[self._data_order]
            self._factor = spla.splu(self._permuted, permc_spec="NATURAL", **self._SUPERLU)

    #: symmetric mode: diagonal pivots (R is SPD), so the column order is also the row order
    _SUPERLU = {"diag_pivot_thresh": 0.0, "options": {"SymmetricMode": True}}

    def solve(self, rhs):
        if self.name == "cholmod":
            return self._factor(rhs)
        x = np.empty_like(rhs)
        x[self._order] = self._factor.solve(np.ascontiguousarray(rhs[self._order]))
        return x

    def solve_low_rank(self, rhs, columns, weights):
        """Solve (A + C diag(w) C^T) x = rhs with the factor of A (Woodbury identity).

        A is the factorised matrix, C (3N x k, dense: k is a few contacts) and w (k) the low-rank
        change. With Z = A^-1 C and y = A^-1 rhs, x = y - Z (I + diag(w) C^T Z)^-1 diag(w) C^T y:
        one solve with k + 3 columns and a k x k system instead of a factorisation. The
        capacitance matrix loses digits when a removed stiffness dominates what remains
        (1 - w c^T A^-1 c -> 0), so one step of iterative refinement against the modified matrix
        follows when the residual is above direct-solve level (relative 1e-13)."""
        weights = np.asarray(weights, float)
        k = columns.shape[1]
        if k == 0:
            return self.solve(rhs)
        nr = rhs.shape[1]
        block = self.solve(np.hstack([rhs, columns]))
        z = block[:, nr:]
        cap = np.eye(k) + weights[:, None] * (columns.T @ z)

        def correct(y):
            return y - z @ np.linalg.solve(cap, weights[:, None] * (columns.T @ y))

        x = correct(block[:, :nr])
        residual = rhs - self.matrix @ x - columns @ (weights[:, None] * (columns.T @ x))
        scale = np.abs(rhs).max(axis=0)
        if np.any(np.abs(residual).max(axis=0) > 1e-13 * np.where(scale > 0, scale, 1.0)):
            self.refinements += 1
            x += correct(self.solve(residual))
        return x
