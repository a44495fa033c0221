"""Our LASSO on the paper's DE1 fr1/room data against its Table III (docs/paper_validation).

The thresholds are what the default recipe achieves (measured, see the README there): the
paper's top term is ours for every kernel, and of its top 5 terms, 4 (Depth Fusion), 3 (Ray
Casting), 4 (ICP) and 3 (Combined) are in our top 5 as the same term. Counting K and K^2 of a
two-level knob as one term: 5, 3, 4, 4.
"""
import pytest

from knobfusion.analysis import lasso
from knobfusion.analysis.paper_table3 import (PAPER_TABLE3, compare, equivalent_key, term_key)
from knobfusion.analysis.results_io import load_results

MEASURED = {"depth_fusion": (4, 5), "raycasting": (3, 3), "icp": (4, 4), "combined": (3, 4)}


@pytest.fixture
def room(shared_data):
    return load_results([shared_data / "seed_dse" / "de1" / "16.1" / "fr1_room_100"]).table


@pytest.mark.parametrize("kernel", list(PAPER_TABLE3))
def test_table3_agreement(room, kernel):
    model = lasso.throughput_model(room, kernel)
    c = compare(model, kernel, room)
    strict, equivalent = MEASURED[kernel]
    assert c.top1_strict, [t.name for t in c.ours]
    assert c.strict >= strict and c.equivalent >= equivalent
    assert all(t.coef != 0 for t in c.ours)
    # The paper's top coefficient has the same sign and is within 20 % of ours.
    assert c.ours[0].coef == pytest.approx(c.paper[0][1], rel=0.2)


def test_min_mse_is_of_the_paper_order(room):
    for kernel in ("raycasting", "icp"):
        model = lasso.throughput_model(room, kernel)
        paper_mse = PAPER_TABLE3[kernel][0]
        assert paper_mse / 2 < model.min_mse < paper_mse * 2, kernel


def test_term_keys():
    assert term_key("IndexCache·UseWI") == term_key("UseWI·IndexCache")
    assert term_key("XyzLoop^2") == ("XyzLoop", "XyzLoop")
    assert equivalent_key(term_key("XyzLoop^2"), {"XyzLoop"}) == ("XyzLoop",)
    assert equivalent_key(term_key("Minmax^2"), {"XyzLoop"}) == ("Minmax", "Minmax")
