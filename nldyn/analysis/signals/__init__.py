"""Functions of sampled arrays: section periods and spreads, maxima, loops and frequencies, the 0-1 test, closed curves.

May import: core.
"""
