"""Figures and reports (Markdown, CSV): the only part of navgame that uses matplotlib.

* :mod:`.figures` -- trajectories in the article's chart style; figures without pyplot.
* :mod:`.paper`, :mod:`.sensitivity`, :mod:`.benchmark` -- each study's report and figures.
* :mod:`.fmu_docs` -- ``docs/fmu_variables.md`` from the slave classes.
"""
