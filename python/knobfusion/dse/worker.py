"""One DSE worker: takes designs, claims each in the store before measuring it, writes its row
and tells the Optuna study. Any number of workers may run the same study at once (on one
machine or many, each on its own device) and a killed worker resumes where it stopped:

1. recovery: its Optuna trials left RUNNING are failed; the designs it had claimed but not
   finished are measured now (with reclaim_stale_s, so are other workers' whose heartbeat
   stopped); finished designs the study was not told about are added to it;
2. planned methods (full, random, lhs): every worker computes the same plan (deterministic
   for the seed) and walks it, claiming each design; a design someone claimed is skipped, so
   together the workers measure each planned design exactly once and finish the plan;
3. samplers (nsga2, tpe): ask the study for a design; invalid proposals are recorded as
   invalid and repaired to the nearest valid design, which is enqueued; a proposal the claim
   table knows is answered from the table, never re-measured; `budget` claims end the study.
"""
from __future__ import annotations

import datetime
import socket
import zlib
from dataclasses import dataclass, field
from pathlib import Path

import optuna
from tqdm import tqdm

from ..analysis import results_schema as rs
from . import sampling, study as optuna_study
from .export import export_csv
from .space import DesignSpace, design_hash
from .store import is_postgres

PLANNED = sampling.METHODS + ("list",)  # list: exactly the designs given (--designs)


@dataclass
class WorkerConfig:
    store_url: str
    study: str
    spaces: list[DesignSpace]
    method: str = "lhs"
    n: int | None = None  # designs per space (planned) or in all (samplers); None: all valid
    seed: int = 1
    worker: str = field(default_factory=lambda: f"{socket.gethostname()}")
    device_label: str = ""
    benchmark_label: str = ""
    resource: str = optuna_study.DEFAULT_RESOURCE
    reclaim_stale_s: float | None = None
    csv_out: Path | None = None
    progress: bool = True
    designs: list[str] = field(default_factory=list)  # for method "list": canonical strings


class Worker:
    def __init__(self, config: WorkerConfig, store, evaluator):
        self.c, self.store, self.evaluator = config, store, evaluator
        self.spaces = {s.name: s for s in config.spaces}
        if config.method not in PLANNED + optuna_study.SAMPLERS:
            raise ValueError(f"unknown method '{config.method}'")
        if config.method in optuna_study.SAMPLERS and len(config.spaces) != 1:
            raise ValueError(f"--method {config.method} searches one space at a time")
        store.ensure_tables({k.column for s in config.spaces for k in s.knobs})
        sampler = config.method if config.method in optuna_study.SAMPLERS else None
        # Workers of one study sample with different seeds, or they would propose alike.
        seed = config.seed + zlib.crc32(config.worker.encode()) % 100_000
        with store.exclusive("optuna-schema"):
            self.study = optuna_study.open_study(config.store_url, config.study, sampler, seed,
                                                 config.resource)
        self.measured = 0
        self.bar = None

    # -- one design ----------------------------------------------------------------------
    def _row(self, space: DesignSpace, design, measured: dict) -> dict:
        canonical = space.canonical(design)
        row = {"ID_x": design_hash(canonical), "kernel": space.kernel,
               "device": self.c.device_label, "benchmark": self.c.benchmark_label,
               "timestamp": datetime.datetime.now(datetime.timezone.utc).isoformat(
                   timespec="seconds"),
               "study": self.c.study, "space": space.name, "design": canonical,
               "worker": self.c.worker}
        row.update(space.knob_columns(design))
        row.update({k: v for k, v in measured.items() if k in rs.COLUMN_BY_NAME})
        return row

    def _measure(self, space: DesignSpace, design, trial=None) -> dict:
        h = design_hash(space.canonical(design))
        measured = self.evaluator.evaluate(
            space, design, heartbeat=lambda: self.store.heartbeat(self.c.study, h, self.c.worker))
        row = self._row(space, design, measured)
        self.store.finish(self.c.study, h, self.c.worker, row)
        self._tell(space, design, row, trial)
        self.measured += 1
        self._progress()
        return row

    def _tell(self, space, design, row, trial=None) -> None:
        if space.kernel != "baseline":  # CPU baseline runs are no designs of the study
            optuna_study.record(self.study, space, design, row, self.c.resource, trial)
        self.store.mark_told(self.c.study, row["ID_x"])
        if self.c.csv_out:
            export_csv(self.store, self.c.csv_out)

    def _claim(self, space, design, budget=None) -> str:
        canonical = space.canonical(design)
        return self.store.claim(self.c.study, design_hash(canonical), space.kernel, canonical,
                                space.name, self.c.worker, budget)

    # -- the loop ------------------------------------------------------------------------
    def recover(self) -> None:
        optuna_study.fail_running_trials(self.study, self.c.worker,
                                         single_process=not is_postgres(self.c.store_url))
        told = None
        for h in self.store.untold(self.c.study, self.c.worker):
            told = optuna_study.told_hashes(self.study) if told is None else told
            row = self.store.result(self.c.study, h)
            space = self.spaces.get(row["space"]) if row else None
            if row and space and h not in told:
                self._tell(space, space.parse_design(row["design"]), row)
            else:
                self.store.mark_told(self.c.study, h)
        for claim in self.store.unfinished(self.c.study, self.c.worker, self.c.reclaim_stale_s):
            space = self.spaces.get(claim["space"])
            if space is None:
                raise ValueError(f"study {self.c.study}: claim of design {claim['design']} is "
                                 f"from space '{claim['space']}', which this run does not load")
            self._measure(space, space.parse_design(claim["design"]))

    def plan(self) -> list[tuple[DesignSpace, tuple]]:
        if self.c.method == "list":
            return [self._listed(text) for text in self.c.designs]
        plans = [[(s, d) for d in sampling.plan(s, self.c.method, self.c.n, self.c.seed)]
                 for s in self.c.spaces]
        return sampling.interleave(plans)

    def _listed(self, text: str) -> tuple[DesignSpace, tuple]:
        return listed_design(self.c.spaces, text)

    def run(self) -> int:
        """Measures designs until the study is finished; returns how many this worker did."""
        total = len(self.plan()) if self.c.method in PLANNED else self.c.n
        if self.c.progress:
            self.bar = tqdm(total=total, desc=f"dse {self.c.study}", unit="design",
                            initial=self._done(), dynamic_ncols=True)
        self.recover()
        if self.c.method in PLANNED:
            self._run_plan()
        else:
            self._run_sampler()
        if self.bar is not None:
            self._progress()
            self.bar.close()
        return self.measured

    def _done(self) -> int:
        claims = self.store.claims(self.c.study)
        return int((claims["state"] == "done").sum()) if len(claims) else 0

    def _progress(self) -> None:
        if self.bar is not None:
            self.bar.n = self._done()
            self.bar.refresh()

    def _run_plan(self) -> None:
        for space, design in self.plan():
            if self._claim(space, design) == "claimed":
                self._measure(space, design)

    def _run_sampler(self) -> None:
        space = self.c.spaces[0]
        if not self.c.n:
            raise ValueError(f"--method {self.c.method} needs -n (the study's budget)")
        while self.store.count_claims(self.c.study, valid_only=True) < self.c.n:
            trial = self.study.ask()
            trial.set_user_attr("worker", self.c.worker)
            design = optuna_study.suggest(trial, space)
            if space.broken_rule(design) is not None:
                self._reject(space, design, trial)
                continue
            status = self._claim(space, design, budget=self.c.n)
            if status == "claimed":
                self._measure(space, design, trial)
            elif status == "taken":  # a repeat proposal: answered from the table
                row = self.store.result(self.c.study, design_hash(space.canonical(design)))
                values = optuna_study.objective_values(row or {}, self.c.resource)
                trial.set_user_attr("answered_from_table", True)
                if values:
                    self.study.tell(trial, values)
                else:  # failed, or still being measured by another worker
                    self.study.tell(trial, state=optuna.trial.TrialState.PRUNED)
            else:  # the budget filled up meanwhile
                self.study.tell(trial, state=optuna.trial.TrialState.PRUNED)
                break

    def _reject(self, space, design, trial) -> None:
        """An invalid proposal: its row says why; the nearest valid design is queued."""
        canonical = space.canonical(design)
        if self.store.claim(self.c.study, design_hash(canonical), space.kernel, canonical,
                            space.name, self.c.worker, rejected=True) == "claimed":
            row = self._row(space, design, self.evaluator.evaluate(space, design))
            self.store.finish(self.c.study, row["ID_x"], self.c.worker, row)
            self.store.mark_told(self.c.study, row["ID_x"])
        self.study.tell(trial, state=optuna.trial.TrialState.FAIL)
        repaired = sampling.nearest_valid(space, design, self.c.seed + trial.number)
        self.study.enqueue_trial(optuna_study.params_of(space, repaired), skip_if_exists=True)


def listed_design(spaces: list[DesignSpace], text: str) -> tuple[DesignSpace, tuple]:
    """The space and design of one line of a --designs file. Several spaces can be for one
    kernel (the CPU baselines with and without --combined): the design goes to the space whose
    canonical string it is, extra run arguments (";args=...") included, so that no listed design
    turns into another space's one."""
    prefix = text.split(":", 1)[0]
    candidates = [s for s in spaces if prefix in (s.binary_kernel, s.kernel)]
    if not candidates:
        raise ValueError(f"design '{text}': no loaded space is for kernel '{prefix}'")
    wanted_args = text.split(";args=", 1)[1] if ";args=" in text else ""
    for space in candidates:
        if " ".join(space.run_args) == wanted_args:
            return space, space.parse_design(text)
    raise ValueError(f"design '{text}': no loaded space for kernel '{prefix}' runs with "
                     f"arguments '{wanted_args}' (loaded: "
                     + ", ".join(repr(" ".join(s.run_args)) for s in candidates) + ")")
