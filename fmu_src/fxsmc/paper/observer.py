"""The fixed-time disturbance observer (3.19)-(3.22), sampled, with two opt-in noise-robust
replacements of the E' of (3.20).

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

Measurement noise n on x2 (E = x2 + n - xi) reaches d_hat through E' as (n_k - n_{k-1})/h:
amplified by 1/h. The robust designs replace the E' of (3.20) -- only there -- by an
estimate D of it, d_hat = alpha*E_hat + D (3.20'). E_hat keeps integrating the exact
increment of E in (3.22): an increment is not amplified by 1/h, and (3.23) stays exact.
(Putting D into (3.22) as well would give E_tilde' = (E' - D) - beta*sign(E_tilde)Phi(E_tilde),
d_tilde = alpha*E_tilde + (E' - D), i.e. the derivative's error amplified by about
1 + alpha/(beta*Phi'(0)) at low frequency: worse on every count.) The designs, by parameter
of the table (0 = off; both on is an invalid parameter combination):

observer_tau = tau > 0: a first-order filtered ("dirty") derivative, tau*D' + D = E',
    discretised by backward Euler with E' integrated exactly over the step:
        D_k = (tau*D_{k-1} + (E_k - E_{k-1})) / (tau + h_k),  D_0 = 0.
    A ramp E = c*t gives D_k = c*(1 - (tau/(tau + h))^k). Noise: white n of deviation s
    gives D a deviation of about s*sqrt(2/((tau + h)*(2*tau + h))) instead of s*sqrt(2)/h.
    Theorem 3.5: (3.23) still holds, so |E_tilde| <= sigma after T_obs, fixed time, as before.
    But d_tilde = alpha*E_tilde + (E' - D) with E' - D = tau*D': the observation error has a
    filter term, bounded by tau*sup|E''| once e^(-t/tau) has decayed. So the claim becomes
        |d - d_hat| <= alpha*sigma + tau*sup|E''|   (plus |D(0) - E'(0)|*e^(-t/tau)),
    practical and exponential, not fixed-time; and a jump of d (E'' impulsive) is followed
    with time constant tau instead of in one sample.

observer_L = L > 0 [rad/s3]: Levant's robust exact differentiator (super-twisting, first
    order; Levant 1998/2003, lambda1 = 1.5, lambda0 = 1.1), for a signal whose derivative is
    L-Lipschitz (|E''| <= L):
        z0' = -lambda1*sqrt(L)*|z0 - E|^(1/2)*sign(z0 - E) + z1,
        z1' = -lambda0*L*sign(z0 - E),    D = z1.
    Sampled: predict z0 += h*z1, then correct with the error to the new sample,
        e = z0 - E_k,  z0 -= h*lambda1*sqrt(L)*sqrt|e|*sign(e),  z1 -= h*lambda0*L*sign(e);
    z0(0) = E(0), z1(0) = 0.
    Theorem 3.5: (3.23) still holds. Without noise and with |E''| <= L, z1 = E' exactly after
    a finite time T_d (Levant), so d_tilde = alpha*E_tilde after max(T_obs, T_d):
        |d - d_hat| <= alpha*sigma, the corrected bound of Theorem 3.5, is kept;
    but T_d grows with the initial differentiator error (finite-time, not fixed-time,
    convergence) and with |E''| > L (a jump of d) exactness is lost until E'' is back under
    L. Sampled at h: |z1 - E'| = O(L*h); with noise |n| <= eps: |z1 - E'| = O(sqrt(L*eps))
    instead of O(eps/h).
"""
import math

from fxsmc.paper.functions import Phi

# Levant's gains of the first-order robust exact differentiator (lambda1, lambda0).
LEVANT_LAMBDA1 = 1.5
LEVANT_LAMBDA0 = 1.1


class Observer:
    def __init__(self, alpha, beta, sigma, k3, b, xi0=None, E_hat0=0.0, tau=0.0, L=0.0):
        """xi0: initial auxiliary state (None: the first measured x2, so E(0) = 0);
        E_hat0: initial estimate of E. With the defaults E_tilde starts at 0 and stays there:
        d_hat is then the numerical derivative E' + alpha*E (paper-notes 3).
        tau > 0: E' of (3.20) by the filtered derivative; L > 0: by Levant's differentiator
        (see the module docstring); both 0: the raw backward difference (3.21)."""
        if tau > 0.0 and L > 0.0:
            raise ValueError(f"observer_tau = {float(tau)!r} and observer_L = {float(L)!r}: "
                             "choose one noise-robust derivative (set the other to 0)")
        self.alpha = alpha
        self.beta = beta
        self.b = b
        self.phi = Phi(sigma, k3)
        self.xi0 = xi0
        self.E_hat0 = E_hat0
        self.tau = tau
        self.L = L
        self.levant_k1 = LEVANT_LAMBDA1 * math.sqrt(L)
        self.levant_k0 = LEVANT_LAMBDA0 * L
        self.reset()

    def reset(self):
        self.t = None           # time of the last sample
        self.xi = None          # auxiliary state at the last sample
        self.E = 0.0            # E at the last sample
        self.E_hat = self.E_hat0
        self.E_dot = 0.0        # the E' that d_hat uses: (3.21) or its robust estimate D
        self.z0 = 0.0           # Levant's differentiator: estimate of E ...
        self.f = 0.0            # f at the last sample
        self.d_hat = 0.0

    @property
    def E_tilde(self):
        return self.E - self.E_hat

    def _levant(self, E, h):
        """One sampled step of Levant's differentiator; returns z1, the estimate of E'."""
        z0 = self.z0 + h * self.E_dot                  # predict to t_k (E_dot is z1)
        e = z0 - E
        s = (e > 0.0) - (e < 0.0)
        self.z0 = z0 - h * self.levant_k1 * math.sqrt(abs(e)) * s
        return self.E_dot - h * self.levant_k0 * s

    def update(self, t, x2, f, u_applied):
        """Advance to the sample at time t; u_applied: the u the plant integrated since the
        last sample (ignored at the first). Returns d_hat(t)."""
        if self.t is None:
            self.xi = x2 if self.xi0 is None else self.xi0
            E = x2 - self.xi
            self.E_dot = 0.0
            self.z0 = E
        else:
            h = t - self.t
            if not h > 0.0:
                raise ValueError(f"t = {float(t)!r}: the observer's time must increase (its last "
                                 f"sample was at t = {float(self.t)!r})")
            E_tilde = self.E - self.E_hat
            self.xi += h * (self.f + self.b * u_applied + self.alpha * self.E)     # (3.19)
            E = x2 - self.xi
            if self.tau > 0.0:                                                    # tau*D' + D = E'
                self.E_dot = (self.tau * self.E_dot + (E - self.E)) / (self.tau + h)
            elif self.L > 0.0:                                                    # Levant
                self.E_dot = self._levant(E, h)
            else:
                self.E_dot = (E - self.E) / h                                     # (3.21), backward
            self.E_hat += (E - self.E) + h * self.beta * self.phi.odd(E_tilde)    # (3.22)
        self.t, self.E, self.f = t, E, f
        self.d_hat = self.alpha * self.E_hat + self.E_dot                         # (3.20)
        return self.d_hat
