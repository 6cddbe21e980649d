"""What a run measures: Lyapunov exponents and spectra, Poincare sections, the observed step order, area contraction.

May import: core, signals, running.
"""
