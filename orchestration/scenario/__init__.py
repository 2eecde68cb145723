"""What a user writes, and how it becomes a system.

* :mod:`.model` -- the scenario format (TOML, navigator units) as strict pydantic models;
  :func:`~.model.load_scenario`.
* :mod:`.overrides` -- command-line and study overrides, validated like a file.
* :mod:`.wiring` -- scenario -> :class:`~navgame.orchestration.cosim.structure.SystemDescription`
  (SI): the components, their parameters and their connections.
"""
