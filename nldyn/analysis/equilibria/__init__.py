"""Equilibria of autonomous flows by Newton, their continuation in one parameter, and the folds and Hopf points on
their branches, with the first Lyapunov coefficient at each Hopf point.

May import: core, running, orbits.
"""
