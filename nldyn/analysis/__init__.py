"""Analysers: Poincare sections, Lyapunov exponents, periodicity, the 0-1 test and the regime classifier."""
