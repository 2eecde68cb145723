"""One run end to end.

* :mod:`.run` -- :func:`~.run.simulate` (scenario -> recording) and :func:`~.run.run_scenario`
  (also writes the result directory).
* :mod:`.engine` -- the choice of master: navgame's (``fmu``, ``inprocess``) or libcosim's.
* :mod:`.parameters` -- ``--set COMPONENT.VARIABLE=VALUE`` checked against the FMU's variables.
* signals: :mod:`navgame.orchestration.signals` (one policy for every command).
* :mod:`.results` -- ``summary.json``: what a run achieved, in the navigator's units.
"""
