"""Scale-out: workers share one study through a PostgreSQL server (started here, on loopback,
in a temporary folder). They never measure a design twice and together finish the study."""
import multiprocessing
import random

import optuna
import psycopg2
import pytest

from dse_util import SPACES, start_dse
from knobfusion.dse import sampling
from knobfusion.dse.space import design_hash, load_space
from knobfusion.dse.store import open_store
from pg_server import PostgresServer


@pytest.fixture(scope="module")
def postgres():
    server = PostgresServer().start()
    yield server
    server.stop()


def query(url, sql, *params):
    with psycopg2.connect(url) as conn, conn.cursor() as cur:
        cur.execute(sql, params)
        return cur.fetchall()


def run_two_workers(url, study, *args):
    procs = [start_dse("run", "--db", url, "--study", study, "--worker", name, "--no-progress",
                       *args) for name in ("w1", "w2")]
    outs = [p.communicate(timeout=240) for p in procs]
    for p, (out, err) in zip(procs, outs):
        assert p.returncode == 0, err
    return outs


def check_no_design_twice(url, study):
    rows = query(url, 'SELECT "ID_x", worker FROM results WHERE study = %s', study)
    ids = [r[0] for r in rows]
    assert len(ids) == len(set(ids))
    claims = dict(query(url, "SELECT design_hash, worker FROM dse_claims WHERE study = %s", study))
    assert all(claims[i] == w for i, w in rows)  # each row measured by its design's claimant
    return rows


def test_two_workers_share_a_planned_study(postgres):
    space = SPACES / "depth_fusion_cpu.json"
    run_two_workers(postgres.url, "plan", "--space", space, "--method", "lhs", "-n", 24,
                    "--seed", 2, "--fake", "0.1")
    rows = check_no_design_twice(postgres.url, "plan")
    s = load_space(space)
    assert {r[0] for r in rows} == {design_hash(s.canonical(d))
                                    for d in sampling.plan(s, "lhs", 24, 2)}
    per_worker = {w: sum(1 for r in rows if r[1] == w) for w in ("w1", "w2")}
    assert min(per_worker.values()) > 0, per_worker  # both took part
    assert query(postgres.url, "SELECT DISTINCT state FROM dse_claims WHERE study = 'plan'") == [
        ("done",)]
    study = optuna.load_study(study_name="plan", storage=postgres.url.replace(
        "postgresql://", "postgresql+psycopg2://"))
    assert len(study.get_trials(states=(optuna.trial.TrialState.COMPLETE,))) == 24


def test_two_nsga2_workers_stop_at_the_budget_without_repeats(postgres):
    run_two_workers(postgres.url, "nsga", "--space", SPACES / "icp_cpu.json", "--method",
                    "nsga2", "-n", 12, "--fake", "0.1")
    rows = check_no_design_twice(postgres.url, "nsga")
    measured = query(postgres.url, "SELECT COUNT(*) FROM dse_claims WHERE study = 'nsga' AND "
                                   "state <> 'rejected'")[0][0]
    assert measured == 12
    ok = [r for r in query(postgres.url, "SELECT status FROM results WHERE study = 'nsga'")
          if r[0] == "ok"]
    assert len(ok) == 12 and len(rows) >= 12


def _claim_all(url, hashes, seed, out):
    store = open_store(url)
    order = list(hashes)
    random.Random(seed).shuffle(order)
    won = [h for h in order
           if store.claim("race", h, "icp", h, "space", f"p{seed}") == "claimed"]
    store.close()
    out.put(won)


def test_concurrent_claims_have_exactly_one_winner(postgres):
    store = open_store(postgres.url)
    store.ensure_tables([])
    store.close()
    hashes = [f"{i:016x}" for i in range(60)]
    out = multiprocessing.get_context("spawn").Queue()
    procs = [multiprocessing.get_context("spawn").Process(
        target=_claim_all, args=(postgres.url, hashes, seed, out)) for seed in range(4)]
    for p in procs:
        p.start()
    won = [out.get(timeout=120) for _ in procs]
    for p in procs:
        p.join(timeout=60)
    flat = [h for w in won for h in w]
    assert sorted(flat) == hashes  # every design claimed once, by exactly one process
