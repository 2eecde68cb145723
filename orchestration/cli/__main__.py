"""``python -m navgame.orchestration.cli``: the ``navgame`` command."""
from .main import run_cli

run_cli()
