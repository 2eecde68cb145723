"""The committed FMU variable reference matches the slave classes."""
from pathlib import Path

from navgame.orchestration.reports.fmu_docs import markdown

DOC = Path(__file__).resolve().parents[2] / "docs" / "fmu_variables.md"


def test_fmu_variable_reference_is_up_to_date():
    assert DOC.read_text() == markdown(), \
        "regenerate: python -m navgame.orchestration.reports.fmu_docs > docs/fmu_variables.md"
