"""The runs of a map: the stroboscopic map of a forced system, the return map of a flow, an iterated discrete map.

:func:`~nldyn.analysis.running.engine.make_run` gives the :class:`~nldyn.maps.Map` of a parameter point; every
analyser above is written against that interface.

May import: core, signals.
"""
