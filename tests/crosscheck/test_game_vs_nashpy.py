"""The dual-LP game solver agrees with nashpy on 600 seeded random zero-sum games.

nashpy's row player *maximises*, so the game R (own ship minimising the risk) is passed as
``nashpy.Game(-R)``: its row strategy is the own strategy p, its column strategy the targets'
q, and the value of R is ``pᵀ R q``. nashpy's equilibrium comes from support enumeration, from
vertex enumeration when support enumeration finds none (it compares floating-point payoffs
exactly and misses some equilibria by round-off), and from its own linear program only as the
last resort; most games must be settled by an enumeration method, so the check is independent
of HiGHS.
"""
import warnings

import nashpy
import numpy as np
import pytest

from navgame.models.game import solve_matrix_game

GAMES = 600
BATCH = 50
VALUE_TOL = 1e-8


def _games():
    """Seeded random games: shapes 1..5 x 1..5, extra 1 x n and n x 1, scales 1e-3 .. 1e2,
    every fourth game rounded to integers (degenerate: ties, duplicate rows and columns)."""
    rng = np.random.default_rng(2023)
    games = []
    for index in range(GAMES):
        if index % 10 == 0:
            shape = (1, int(rng.integers(1, 9)))
        elif index % 10 == 5:
            shape = (int(rng.integers(1, 9)), 1)
        else:
            shape = tuple(int(x) for x in rng.integers(1, 6, size=2))
        matrix = rng.normal(size=shape) * rng.choice([1e-3, 1.0, 1e2])
        if index % 4 == 3:
            matrix = np.round(rng.normal(size=shape) * 2.0)
        games.append(matrix)
    return games


GAME_LIST = _games()


def _first(generator):
    try:
        return next(generator, None)
    except Exception:            # vertex enumeration's qhull refuses some degenerate polytopes
        return None


def nashpy_equilibrium(matrix):
    """(p, q, method) of a Nash equilibrium of ``matrix`` (row minimises) found by nashpy."""
    game = nashpy.Game(-matrix)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        eq = _first(game.support_enumeration())
        if eq is not None:
            return eq[0], eq[1], "support"
        if min(matrix.shape) > 1:
            eq = _first(game.vertex_enumeration())
            if eq is not None:
                return eq[0], eq[1], "vertex"
        p, q = game.linear_program()
        return p, q, "lp"


def _tolerance(matrix):
    return VALUE_TOL * max(1.0, float(np.abs(matrix).max()))


@pytest.mark.parametrize("start", range(0, GAMES, BATCH))
def test_value_and_strategies_agree_with_nashpy(start):
    methods = []
    for matrix in GAME_LIST[start:start + BATCH]:
        ours = solve_matrix_game(matrix)
        p, q, method = nashpy_equilibrium(matrix)
        methods.append(method)
        tol = _tolerance(matrix)
        reference = float(p @ matrix @ q)
        assert ours.value == pytest.approx(reference, abs=tol), (matrix, method)
        # Both of our strategies are optimal: Rᵀp <= v <= Rq and pᵀRq = v.
        own, targets = ours.row_strategy, ours.column_strategy
        assert own.shape == (matrix.shape[0],) and targets.shape == (matrix.shape[1],)
        assert (own >= 0).all() and (targets >= 0).all()
        assert own.sum() == pytest.approx(1.0) and targets.sum() == pytest.approx(1.0)
        assert (matrix.T @ own <= ours.value + tol).all(), matrix
        assert (matrix @ targets >= ours.value - tol).all(), matrix
        assert float(own @ matrix @ targets) == pytest.approx(ours.value, abs=tol)
        # And they are interchangeable with nashpy's (every equilibrium of a zero-sum game pairs
        # with every other): our p against nashpy's q and vice versa give the same value.
        assert float(own @ matrix @ q) == pytest.approx(reference, abs=tol)
        assert float(p @ matrix @ targets) == pytest.approx(reference, abs=tol)
    assert methods.count("lp") <= BATCH // 5, methods       # nashpy's LP is the exception


def test_the_corpus_covers_the_required_shapes():
    shapes = {m.shape for m in GAME_LIST}
    assert len(GAME_LIST) >= 500
    assert any(s[0] == 1 and s[1] > 1 for s in shapes)
    assert any(s[1] == 1 and s[0] > 1 for s in shapes)
    assert (1, 1) in shapes


@pytest.mark.parametrize("reduce", [True, False])
def test_degenerate_games_against_nashpy(reduce):
    cases = {
        "saddle point": np.array([[1.0, 3.0], [2.0, 4.0]]),
        "dominated rows": np.array([[1.0, 2.0], [3.0, 4.0], [2.0, 1.0], [5.0, 5.0]]),
        "1 x n": np.array([[0.3, 0.1, 0.3, 0.2]]),
        "n x 1": np.array([[0.3], [0.1], [0.1]]),
        "identical columns": np.array([[4.0, 4.0, 1.0, 1.0], [2.0, 2.0, 3.0, 3.0]]),
        "identical rows": np.array([[4.0, 1.0], [4.0, 1.0], [2.0, 3.0]]),
        "all equal": np.full((3, 3), 0.7),
    }
    for name, matrix in cases.items():
        ours = solve_matrix_game(matrix, reduce=reduce)
        p, q, _ = nashpy_equilibrium(matrix)
        assert ours.value == pytest.approx(float(p @ matrix @ q), abs=1e-10), name
        assert (matrix.T @ ours.row_strategy <= ours.value + 1e-10).all(), name
        assert (matrix @ ours.column_strategy >= ours.value - 1e-10).all(), name
