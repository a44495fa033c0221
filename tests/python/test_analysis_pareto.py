"""pareto: exact and epsilon-non-dominated sets on hand-checked examples."""
import numpy as np
import pytest

from knobfusion.analysis import pareto

# Minimise both. F is dominated by C; the rest trade off. With additive epsilon 1 the boxes
# are A, B -> (0, 3); D, C -> (1, 1); F -> (2, 2) (dominated by box (1, 1)); E -> (3, 0).
# Box (0, 3) keeps B (0.81 from its corner (0, 3) against A's 0.92), box (1, 1) keeps C.
POINTS = np.array([[0.2, 3.9], [0.8, 3.1], [1.5, 1.2], [1.1, 1.9], [3.5, 0.4], [2.2, 2.5]])
A, B, C, D, E, F = range(6)


def test_exact_front_min_min():
    mask = pareto.nondominated_mask(POINTS, ["min", "min"])
    assert np.flatnonzero(mask).tolist() == [A, B, C, D, E]


def test_senses_flip_objectives():
    flipped = POINTS * [-1, 1]  # "throughput" to maximise, "logic" to minimise
    assert np.array_equal(pareto.nondominated_mask(flipped, ["max", "min"]),
                          pareto.nondominated_mask(POINTS, ["min", "min"]))
    assert pareto.dominates([3, 1], [2, 1], ["max", "min"])
    assert not pareto.dominates([2, 1], [2, 1], ["max", "min"])  # equal is not better
    assert not pareto.dominates([3, 2], [2, 1], ["max", "min"])  # a trade-off


def test_equal_designs_are_all_kept_and_nan_rows_never():
    pts = np.array([[1.0, 1.0], [1.0, 1.0], [0.5, np.nan], [2.0, 2.0]])
    assert pareto.nondominated_mask(pts, ["min", "min"]).tolist() == [True, True, False, False]


def test_three_objectives():
    pts = np.array([[1, 1, 1], [0, 2, 2], [2, 2, 0], [1, 1, 2], [2, 0, 2]])
    # [1,1,2] is dominated by [1,1,1]; the others each win somewhere.
    assert pareto.nondominated_mask(pts, ["min"] * 3).tolist() == [True, True, True, False, True]


def test_epsilon_front_additive():
    mask = pareto.epsilon_nondominated_mask(POINTS, ["min", "min"], 1.0)
    assert np.flatnonzero(mask).tolist() == [B, C, E]
    flipped = POINTS * [-1, 1]
    # Maximising -f1 is minimising f1: the same boxes, the same choice.
    assert np.array_equal(pareto.epsilon_nondominated_mask(flipped, ["max", "min"], 1.0), mask)


def test_epsilon_front_multiplicative():
    # log2 boxes: (0, 3), (0, 2), (1, 1), (2, 0); (0, 3) is dominated by (0, 2).
    pts = np.array([[1.0, 8.0], [1.5, 5.0], [3.0, 3.0], [5.0, 1.2]])
    assert pareto.nondominated_mask(pts, ["min", "min"]).all()
    mask = pareto.epsilon_nondominated_mask(pts, ["min", "min"], 1.0, multiplicative=True)
    assert mask.tolist() == [False, True, True, True]


def test_epsilon_front_is_a_subset_that_covers_every_design():
    rng = np.random.default_rng(7)
    pts = rng.uniform(0, 10, size=(300, 3))
    eps = np.array([1.0, 0.5, 2.0])
    exact = pareto.nondominated_mask(pts, ["min"] * 3)
    approx = pareto.epsilon_nondominated_mask(pts, ["min"] * 3, eps)
    assert approx.sum() < exact.sum() and not np.any(approx & ~exact)
    reps = pts[approx]
    for p in pts:  # Laumanns et al.: every design is eps-dominated by a kept one
        assert np.any(np.all(reps <= p + eps, axis=1))


def test_bad_arguments():
    with pytest.raises(ValueError, match="sense must be"):
        pareto.nondominated_mask(POINTS, ["min", "up"])
    with pytest.raises(ValueError, match="2 senses for 3"):
        pareto.nondominated_mask(np.ones((2, 3)), ["min", "min"])
    with pytest.raises(ValueError, match="epsilon must be > 0"):
        pareto.epsilon_nondominated_mask(POINTS, ["min", "min"], [1.0, 0.0])
    with pytest.raises(ValueError, match="positive"):
        pareto.epsilon_nondominated_mask(POINTS - 1, ["min", "min"], 0.1, multiplicative=True)
    with pytest.raises(ValueError, match="must be"):
        pareto.nondominated_mask(np.ones(3), ["min"])
