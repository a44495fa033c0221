"""A DSE run killed mid-way and started again measures every planned design exactly once:
nothing lost, nothing repeated, in the results table, the claims and the Optuna study."""
import signal

import optuna

from dse_util import SPACES, TINY_INPUT, done_count, run_dse, sql, start_dse, wait_for
from knobfusion.dse import sampling
from knobfusion.dse.space import design_hash, load_space
from knobfusion.analysis.results_io import read_results_csv


def planned_hashes(space_file, n, seed):
    s = load_space(space_file)
    return {design_hash(s.canonical(d)) for d in sampling.plan(s, "lhs", n, seed)}


def check_exactly_once(db, study, expected_hashes):
    rows = sql(db, 'SELECT "ID_x" FROM results WHERE study = ?', study)
    ids = [r[0] for r in rows]
    assert len(ids) == len(set(ids)) == len(expected_hashes)
    assert set(ids) == expected_hashes
    states = sql(db, "SELECT state, COUNT(*) FROM dse_claims WHERE study = ? GROUP BY state", study)
    assert states == [("done", len(expected_hashes))]
    trials = optuna.load_study(study_name=study, storage=f"sqlite:///{db}").get_trials()
    complete = [t for t in trials if t.state == optuna.trial.TrialState.COMPLETE]
    assert not [t for t in trials if t.state == optuna.trial.TrialState.RUNNING]
    hashes = [t.user_attrs["design_hash"] for t in complete]
    assert len(hashes) == len(set(hashes)) == len(expected_hashes)


def test_killed_and_resumed_run_loses_and_repeats_no_design(tmp_path):
    db, space = tmp_path / "dse.sqlite", SPACES / "raycasting_cpu.json"
    args = ("run", "--db", db, "--study", "resume", "--space", space, "--method", "lhs",
            "-n", 14, "--seed", 7, "--fake", "0.3", "--worker", "w", "--no-progress",
            "--csv", tmp_path / "dse.csv")
    proc = start_dse(*args)
    wait_for(lambda: done_count(db, "resume") >= 4, 120, "4 designs", proc)
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    before = done_count(db, "resume")
    assert 4 <= before < 14  # really interrupted
    resumed = run_dse(*args)
    assert resumed.returncode == 0, resumed.stderr
    assert f"measured {14 - before} designs" in resumed.stdout
    check_exactly_once(db, "resume", planned_hashes(space, 14, 7))
    assert len(read_results_csv(tmp_path / "dse.csv")) == 14
    again = run_dse(*args)  # a finished study measures nothing more
    assert again.returncode == 0 and "measured 0 designs" in again.stdout


def test_killed_real_run_resumes_the_design_it_was_measuring(tmp_path, kf_binary):
    db, space = tmp_path / "dse.sqlite", SPACES / "raycasting_cpu.json"
    s = load_space(space)
    designs = [tuple(int(v) for v in s.valid_values[i]) for i in (0, 40, 95)]
    listing = tmp_path / "designs.txt"
    listing.write_text("".join(s.canonical(d) + "\n" for d in designs))
    args = ("run", "--db", db, "--study", "real", "--space", space, "--method", "list",
            "--designs", listing, "--binary", kf_binary, "--input", TINY_INPUT, "--frames", 5,
            "--worker", "w", "--no-progress", "--warm-cache")
    proc = start_dse(*args)
    running = "SELECT design_hash FROM dse_claims WHERE state = 'running'"
    wait_for(lambda: done_count(db, "real") >= 1 and sql(db, running), 180, "a second design",
             proc)
    killed_in = sql(db, running)[0][0]
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    resumed = run_dse(*args)
    assert resumed.returncode == 0, resumed.stderr
    expected = {design_hash(s.canonical(d)) for d in designs}
    check_exactly_once(db, "real", expected)
    rows = dict(sql(db, 'SELECT "ID_x", status FROM results'))
    assert rows[killed_in] == "ok" and set(rows.values()) == {"ok"}
    assert sql(db, "SELECT MIN(kernel_ms_median), MIN(frames) FROM results")[0][1] == 5


def test_another_worker_takes_over_a_dead_workers_stale_claim(tmp_path):
    db, space = tmp_path / "dse.sqlite", SPACES / "raycasting_cpu.json"
    common = ("run", "--db", db, "--study", "stale", "--space", space, "--method", "lhs",
              "-n", 8, "--seed", 3, "--no-progress")
    proc = start_dse(*common, "--fake", "2", "--worker", "dead")
    running = "SELECT design_hash FROM dse_claims WHERE state = 'running' AND worker = 'dead'"
    orphan = wait_for(lambda: sql(db, running), 120, "a running claim", proc)[0][0]
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    other = run_dse(*common, "--fake", "0", "--worker", "alive")  # heartbeat is fresh: kept
    assert other.returncode == 0, other.stderr
    assert sql(db, "SELECT worker, state FROM dse_claims WHERE design_hash = ?", orphan) == [
        ("dead", "running")]
    taken = run_dse(*common, "--fake", "0", "--worker", "alive", "--reclaim-stale", 0)
    assert taken.returncode == 0 and "measured 1 designs" in taken.stdout, taken.stderr
    check_exactly_once(db, "stale", planned_hashes(space, 8, 3))


def test_killed_and_resumed_nsga2_search_keeps_its_budget_without_repeats(tmp_path):
    db = tmp_path / "dse.sqlite"
    args = ("run", "--db", db, "--study", "ga", "--space", SPACES / "icp_cpu.json", "--method",
            "nsga2", "-n", 10, "--fake", "0.3", "--worker", "w", "--no-progress")
    proc = start_dse(*args)
    wait_for(lambda: done_count(db, "ga") >= 3, 120, "3 designs", proc)
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    resumed = run_dse(*args)
    assert resumed.returncode == 0, resumed.stderr
    measured = sql(db, "SELECT \"ID_x\" FROM results WHERE study = 'ga' AND status = 'ok'")
    assert len(measured) == len(set(measured)) == 10
    assert sql(db, "SELECT COUNT(*) FROM dse_claims WHERE study = 'ga' AND state = 'running'") \
        == [(0,)]
    trials = optuna.load_study(study_name="ga", storage=f"sqlite:///{db}").get_trials()
    assert not [t for t in trials if t.state == optuna.trial.TrialState.RUNNING]
