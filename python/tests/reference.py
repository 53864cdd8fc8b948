"""A textbook TD(lambda) in plain numpy, independent of the C++ code: the paper's equations 3 and 4 with
section 6's state-dependent gamma, one dense weight vector and one dense trace per GVF.

    e_t     = gamma_t lambda e_{t-1} + phi_t,         e_{-1} = 0
    delta_t = r_{t+1} + gamma_{t+1} phi_{t+1}' theta_t - phi_t' theta_t
    theta_{t+1} = theta_t + alpha delta_t e_t
"""

import numpy as np


class NumpyTDLambda:
    def __init__(self, n, lambdas, alpha, dtype=np.float64):
        self.lambdas = np.asarray(lambdas, dtype=np.float64)
        p = self.lambdas.shape[0]
        self.alpha = alpha
        self.theta = np.zeros((p, n), dtype=dtype)
        self.trace = np.zeros((p, n), dtype=dtype)
        self.gamma_t = np.zeros(p)  # gamma_0 never matters: e_{-1} = 0
        self.n = n

    def dense(self, phi):
        x = np.zeros(self.n, dtype=self.theta.dtype)
        x[np.asarray(phi)] = 1
        return x

    def step(self, phi, phi_next, r, gamma_next):
        """r, gamma_next: P values r^i_{t+1} and gamma^i_{t+1}. Returns (v_{t+1} after the update, delta)."""
        x, x_next = self.dense(phi), self.dense(phi_next)
        dt = self.theta.dtype
        self.trace = (self.gamma_t * self.lambdas).astype(dt)[:, None] * self.trace + x[None, :]
        v, v_next = self.theta @ x, self.theta @ x_next
        delta = np.asarray(r, dtype=dt) + np.asarray(gamma_next, dtype=dt) * v_next - v
        self.theta += (dt.type(self.alpha) * delta)[:, None] * self.trace
        self.gamma_t = np.asarray(gamma_next, dtype=np.float64)
        return self.theta @ x_next, delta
