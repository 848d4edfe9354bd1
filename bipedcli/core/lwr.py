"""Locally weighted regression of the DMP's local linear models (paper, Section 3.2).

Each kernel k has its own linear model f ~ w_k^T v, learned independently of
the others from samples (phi, v, f_target):

- ``fit_batch``: weighted least squares per kernel,
  w_k = (V^T Psi_k V + ridge I)^-1 V^T Psi_k f;
- ``fit_incremental``: the recursive update of eq 9 with forgetting factor lambda::

      P_k <- (1/lambda) (P_k - P_k v v^T P_k / (lambda/Psi_k + v^T P_k v))
      w_k <- w_k + Psi_k P_k v e_k,   e_k = f_target - w_k^T v

  With lambda = 1 it converges to the batch solution (ridge = 1 / (p0 * epochs)).
"""

from __future__ import annotations

import numpy as np

from bipedcli.core.dmp import activations


def fit_batch(phi: np.ndarray, v: np.ndarray, f_target: np.ndarray, centres: np.ndarray, widths: np.ndarray,
              ridge: float = 1e-10) -> np.ndarray:
    """Weights (K, 2) by weighted least squares, one kernel at a time."""
    psi = activations(phi, centres, widths)  # (S, K)
    a = np.einsum("sk,si,sj->kij", psi, v, v) + ridge * np.eye(v.shape[1])
    b = np.einsum("sk,si,s->ki", psi, v, f_target)
    return np.linalg.solve(a, b[..., None])[..., 0]


class IncrementalLWR:
    """The incremental update of eq 9 for K local models at once (state: w_k, P_k)."""

    def __init__(self, centres: np.ndarray, widths: np.ndarray, dim: int = 2, forgetting: float = 1.0,
                 p0: float = 1e6, weights: np.ndarray | None = None):
        self.centres, self.widths, self.forgetting = centres, widths, float(forgetting)
        k = centres.size
        self.w = np.zeros((k, dim)) if weights is None else np.array(weights, float)
        self.p = np.repeat((p0 * np.eye(dim))[None], k, axis=0)

    def update(self, phi: float, v: np.ndarray, f_target: float, psi: np.ndarray | None = None) -> None:
        """One sample: P_k first (eq 9, second line), then w_k with the new P_k."""
        if psi is None:
            psi = activations(np.array(phi), self.centres, self.widths)
        lam = self.forgetting
        active = psi > 1e-12
        px = self.p @ v  # (K, d)
        denom = lam / np.where(active, psi, 1.0) + px @ v
        p_new = (self.p - px[:, :, None] * px[:, None, :] / denom[:, None, None]) / lam
        self.p = np.where(active[:, None, None], p_new, self.p)
        e = f_target - self.w @ v
        self.w = self.w + np.where(active, psi * e, 0.0)[:, None] * (self.p @ v)

    def fit(self, phi: np.ndarray, v: np.ndarray, f_target: np.ndarray, epochs: int = 1) -> np.ndarray:
        """``epochs`` passes over the samples in order; returns the weights (K, 2)."""
        psi_all = activations(phi, self.centres, self.widths)
        for _ in range(epochs):
            for s in range(phi.size):
                self.update(phi[s], v[s], f_target[s], psi_all[s])
        return self.w


def fit_incremental(phi: np.ndarray, v: np.ndarray, f_target: np.ndarray, centres: np.ndarray, widths: np.ndarray,
                    forgetting: float = 1.0, epochs: int = 1, p0: float = 1e6) -> np.ndarray:
    """Weights (K, 2) by eq 9 from zero weights and P_k = p0 I."""
    return IncrementalLWR(centres, widths, v.shape[1], forgetting, p0).fit(phi, v, f_target, epochs)
