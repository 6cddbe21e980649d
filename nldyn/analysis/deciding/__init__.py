"""The regime of a response: the facts of a window, the rules, ``classify``, verification, attractors and studies.

May import: core, signals, running, measuring, orbits.
"""
