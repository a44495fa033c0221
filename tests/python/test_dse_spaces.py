"""dse/spaces/*.json: they parse, their counts are the paper's and the binary's, and the
plans drawn from them are valid, unique, deterministic and (LHS) stratified."""
import dataclasses
import json

import numpy as np
import pytest

from conftest import REPO
from knobfusion.dse import sampling
from knobfusion.dse.binary_check import check_space
from knobfusion.dse.space import SpaceError, design_hash, load_space

SPACES = REPO / "dse" / "spaces"
PAPER_COUNTS = {"depth_fusion_paper": (18432, 1368), "raycasting_paper": (384, 384),
                "combined_paper": (1536, 390), "icp_paper": (9216, 1536)}
# What our binary's rules alone leave of the paper's value lists (the files' notes say why).
OURS_ONLY = {"depth_fusion_paper": 1512, "raycasting_paper": 384, "combined_paper": 540,
             "icp_paper": 6144}


def space(name):
    return load_space(SPACES / f"{name}.json")


def test_every_space_file_parses_and_matches_its_expected_counts():
    files = sorted(SPACES.glob("*.json"))
    assert len(files) == 10
    for f in files:
        s = load_space(f)
        assert (s.combinations, len(s.valid_values)) == (
            s.expected["combinations"], s.expected["valid"]), f.name
        assert s.description and s.target


@pytest.mark.parametrize("name", sorted(PAPER_COUNTS))
def test_paper_spaces_have_the_published_counts(name):
    s = space(name)
    assert (s.combinations, len(s.valid_values)) == PAPER_COUNTS[name]
    ours = dataclasses.replace(s, rules=[r for r in s.rules if r.source == "ours"])
    every = s.all_values()
    assert ours.valid_mask(every).sum() == OURS_ONLY[name]


def test_paper_designs_of_the_published_csvs_are_valid(shared_data):
    import pandas as pd
    room = shared_data / "seed_dse" / "de1" / "16.1" / "fr1_room_100"
    for kernel in ("depth_fusion", "combined", "icp", "raycasting"):
        s = space(f"{kernel}_paper")
        csv = pd.read_csv(room / f"{kernel}_fpga.csv")
        designs = csv[[k.column for k in s.knobs if k.column in csv.columns]]
        assert designs.shape[1] == sum(k.column in csv.columns for k in s.knobs) >= 8
        for row in designs.itertuples(index=False):
            values = dict(zip(designs.columns, row))
            design = tuple(int(values.get(k.column, k.values[0])) for k in s.knobs)
            assert s.broken_rule(design) is None, (kernel, design)


@pytest.mark.parametrize("name", sorted(p.stem for p in SPACES.glob("*.json")))
def test_space_agrees_with_the_binary(kf_binary, name):
    assert check_space(space(name), str(kf_binary)) is None


def test_canonical_strings_round_trip_and_hash_like_the_binary():
    s = space("icp_paper")
    d = tuple(int(v) for v in s.valid_values[7])
    text = s.canonical(d)
    assert text.startswith("icp:point_interpolation=") and ";pipe_depth=2,compute_units=1" in text
    assert s.parse_design(text) == d
    assert design_hash("") == "cbf29ce484222325"  # FNV-1a 64 offset basis


def test_bad_space_files_name_the_field(tmp_path):
    good = json.loads((SPACES / "icp_paper.json").read_text())
    cases = [
        (lambda d: d.pop("kernel"), "missing field 'kernel'"),
        (lambda d: d.update(kernel="warp"), "kernel 'warp' is not one of"),
        (lambda d: d.update(knobs=[]), "'knobs' is the kernel space file's"),
        (lambda d: d.update(rules=[]), "'rules' is the kernel space file's"),
        (lambda d: d["values"].update(warp=[1]), "values: ['warp'] are not knobs of the icp"),
        (lambda d: d["values"].update(wg_size=[]), "wg_size needs a non-empty list of values"),
        (lambda d: d["values"].update(wg_size=[100]), "knob wg_size: 100 is not one of"),
        (lambda d: d["paper_knobs"][0].update(values=[]), "values must be distinct, non-empty"),
        (lambda d: d["paper_knobs"].append({"name": "use_wi", "values": [0]}),
         "knob names must be unique"),
        (lambda d: d["paper_rules"][0].update(when={"nope": [1]}),
         "paper_rules[0] (P1): unknown knobs ['nope']"),
        (lambda d: d["paper_rules"][0].update(when={"nabla_sumtype": ["sideways"]}),
         "'sideways' is not one of loop, unrolled, shift"),
        (lambda d: d["paper_rules"][0].pop("require"), "'require' must map knobs to value lists"),
    ]
    for i, (edit, message) in enumerate(cases):
        doc = json.loads(json.dumps(good))
        edit(doc)
        path = tmp_path / f"bad{i}.json"
        path.write_text(json.dumps(doc))
        with pytest.raises(SpaceError, match=None) as e:
            load_space(path)
        assert message in str(e.value) and str(path) in str(e.value)
    (tmp_path / "junk.json").write_text("{")
    with pytest.raises(SpaceError, match="cannot read the space file"):
        load_space(tmp_path / "junk.json")
    with pytest.raises(SpaceError, match="cannot run /no/such/knobfusion knobs list icp"):
        load_space(SPACES / "icp_paper.json", "/no/such/knobfusion")


def test_a_study_space_is_the_binarys_kernel_space_restricted(kf_binary):
    """Knobs, their order, metadata and rules come from the kernel's space file through the
    binary; the study file only narrows value lists and adds the paper's columns and rules."""
    import subprocess
    for name, kernel in (("depth_fusion_cpu", "fusion"), ("combined_paper", "combined"),
                         ("icp_paper", "icp")):
        exported = json.loads(subprocess.run([kf_binary, "knobs", "list", kernel, "--json"],
                                             capture_output=True, text=True,
                                             check=True).stdout)[0]
        s = space(name)
        ours = [k for k in s.knobs if k.binary]
        assert [k.name for k in ours] == [k["name"] for k in exported["knobs"]]
        for k, e in zip(ours, exported["knobs"]):
            assert set(k.values) <= set(e["values"]) and k.help == e["help"], k.name
            assert (k.paper_name, k.csv_column) == (e["paper_name"], e["csv_column"])
        assert {r.id for r in s.rules if r.source == "ours"} == {r["id"] for r in
                                                                 exported["rules"]}
    combined = space("combined_cpu")
    assert combined.knob("voxel_cache").column == "knob_voxel_cache"  # Fusion's, renamed
    assert {"F1", "F5", "C3"} <= {r.id for r in combined.rules}
    assert "F4" not in {r.id for r in combined.rules}  # replaced by C3


def test_a_rule_clause_marked_never_forbids_what_it_applies_to():
    from knobfusion.dse.space import Rule
    rule = Rule(id="X", text="", when={"a": (1,)}, require={}, never=True)
    assert rule.holds({"a": np.array([0, 1, 1])}).tolist() == [True, False, False]


def test_plans_are_valid_unique_and_deterministic():
    s = space("depth_fusion_cpu")
    for method in ("random", "lhs"):
        a = sampling.plan(s, method, 60, seed=3)
        assert len(a) == len(set(a)) == 60
        assert all(s.broken_rule(d) is None for d in a)
        assert a == sampling.plan(s, method, 60, seed=3) != sampling.plan(s, method, 60, seed=4)
    assert len(sampling.plan(space("raycasting_cpu"), "lhs", 500, 1)) == 192  # n > valid: all
    assert len(sampling.plan(s, "full", None, 1)) == 15264


def test_lhs_is_stratified_in_every_margin_of_an_unconstrained_space():
    s = space("raycasting_paper")  # no rules: LHS levels must be exact
    d = np.array(sampling.plan(s, "lhs", 36, seed=5))
    for i, k in enumerate(s.knobs):
        counts = np.array([(d[:, i] == v).sum() for v in k.values])
        assert counts.min() >= 36 // len(k.values) and counts.max() <= -(-36 // len(k.values))


def test_lhs_keeps_structural_knobs_stratified_under_rules():
    s = space("depth_fusion_cpu")
    d = np.array(sampling.plan(s, "lhs", 120, seed=1))
    xyz = [k.name for k in s.knobs].index("xyz_loop")
    branch = [k.name for k in s.knobs].index("branch_pos")
    # a knob no rule names keeps its exact strata but for the rare repeated point, which moves
    # to the nearest unused valid design
    assert 57 <= (d[:, branch] == 0).sum() <= 63
    assert 45 <= (d[:, xyz] == 1).sum() <= 75  # work-items kept although F4/P1 bind them


def test_interleave_spreads_every_plan_over_the_run():
    merged = sampling.interleave([list(range(8)), ["a", "b"], ["x"]])
    assert len(merged) == 11 and merged.index("a") < 4 and 4 <= merged.index("x") <= 7
    assert [m for m in merged if isinstance(m, int)] == list(range(8))


def test_knobfusion_dse_forwards_to_the_python_driver(kf_binary):
    import subprocess
    r = subprocess.run([kf_binary, "dse", "spaces", SPACES / "combined_paper.json"],
                       capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    assert r.stdout.startswith("combined_paper: combined, 1536 combinations, 390 valid")
    r = subprocess.run([kf_binary, "dse", "spaces", "/no/such/space.json"], capture_output=True,
                       text=True, timeout=120)
    assert r.returncode == 1 and "/no/such/space.json: cannot read the space file" in r.stderr
    r = subprocess.run([kf_binary, "dse", "--help"], capture_output=True, text=True, timeout=120)
    assert r.returncode == 0 and "run,spaces,plan,export,status" in r.stdout


def test_listed_designs_go_to_the_space_of_their_run_arguments():
    from knobfusion.dse.worker import listed_design

    plain, combined = space("baseline_cpu"), space("baseline_cpu_combined")
    spaces = [plain, combined]
    for text, expected in (("baseline:repeat=1", plain),
                           ("baseline:repeat=1;args=--combined", combined)):
        got, design = listed_design(spaces, text)
        assert got is expected
        assert got.canonical(design) == text
    with pytest.raises(ValueError, match="arguments '--combined'"):
        listed_design([plain], "baseline:repeat=1;args=--combined")
    with pytest.raises(ValueError, match="no loaded space is for kernel 'icp'"):
        listed_design(spaces, "icp:use_wi=1")
