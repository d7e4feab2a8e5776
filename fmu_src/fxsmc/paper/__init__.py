"""The paper's mathematics (Chen & Krasnov, 2025), corrected: the functions Xi and Phi
(functions), the laws (controllers), the observer, the controller as it is sampled
(sampled), the theorems' bounds (bounds) and the plant of section 4 (plant)."""
