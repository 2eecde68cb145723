"""``python -m navgame.orchestration.cli``: the ``navgame`` command."""
from .entry import run

run()
