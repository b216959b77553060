"""Independent numerical reference (numpy, Pinocchio numerics, sympy): never imports CasADi."""
