"""The fixed-time disturbance observer (3.19)-(3.22), sampled.

Continuous time: xi' = f + b*u + alpha*E with E = x2 - xi (3.19); d_hat = alpha*E_hat + E'
(3.20); E_hat' = E' + beta*sign(E_tilde)*Phi(E_tilde) with E_tilde = E - E_hat (3.22).
Then E' = d - alpha*E, so d - d_hat = alpha*E_tilde and E_tilde' = -beta*sign(E_tilde)Phi(E_tilde)
(3.23): |d - d_hat| <= alpha*sigma after T_obs (the paper prints sigma/alpha; paper-notes 3).

Sampled, as an FMU runs it: at each instant t_k the observer sees x2(t_k), f(t_k) and the u
the plant applied over [t_{k-1}, t_k]. It first advances over that past interval
(explicit Euler for xi, with f, E taken at t_{k-1}), then forms E' by the *backward*
difference over the step actually taken (3.21 is printed as a forward difference, which is
not causal; paper-notes 2). E_hat integrates E' exactly (E_hat gains E_k - E_{k-1}) plus
the Euler term, so E_tilde follows the forward-Euler discretisation of (3.23) exactly.
"""
from .functions import Phi


class Observer:
    def __init__(self, alpha, beta, sigma, k3, b, xi0=None, E_hat0=0.0):
        """xi0: initial auxiliary state (None: the first measured x2, so E(0) = 0);
        E_hat0: initial estimate of E. With the defaults E_tilde starts at 0 and stays there:
        d_hat is then the numerical derivative E' + alpha*E (paper-notes 3)."""
        self.alpha = alpha
        self.beta = beta
        self.b = b
        self.phi = Phi(sigma, k3)
        self.xi0 = xi0
        self.E_hat0 = E_hat0
        self.reset()

    def reset(self):
        self.t = None           # time of the last sample
        self.xi = None          # auxiliary state at the last sample
        self.E = 0.0            # E at the last sample
        self.E_hat = self.E_hat0
        self.E_dot = 0.0
        self.f = 0.0            # f at the last sample
        self.d_hat = 0.0

    @property
    def E_tilde(self):
        return self.E - self.E_hat

    def update(self, t, x2, f, u_applied):
        """Advance to the sample at time t; u_applied: the u the plant integrated since the
        last sample (ignored at the first). Returns d_hat(t)."""
        if self.t is None:
            self.xi = x2 if self.xi0 is None else self.xi0
            E = x2 - self.xi
            self.E_dot = 0.0
        else:
            h = t - self.t
            if not h > 0.0:
                raise ValueError(f"t = {t!r}: the observer's time must increase (its last "
                                 f"sample was at t = {self.t!r})")
            E_tilde = self.E - self.E_hat
            self.xi += h * (self.f + self.b * u_applied + self.alpha * self.E)     # (3.19)
            E = x2 - self.xi
            self.E_dot = (E - self.E) / h                                         # (3.21), backward
            self.E_hat += (E - self.E) + h * self.beta * self.phi.odd(E_tilde)    # (3.22)
        self.t, self.E, self.f = t, E, f
        self.d_hat = self.alpha * self.E_hat + self.E_dot                         # (3.20)
        return self.d_hat
