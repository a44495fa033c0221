"""lasso: the paper's recipe recovers planted terms and behaves as its docstring says."""
import itertools

import numpy as np
import pandas as pd
import pytest

from knobfusion.analysis import lasso


def planted_space(noise=0.0, seed=0):
    """Full factorial of 5 knobs; throughput = 3 A + 2 B*C - 1.5 D^2 (+ noise); E constant."""
    grid = list(itertools.product([0, 1], [0, 1], [1, 2], [0, 1, 2], [0, 1, 2], [7]))
    knobs = pd.DataFrame(grid, columns=["knob_a", "knob_b", "knob_c", "knob_d", "knob_f",
                                        "knob_e"])
    z = (knobs - knobs.mean()) / knobs.std(ddof=0).replace(0, 1)
    y = 3 * z.knob_a + 2 * z.knob_b * z.knob_c - 1.5 * z.knob_d ** 2
    y += noise * np.random.default_rng(seed).standard_normal(len(y))
    return knobs, y.to_numpy()


def test_recovers_the_planted_terms_and_drops_constant_knobs():
    knobs, y = planted_space(noise=0.05)
    model = lasso.fit_lasso(knobs, y, target_name="planted")
    top = model.top(3)
    assert [t.name for t in top] == ["A", "B·C", "D^2"]
    assert [np.sign(t.coef) for t in top] == [1, 1, -1]
    # Coefficients are in units of the min-max normalised target: proportions survive.
    assert top[0].coef / top[1].coef == pytest.approx(1.5, rel=0.1)
    assert model.dropped_knobs == ["knob_e"] and "knob_e" not in model.knobs
    assert model.min_mse < 0.01 and model.r2 > 0.95 and model.converged
    assert all(abs(t.coef) < 0.1 * abs(top[2].coef) for t in model.terms[3:])


def test_result_is_deterministic_and_shuffled_folds_agree_on_the_planted_terms():
    knobs, y = planted_space(noise=0.05)
    a = lasso.fit_lasso(knobs, y)
    b = lasso.fit_lasso(knobs, y)
    assert a.terms == b.terms and a.min_mse == b.min_mse
    shuffled = lasso.fit_lasso(knobs, y, lasso.LassoRecipe(shuffle_seed=3))
    assert [t.name for t in shuffled.top(3)] == ["A", "B·C", "D^2"]
    assert not lasso.fit_lasso(knobs, y, lasso.LassoRecipe(max_iter=2)).converged


@pytest.mark.parametrize("how", [lasso.STANDARDISE_TERMS, lasso.STANDARDISE_BOTH])
def test_other_standardisations_find_the_planted_knobs(how):
    """Raw-knob terms re-express the planted B*C as B·C, B and C: same knobs, other terms."""
    knobs, y = planted_space(noise=0.05)
    model = lasso.fit_lasso(knobs, y, lasso.LassoRecipe(standardise=how))
    big = [t for t in model.terms if abs(t.coef) > 0.05]
    assert {k for t in big for k in t.knobs} == {"knob_a", "knob_b", "knob_c", "knob_d"}
    assert model.r2 > 0.99


@pytest.mark.parametrize("share, expected", [(0.15, "K^2"), (0.35, "K")])
def test_a_rare_two_level_knob_shows_up_as_its_square(share, expected):
    """K^2 = a + b K for a 0/1 knob; after standardising K, K^2 spreads more than K when
    K = 1 in fewer than ~15 % of the designs, and LASSO keeps the wider column."""
    n = 200
    k = (np.arange(n) < share * n).astype(float)
    other = np.arange(n) % 3
    knobs = pd.DataFrame({"knob_k": k, "knob_other": other})
    y = 5 * k + 0.5 * other
    model = lasso.fit_lasso(knobs, y)
    assert model.top(1)[0].name == expected


def test_bad_inputs_are_rejected():
    knobs, y = planted_space()
    with pytest.raises(ValueError, match="need >= 3 designs"):
        lasso.fit_lasso(knobs.iloc[:2], y[:2])
    with pytest.raises(ValueError, match="need >= 3 designs with differing"):
        lasso.fit_lasso(knobs, np.ones(len(y)))
    with pytest.raises(ValueError, match="non-finite"):
        lasso.fit_lasso(knobs, np.where(np.arange(len(y)) == 3, np.nan, y))
    with pytest.raises(ValueError, match=r"knob values missing in \['knob_a'\]"):
        lasso.fit_lasso(knobs.assign(knob_a=knobs.knob_a.where(knobs.index != 5)), y)
    with pytest.raises(ValueError, match="no knob varies"):
        lasso.fit_lasso(knobs[["knob_e"]], y)
    with pytest.raises(ValueError, match="unknown standardise"):
        lasso.fit_lasso(knobs, y, lasso.LassoRecipe(standardise="sideways"))


def test_term_names_use_the_paper_display_names():
    assert lasso.term_name(("knob_xyz_loop", "knob_xyz_loop")) == "XyzLoop^2"
    assert lasso.term_name(("knob_cache_voxels", "knob_xyz_loop_flat")) == "CacheVoxels·XyzLoopFlat"
    assert lasso.term_name(("knob_use_wi",)) == "UseWI"


def test_models_of_the_seed_data_use_only_usable_rows(shared_data):
    from knobfusion.analysis.results_io import read_results_csv
    path = shared_data / "seed_dse" / "de1" / "16.1" / "fr1_room_100" / "icp_fpga.csv"
    table = read_results_csv(path)
    table.loc[:9, "status"] = "run_failed"
    model = lasso.throughput_model(table, "icp")
    assert model.target == "throughput (1/Tracking1)" and model.n_designs == 114
    ate = lasso.metric_model(table, "icp", "logic")
    assert ate.n_designs == 114 and ate.target == "logic"
