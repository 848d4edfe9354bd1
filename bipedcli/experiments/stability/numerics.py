"""Floquet analysis of a return map: the generic core (pure functions; nothing of the biped in here).

A periodic orbit of a flow (or of a hybrid system) is a fixed point ``x* = P(x*)`` of its
return map ``P`` on a section. Its stability is that of the linearisation
``dx_{n+1} = J dx_n`` with ``J = dP/dx (x*)``: the eigenvalues of ``J`` are the orbit's
Floquet (characteristic) multipliers; the orbit is asymptotically stable when every
``|lambda| < 1``.

- :func:`fixed_point` finds ``x*`` by Newton's method on ``P(x) - x`` (the Jacobian by
  finite differences) or by plain iteration ``x <- P(x)``;
- :func:`jacobian` is the central finite difference ``(P(x + h_i e_i) - P(x - h_i e_i)) / 2 h_i``,
  column by column, with ``h_i = eps * scale_i`` (``scale_i = max(|x_i|, 1)`` by default,
  i.e. ``eps`` is relative to the coordinate, absolute below 1);
- :func:`floquet` does both and returns the multipliers, eigenvectors and diagnostics.

The step ``eps`` matters: the truncation error of a central difference is O(eps^2) for a
smooth map, the round-off error O(u / eps) (u = 1.1e-16 times the size of ``P``'s noise:
a simulation with iterative solvers is noisier than floating point). And a map with
events (contacts) is only piecewise smooth: a column whose two forks see a different
event sequence is garbage. Hence the check the callers make: the multipliers for ``eps``
and for ``eps / 10`` must agree.

Every function takes the map either as ``return_map(x) -> y`` (one point at a time) or,
through ``map_many(list_of_x) -> list_of_y``, as a batch (so that the 2n columns of a
Jacobian run in parallel on an executor).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable, Sequence

import numpy as np

Map = Callable[[np.ndarray], np.ndarray]
MapMany = Callable[[Sequence[np.ndarray]], Sequence[np.ndarray]]


def _batch(return_map: Map | None, map_many: MapMany | None) -> MapMany:
    if map_many is not None:
        return map_many
    if return_map is None:
        raise ValueError("give return_map or map_many")
    return lambda xs: [np.asarray(return_map(np.asarray(x, float)), float) for x in xs]


def steps(x: np.ndarray, eps: float, scale: np.ndarray | None = None) -> np.ndarray:
    """The finite-difference step per coordinate: ``eps * scale`` (default scale ``max(|x|, 1)``)."""
    x = np.asarray(x, float)
    if not np.isfinite(eps) or eps <= 0:
        raise ValueError(f"eps must be a positive number, got {eps!r}")
    s = np.maximum(np.abs(x), 1.0) if scale is None else np.broadcast_to(np.asarray(scale, float), x.shape)
    if np.any(~np.isfinite(s)) or np.any(s <= 0):
        raise ValueError("scale must be positive and finite")
    return eps * s


def jacobian(return_map: Map | None, x: np.ndarray, eps: float, scale: np.ndarray | None = None,
             map_many: MapMany | None = None) -> np.ndarray:
    """Central finite-difference Jacobian of the map at ``x`` (2 n evaluations, as one batch)."""
    x = np.asarray(x, float)
    n = x.size
    h = steps(x, eps, scale)
    points = []
    for i in range(n):
        e = np.zeros(n)
        e[i] = h[i]
        points += [x + e, x - e]
    ys = [np.asarray(y, float) for y in _batch(return_map, map_many)(points)]
    J = np.empty((ys[0].size, n))
    for i in range(n):
        J[:, i] = (ys[2 * i] - ys[2 * i + 1]) / (2.0 * h[i])
    return J


@dataclass
class FixedPoint:
    x: np.ndarray
    residual: float  # max_i |P(x)_i - x_i| / scale_i at the returned x
    iterations: int
    evaluations: int
    converged: bool
    history: list = field(default_factory=list)  # the scaled residual after each iteration
    jacobian: np.ndarray | None = None  # the last Newton Jacobian (at the point before the last step)


def _scaled(r: np.ndarray, scale: np.ndarray | None, x: np.ndarray) -> float:
    s = np.maximum(np.abs(x), 1.0) if scale is None else np.asarray(scale, float)
    return float(np.max(np.abs(r) / s)) if r.size else 0.0


def fixed_point(return_map: Map | None, x0: np.ndarray, *, method: str = "newton", eps: float = 1e-6,
                tol: float = 1e-10, max_iter: int = 20, scale: np.ndarray | None = None,
                map_many: MapMany | None = None, iterate_first: int = 0) -> FixedPoint:
    """A fixed point of the map near ``x0``.

    ``method="newton"``: ``x <- x - lam (J - I)^-1 (P(x) - x)`` with J by :func:`jacobian` and the
    damping ``lam`` (1, halved up to 8 times) by Deuflhard's natural monotonicity test: the new
    point's Newton correction (with the same J) must be smaller than the step's, in scaled
    coordinates; a map value that is not finite (a simulation that failed) counts as larger.
    (The residual itself is no test: near a multiplier close to 1, J - I is nearly singular and a
    good step can raise the residual for a while.) ``method="iterate"``: ``x <- P(x)``
    (converges at the rate of the largest multiplier). ``iterate_first`` plain iterations are
    made before Newton (to come closer from a rough start). Converged: the scaled residual
    ``max |P(x) - x| / scale`` is below ``tol`` (default scale ``max(|x0|, 1)``, also the
    Jacobian's step scale).
    """
    if method not in ("newton", "iterate"):
        raise ValueError(f"method must be 'newton' or 'iterate', got {method!r}")
    many = _batch(return_map, map_many)
    x = np.asarray(x0, float).copy()
    if scale is None:  # fixed for the whole search: relative to the start, absolute below 1
        scale = np.maximum(np.abs(x), 1.0)
    evals = 0
    history: list[float] = []
    J = None
    y = np.asarray(many([x])[0], float)
    evals += 1
    res = _scaled(y - x, scale, x)
    history.append(res)
    it = 0
    while it < max_iter and res >= tol:
        it += 1
        if method == "iterate" or it <= iterate_first:
            x = y
        else:
            J = jacobian(None, x, eps, scale, map_many=many)
            evals += 2 * x.size
            A = J - np.eye(x.size)

            def solve(r: np.ndarray) -> np.ndarray:
                try:
                    return np.linalg.solve(A, r)
                except np.linalg.LinAlgError:
                    return np.linalg.lstsq(A, r, rcond=None)[0]

            dx = solve(-(y - x))
            size = float(np.linalg.norm(dx / scale))
            lam = 1.0
            for _ in range(9):
                xn = x + lam * dx
                yn = np.asarray(many([xn])[0], float)
                evals += 1
                if np.all(np.isfinite(yn)):
                    rn = _scaled(yn - xn, scale, xn)
                    if float(np.linalg.norm(solve(-(yn - xn)) / scale)) <= (1.0 - lam / 4.0) * size or rn < tol:
                        break
                lam *= 0.5
            else:
                break  # no step helps: give up with the last good point
            x, y, res = xn, yn, rn
            history.append(res)
            continue
        y = np.asarray(many([x])[0], float)
        evals += 1
        res = _scaled(y - x, scale, x)
        history.append(res)
    return FixedPoint(x, res, it, evals, bool(res < tol), history, J)


@dataclass
class FloquetResult:
    x_star: np.ndarray
    jacobian: np.ndarray
    multipliers: np.ndarray  # complex, sorted by decreasing modulus
    eigenvectors: np.ndarray  # columns, unit norm in scaled coordinates, in the order of multipliers
    eps: float
    fixed: FixedPoint | None = None

    @property
    def max_abs(self) -> float:
        return float(np.max(np.abs(self.multipliers))) if self.multipliers.size else 0.0

    @property
    def stable(self) -> bool:
        return self.max_abs < 1.0


def eig_sorted(J: np.ndarray, scale: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Eigenvalues by decreasing modulus and their eigenvectors (columns), each scaled so that
    ``v / scale`` has unit norm with its largest component real and positive."""
    w, V = np.linalg.eig(np.asarray(J, float))
    order = np.lexsort((-w.imag, -np.abs(w)))
    w, V = w[order], V[:, order]
    s = np.ones(J.shape[0]) if scale is None else np.asarray(scale, float)
    Vs = V / s[:, None]
    Vs = Vs / np.linalg.norm(Vs, axis=0, keepdims=True)
    for k in range(Vs.shape[1]):
        i = int(np.argmax(np.abs(Vs[:, k])))
        Vs[:, k] *= abs(Vs[i, k]) / Vs[i, k]
    return w, Vs * s[:, None]


def floquet(return_map: Map | None, x_star: np.ndarray, eps: float = 1e-6, *, scale: np.ndarray | None = None,
            find_fixed_point: bool = True, method: str = "newton", tol: float = 1e-10, max_iter: int = 20,
            map_many: MapMany | None = None, iterate_first: int = 0) -> FloquetResult:
    """Fixed point (from the guess ``x_star``, unless ``find_fixed_point=False``), its Jacobian by
    central differences with step ``eps`` (see :func:`steps`), multipliers and eigenvectors."""
    many = _batch(return_map, map_many)
    fp = None
    x = np.asarray(x_star, float)
    if find_fixed_point:
        fp = fixed_point(None, x, method=method, eps=eps, tol=tol, max_iter=max_iter, scale=scale, map_many=many,
                         iterate_first=iterate_first)
        x = fp.x
    J = jacobian(None, x, eps, scale, map_many=many)
    w, V = eig_sorted(J, None if scale is None else scale)
    return FloquetResult(x, J, w, V, eps, fp)


def dominant(vector: np.ndarray, names: Sequence[str], k: int = 3, scale: np.ndarray | None = None) -> list[dict]:
    """The ``k`` coordinates with the largest share of an eigenvector (in scaled coordinates):
    [{"name", "weight"}], weight = |v_i / scale_i|^2 / sum (so the weights of all sum to 1)."""
    v = np.asarray(vector)
    s = np.ones(v.size) if scale is None else np.asarray(scale, float)
    p = np.abs(v / s) ** 2
    tot = float(p.sum()) or 1.0
    order = np.argsort(-p)[:k]
    return [{"name": names[i], "weight": float(p[i] / tot)} for i in order]


def predict(J: np.ndarray, dx: np.ndarray, n: int) -> np.ndarray:
    """The linear prediction ``J^n dx``."""
    return np.linalg.matrix_power(np.asarray(J, float), int(n)) @ np.asarray(dx, float)


def relative_error(simulated: np.ndarray, predicted: np.ndarray, scale: np.ndarray | None = None) -> float:
    """``|sim - pred| / |sim|`` (in scaled coordinates when ``scale`` is given)."""
    s = 1.0 if scale is None else np.asarray(scale, float)
    a, b = np.asarray(simulated, float) / s, np.asarray(predicted, float) / s
    den = float(np.linalg.norm(a))
    return float(np.linalg.norm(a - b) / den) if den > 0 else float("inf")
