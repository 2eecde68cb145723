"""The ``navgame`` command line (:mod:`.main`), one module per command, shared options in :mod:`.options`."""
