"""A run written as NMEA 0183 (``--nmea-out``) and replayed (``navgame replay``) gives the same
decisions: the article's Table 1, set E, G, the whole 90 min, ARPA noise on (seed 1)."""
from __future__ import annotations

import csv

import pytest

from navgame.orchestration.interop.nmea_log import read_arpa_log
from navgame.orchestration.interop.nmea_out import NmeaRequest
from navgame.orchestration.runs.decisions import decision_rows
from navgame.orchestration.runs.replay import ReplayOptions, replay_log
from navgame.orchestration.runs.run import RunOptions, run_scenario
from navgame.orchestration.scenario.model import load_scenario, packaged_scenario
from navgame.orchestration.scenario.overrides import apply_overrides


@pytest.fixture(scope="module")
def written_run(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("round_trip")
    scenario = apply_overrides(load_scenario(packaged_scenario("lisowski2023_table1.toml")), algorithm="G", strategy_set="E")
    _, recording = run_scenario(scenario, "t1", tmp / "run", RunOptions(engine="inprocess", progress=False,
                                                                       figure=False))
    request = NmeaRequest.prepare(tmp / "t1.nmea")
    request.write(scenario, recording)
    return scenario, recording, tmp


def replayed(scenario, tmp, out, **control):
    data = {**scenario.control.model_dump(exclude_none=True), **control}
    replay_log(tmp / "t1.nmea", tmp / out, ReplayOptions(control=data, engine="inprocess", figure=False))
    with open(tmp / out / "decisions.csv", newline="") as handle:
        return list(csv.DictReader(handle))


def test_the_log_is_well_formed_nmea(written_run):
    _, _, tmp = written_run
    lines = (tmp / "t1.nmea").read_text().split("\r\n")[:-1]
    assert all(len(line.split("\\")[-1]) + 2 <= 82 for line in lines)      # the sentence after its TAG block
    log = read_arpa_log(tmp / "t1.nmea", capacity=20, strict=True)       # strict: any bad line refuses
    assert log.report.skipped == {} and log.report.ignored == {}
    assert len(log.targets) == 14


#: Decisions at which the replay may cross an acceptability threshold one decision period
#: before or after the simulation. The sentences' decimals (DCPA 0.0001 nm, angles 0.001 deg)
#: move the inputs by fractions of a metre, and acceptability is a threshold (D_s + margin):
#: measured at c542a04, the 10-deg row became acceptable against every target manoeuvre at
#: 2700 s in the simulation and at 2760 s in the replay (one of 90 decisions).
THRESHOLD_CROSSINGS = 2


def _order(row) -> float:
    return float(row["course_order_deg"])


def test_replayed_decisions_equal_the_simulated_ones(written_run):
    """Every decision equal, but for a threshold crossing that the replay makes one period early
    or late: there it orders what the simulation ordered at the neighbouring decision, and the
    two agree again at the next one."""
    scenario, recording, tmp = written_run
    simulated = decision_rows(scenario, recording)
    replay = replayed(scenario, tmp, "replay")
    assert len(replay) == len(simulated) == 90
    crossings = []
    for n, (sim, rep) in enumerate(zip(simulated, replay)):
        assert float(rep["time_s"]) == sim["time_s"]
        if _order(rep) != pytest.approx(sim["course_order_deg"], abs=1e-9):
            neighbours = [simulated[m]["course_order_deg"] for m in (n - 1, n + 1) if 0 <= m < len(simulated)]
            assert any(_order(rep) == pytest.approx(o, abs=1e-9) for o in neighbours), (n, sim, rep)
            assert n + 1 < len(replay) and _order(replay[n + 1]) == pytest.approx(
                simulated[n + 1]["course_order_deg"], abs=1e-9), (n, "did not agree again")
            crossings.append(n)
            continue
        assert (int(rep["fallback_level"]), rep["chosen_by"]) == (sim["fallback_level"], sim["chosen_by"])
        # the sentences' decimals move the game value by at most a few 1e-5 (measured 2.9e-5)
        assert float(rep["game_value"]) == pytest.approx(sim["game_value"], abs=2e-4)
    assert len(crossings) <= THRESHOLD_CROSSINGS, crossings


def test_the_comparison_sees_a_different_controller(written_run):
    scenario, recording, tmp = written_run
    simulated = decision_rows(scenario, recording)
    other = replayed(scenario, tmp, "replay_ng", algorithm="NG")
    assert any(float(r["course_order_deg"]) != pytest.approx(s["course_order_deg"], abs=1e-9)
               for s, r in zip(simulated, other))
