"""The Optuna side of a DSE: one multi-objective study per DSE study, in the same database as
the results (Optuna's RDBStorage: SQLite locally, PostgreSQL for several workers).

Objectives: maximise the kernel's throughput (1000 / kernel_ms_median, Hz; kernel_ms, the
mean, for ICP), minimise ATE (m)
and minimise a resource figure (default cl_binary_bytes: on PoCL the per-work-item private
memory a kernel reports is one constant, 1024 bytes, so the program's binary size is the figure
that follows the knobs, as FPGA logic does in the paper). Parameters are named
"<kernel>.<knob>" so that several spaces can share one study.

Planned designs (full / random / LHS) enter the study after they are measured, as finished
trials (add_trial); the samplers (NSGA-II, TPE) ask for a trial, and the design it names is
measured unless the claim table says it is someone's already.
"""
from __future__ import annotations

import datetime
import math
import warnings

import optuna

from ..analysis import results_schema as rs
from .space import DesignSpace
from .store import optuna_url

SAMPLERS = ("nsga2", "tpe")
DIRECTIONS = ("maximize", "minimize", "minimize")
DEFAULT_RESOURCE = "cl_binary_bytes"


def open_study(store_url: str, name: str, sampler: str | None, seed: int, resource: str):
    optuna.logging.set_verbosity(optuna.logging.WARNING)
    with warnings.catch_warnings():  # multivariate/group TPE are "experimental" in Optuna 3-5
        warnings.simplefilter("ignore", optuna.exceptions.ExperimentalWarning)
        if sampler == "nsga2":
            s = optuna.samplers.NSGAIISampler(seed=seed)
        elif sampler == "tpe":
            # group: the knobs a design has depend on each other through the rules
            s = optuna.samplers.TPESampler(seed=seed, multivariate=True, group=True)
        else:
            s = optuna.samplers.RandomSampler(seed=seed)  # unused by planned studies
    storage = optuna.storages.RDBStorage(optuna_url(store_url),
                                         engine_kwargs=_engine_kwargs(store_url))
    study = optuna.create_study(study_name=name, storage=storage, sampler=s,
                                directions=list(DIRECTIONS), load_if_exists=True)
    if not study.metric_names:
        with warnings.catch_warnings():  # set_metric_names is "experimental" in Optuna 3-5
            warnings.simplefilter("ignore", optuna.exceptions.ExperimentalWarning)
            study.set_metric_names(["throughput_hz", "ate_m", resource])
    return study


def _engine_kwargs(url: str) -> dict:
    if url.startswith("postgres"):
        return {"pool_pre_ping": True}
    return {"connect_args": {"timeout": 120}}


def param_name(space: DesignSpace, knob) -> str:
    return f"{space.kernel}.{knob.name}"


def distributions(space: DesignSpace) -> dict:
    return {param_name(space, k): optuna.distributions.CategoricalDistribution(list(k.values))
            for k in space.varying}


def params_of(space: DesignSpace, design) -> dict:
    return {param_name(space, k): v for k, v in zip(space.knobs, design) if len(k.values) > 1}


def suggest(trial, space: DesignSpace) -> tuple[int, ...]:
    return tuple(trial.suggest_categorical(param_name(space, k), list(k.values))
                 if len(k.values) > 1 else k.values[0] for k in space.knobs)


def kernel_time_ms(row) -> float:
    """The median kernel time per frame, or the mean where there is no median (ICP)."""
    median = row.get("kernel_ms_median")
    if median is None or (isinstance(median, float) and math.isnan(median)):
        return float(row["kernel_ms"])
    return float(median)


def objective_values(row: dict, resource: str) -> list[float] | None:
    """The three objectives of a finished row, or None when it failed or lacks one."""
    if row.get("status") != rs.STATUS_OK:
        return None
    try:
        values = [1000.0 / kernel_time_ms(row), float(row["ate"]), float(row[resource])]
    except (KeyError, TypeError, ValueError, ZeroDivisionError):
        return None
    return values if all(math.isfinite(v) for v in values) else None


def record(study, space: DesignSpace, design, row: dict, resource: str, trial=None) -> None:
    """Tells the study about a measured design: closes `trial`, or adds a finished one."""
    values = objective_values(row, resource)
    state = optuna.trial.TrialState.COMPLETE if values else optuna.trial.TrialState.FAIL
    attrs = {"design": row.get("design"), "design_hash": row.get("ID_x"),
             "status": row.get("status"), "worker": row.get("worker")}
    if trial is not None:
        for k, v in attrs.items():
            trial.set_user_attr(k, v)
        study.tell(trial, values if values else None, state=state)
        return
    study.add_trial(optuna.trial.create_trial(
        params=params_of(space, design), distributions=distributions(space),
        values=values, state=state, user_attrs=attrs))


def told_hashes(study) -> set[str]:
    return {t.user_attrs.get("design_hash") for t in study.get_trials(deepcopy=False)}


# A trial gets its worker's name just after `ask`; one still without it after this long was
# left by a worker killed in between (a live worker names its trial within milliseconds).
ORPHAN_AFTER_S = 60.0


def fail_running_trials(study, worker: str, single_process: bool) -> int:
    """Trials this worker left RUNNING when it was killed: failed, their designs re-run. So are
    RUNNING trials that no worker named (killed between `ask` and naming it): at once when one
    worker process uses the study (SQLite), else after ORPHAN_AFTER_S."""
    now = datetime.datetime.now()
    n = 0
    for t in study.get_trials(deepcopy=False, states=(optuna.trial.TrialState.RUNNING,)):
        owner = t.user_attrs.get("worker")
        orphan = owner is None and (single_process or t.datetime_start is None or
                                    (now - t.datetime_start).total_seconds() > ORPHAN_AFTER_S)
        if owner == worker or orphan:
            study.tell(t.number, state=optuna.trial.TrialState.FAIL)
            n += 1
    return n
