"""A textbook TD(lambda) in plain numpy, independent of the C++ code: the paper's equations 3 and 4 with
section 6's state-dependent gamma, one dense weight vector and one dense trace per GVF.

    e_t     = gamma_t lambda e_{t-1} + phi_t,         e_{-1} = 0
    delta_t = r_{t+1} + gamma_{t+1} phi_{t+1}' theta_t - phi_t' theta_t
    theta_{t+1} = theta_t + alpha delta_t e_t
"""

from typing import Any

import numpy as np
from numpy.typing import ArrayLike, DTypeLike, NDArray

Array = NDArray[Any]


class NumpyTDLambda:
    def __init__(self, n: int, lambdas: ArrayLike, alpha: float, dtype: DTypeLike = np.float64) -> None:
        self.lambdas = np.asarray(lambdas, dtype=np.float64)
        p = self.lambdas.shape[0]
        self.alpha = alpha
        self.theta: Array = np.zeros((p, n), dtype=dtype)
        self.trace: Array = np.zeros((p, n), dtype=dtype)
        self.gamma_t: Array = np.zeros(p)  # gamma_0 never matters: e_{-1} = 0
        self.n = n

    def dense(self, phi: ArrayLike) -> Array:
        x = np.zeros(self.n, dtype=self.theta.dtype)
        x[np.asarray(phi)] = 1
        return x

    def step(self, phi: ArrayLike, phi_next: ArrayLike, r: ArrayLike, gamma_next: ArrayLike) -> tuple[Array, Array]:
        """r, gamma_next: P values r^i_{t+1} and gamma^i_{t+1}. Returns (v_{t+1} after the update, delta)."""
        x, x_next = self.dense(phi), self.dense(phi_next)
        dt = self.theta.dtype
        self.trace = (self.gamma_t * self.lambdas).astype(dt)[:, None] * self.trace + x[None, :]
        v, v_next = self.theta @ x, self.theta @ x_next
        delta = np.asarray(r, dtype=dt) + np.asarray(gamma_next, dtype=dt) * v_next - v
        self.theta += (dt.type(self.alpha) * delta)[:, None] * self.trace
        self.gamma_t = np.asarray(gamma_next, dtype=np.float64)
        return self.theta @ x_next, delta


# The other learners, each a literal transcription of its paper's equations, per GVF and dense. All take
# rho: rho^i_t of each GVF (1 on-policy).

def _dense(n: int, phi: ArrayLike, dtype: DTypeLike) -> Array:
    x = np.zeros(n, dtype=dtype)
    x[np.asarray(phi)] = 1
    return x


class NumpyOffPolicyTD:
    """TD(lambda) with per-decision rho-weighted accumulating traces: e = rho (gamma lambda e + phi)."""

    def __init__(self, n: int, lambdas: ArrayLike, alpha: float) -> None:
        self.lambdas, self.alpha, self.n = np.asarray(lambdas, float), alpha, n
        p = self.lambdas.shape[0]
        self.theta: Array = np.zeros((p, n))
        self.trace: Array = np.zeros((p, n))
        self.gamma_t: Array = np.zeros(p)

    def step(self, phi: ArrayLike, phi_next: ArrayLike, r: Array, gamma_next: Array,
             rho: Array) -> tuple[Array, Array]:
        x, x_next = _dense(self.n, phi, float), _dense(self.n, phi_next, float)
        self.trace = rho[:, None] * ((self.gamma_t * self.lambdas)[:, None] * self.trace + x[None, :])
        delta = r + gamma_next * (self.theta @ x_next) - self.theta @ x
        self.theta += (self.alpha * delta)[:, None] * self.trace
        self.gamma_t = np.asarray(gamma_next, float)
        return self.theta @ x_next, delta


class NumpyReplacingTD(NumpyOffPolicyTD):
    """Replacing traces (Singh & Sutton 1996): e(j) = rho at active features, rho gamma lambda e(j) elsewhere."""

    def step(self, phi: ArrayLike, phi_next: ArrayLike, r: Array, gamma_next: Array,
             rho: Array) -> tuple[Array, Array]:
        x, x_next = _dense(self.n, phi, float), _dense(self.n, phi_next, float)
        decayed = (rho * self.gamma_t * self.lambdas)[:, None] * self.trace
        self.trace = np.where(x[None, :] == 1, rho[:, None], decayed)
        delta = r + gamma_next * (self.theta @ x_next) - self.theta @ x
        self.theta += (self.alpha * delta)[:, None] * self.trace
        self.gamma_t = np.asarray(gamma_next, float)
        return self.theta @ x_next, delta


class NumpyTrueOnlineTD(NumpyOffPolicyTD):
    """True-online TD(lambda) (van Seijen et al. 2016), off-policy as van Hasselt, Mahmood & Sutton (2014):
    e = rho (gamma lambda e + alpha (1 - rho gamma lambda e'phi) phi),
    theta += delta e + (e - alpha rho phi)(theta'phi - V_old), V_old = the last step's theta'phi_{t+1}."""

    def __init__(self, n: int, lambdas: ArrayLike, alpha: float) -> None:
        super().__init__(n, lambdas, alpha)
        self.v_old: Array = np.zeros(self.lambdas.shape[0])

    def step(self, phi: ArrayLike, phi_next: ArrayLike, r: Array, gamma_next: Array,
             rho: Array) -> tuple[Array, Array]:
        x, x_next = _dense(self.n, phi, float), _dense(self.n, phi_next, float)
        v, v_next = self.theta @ x, self.theta @ x_next
        delta = r + gamma_next * v_next - v
        decay = self.gamma_t * self.lambdas
        e_phi = self.trace @ x
        self.trace = rho[:, None] * (decay[:, None] * self.trace
                                     + (self.alpha * (1 - rho * decay * e_phi))[:, None] * x[None, :])
        self.theta += delta[:, None] * self.trace + (self.trace - self.alpha * rho[:, None] * x[None, :]) * (
            v - self.v_old)[:, None]
        self.v_old = v_next
        self.gamma_t = np.asarray(gamma_next, float)
        return self.theta @ x_next, delta


class NumpyGTD(NumpyOffPolicyTD):
    """GTD(lambda) (Maei 2011; the Horde paper): e = rho (phi + gamma lambda e),
    theta += alpha (delta e - gamma' (1 - lambda) (e'w) phi'), w += beta (delta e - (w'phi) phi)."""

    def __init__(self, n: int, lambdas: ArrayLike, alpha: float, beta: float) -> None:
        super().__init__(n, lambdas, alpha)
        self.beta = beta
        self.w: Array = np.zeros_like(self.theta)

    def step(self, phi: ArrayLike, phi_next: ArrayLike, r: Array, gamma_next: Array,
             rho: Array) -> tuple[Array, Array]:
        x, x_next = _dense(self.n, phi, float), _dense(self.n, phi_next, float)
        delta = r + gamma_next * (self.theta @ x_next) - self.theta @ x
        self.trace = rho[:, None] * (x[None, :] + (self.gamma_t * self.lambdas)[:, None] * self.trace)
        e_w = np.sum(self.trace * self.w, axis=1)
        w_phi = self.w @ x
        self.theta += self.alpha * (delta[:, None] * self.trace
                                    - (gamma_next * (1 - self.lambdas) * e_w)[:, None] * x_next[None, :])
        self.w += self.beta * (delta[:, None] * self.trace - w_phi[:, None] * x[None, :])
        self.gamma_t = np.asarray(gamma_next, float)
        return self.theta @ x_next, delta


class NumpyTDC(NumpyGTD):
    """TDC (Sutton et al. 2009), off-policy: theta += alpha rho (delta phi - gamma' (phi'w) phi'),
    w += beta (rho delta - phi'w) phi. No trace."""

    def step(self, phi: ArrayLike, phi_next: ArrayLike, r: Array, gamma_next: Array,
             rho: Array) -> tuple[Array, Array]:
        x, x_next = _dense(self.n, phi, float), _dense(self.n, phi_next, float)
        delta = r + gamma_next * (self.theta @ x_next) - self.theta @ x
        w_phi = self.w @ x
        self.theta += (self.alpha * rho)[:, None] * (delta[:, None] * x[None, :]
                                                      - (gamma_next * w_phi)[:, None] * x_next[None, :])
        self.w += self.beta * (rho * delta - w_phi)[:, None] * x[None, :]
        return self.theta @ x_next, delta


class NumpyEmphaticTD(NumpyOffPolicyTD):
    """Emphatic TD(lambda) (Sutton, Mahmood & White 2016) with interest i = 1:
    F_t = rho_{t-1} gamma_t F_{t-1} + i,  M_t = lambda i + (1 - lambda) F_t,
    e = rho (gamma lambda e + M phi),  theta += alpha delta e."""

    def __init__(self, n: int, lambdas: ArrayLike, alpha: float, interest: float = 1.0) -> None:
        super().__init__(n, lambdas, alpha)
        p = self.lambdas.shape[0]
        self.interest = interest
        self.followon: Array = np.zeros(p)
        self.rho_previous: Array = np.zeros(p)

    def step(self, phi: ArrayLike, phi_next: ArrayLike, r: Array, gamma_next: Array,
             rho: Array) -> tuple[Array, Array]:
        x, x_next = _dense(self.n, phi, float), _dense(self.n, phi_next, float)
        self.followon = self.rho_previous * self.gamma_t * self.followon + self.interest
        emphasis = self.lambdas * self.interest + (1 - self.lambdas) * self.followon
        self.trace = rho[:, None] * ((self.gamma_t * self.lambdas)[:, None] * self.trace + emphasis[:, None] * x[None, :])
        delta = r + gamma_next * (self.theta @ x_next) - self.theta @ x
        self.theta += (self.alpha * delta)[:, None] * self.trace
        self.gamma_t = np.asarray(gamma_next, float)
        self.rho_previous = np.asarray(rho, float)
        return self.theta @ x_next, delta
