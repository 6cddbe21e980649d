"""Periodic orbits by Newton shooting on P^p, their continuation, and their bifurcations located and typed.

May import: core, signals, running, measuring.
"""
