"""Analysers, in six sub-packages by concern; each imports only the core of nldyn and the sub-packages before it.

===========  ==========================================================  ===================================
sub-package  holds                                                       may import
===========  ==========================================================  ===================================
signals      functions of sampled arrays: periods, maxima, 0-1 test       core
running      the maps' runs: stroboscopic, return, iterated (make_run)   core, signals
measuring    what runs measure: exponents, sections, step order, area    core, signals, running
orbits       periodic orbits by Newton shooting, branches, bifurcations  core, signals, running, measuring
deciding     regimes, rules, facts, ``classify``, verification, studies  core and the four above
equilibria   equilibria of flows, their branches, folds and Hopf points  core, orbits
===========  ==========================================================  ===================================

"core" is the part of nldyn below the analysers (``system``, ``settings``, ``numerics``, ``integrator``, ``lanes``,
``trajectory``, ``maps``, ``results``, ``protocol`` and the private helpers); no analyser imports a model, the sweeps,
the plots or the application. ``tests/test_layers.py`` reads the "may import" line of every sub-package's docstring
and checks every import in nldyn, those inside functions included (docs/architecture.md).
"""
