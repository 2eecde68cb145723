"""Other tools' formats and masters.

* :mod:`.typed` -- a system typed against the FMUs' model descriptions (what exports share).
* :mod:`.osp`, :mod:`.ssp` -- OSP (libcosim) and SSP exports.
* :mod:`.libcosim_engine` -- the exported OSP system run by libcosim.
* :mod:`.situation_json`, :mod:`.maritime_schema`, :mod:`.trafficgen` -- DNV traffic situations in.
* :mod:`.output_schema` -- a run out as DNV maritime-schema OutputSchema.
"""
