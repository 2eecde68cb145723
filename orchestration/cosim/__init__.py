"""The co-simulation machinery, knowing nothing of scenarios, ships or studies.

* :mod:`.structure` -- a system as data (components, connections, timed events, probes).
* :mod:`.components` -- one model instance behind one interface: an FMU through fmpy, or the
  same slave class in process.
* :mod:`.master` -- navgame's fixed-step Jacobi master algorithm.
* :mod:`.recording` -- the observer that records probes, and its CSV form.
* :mod:`.engines` -- the ``fmu`` and ``inprocess`` engines (components for the master).
* :mod:`.fmu_cache` -- where the built FMU files come from.
"""
