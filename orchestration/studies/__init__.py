"""The studies: many runs, each a Dask task or a worker process, and what they conclude.

* :mod:`.paper` -- the article's §4.1 experiment (Table 1 x sets A-E x G/NG).
* :mod:`.sensitivity` -- the §4.2 sensitivity of the collision risk to state errors (eq. 10).
* :mod:`.benchmark` -- the encounter benchmark: G against NG under four target behaviours.
* :mod:`.encounters`, :mod:`.trafficgen_catalogue` -- the benchmark's situations.
* :mod:`.oracle` -- the benchmark's oracle: the best constant own alteration against the
  targets as they actually move (is a D_s violation the controller's fault or the action space's?).
* :mod:`.dask_sweep` -- runs as Dask tasks; :mod:`.store` -- their run files and fingerprints.
"""
