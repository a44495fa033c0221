"""Design spaces of studies (dse/spaces/*.json): a kernel's knob space (from the binary, which
reads the kernel's knob space file) restricted to a study's value lists, plus what the paper's
space adds, and what the study is for (its target).

A rule reads "when every knob in `when` takes one of the listed values, every knob in
`require` must take one of its listed values"; a kernel rule is several such clauses. That is
enough for every rule of docs/knobs.md and of the binary (a rule is a set of forbidden partial
assignments), and evaluates over a whole enumeration at once with numpy.

A knob with one value is held fixed (FPGA-only knobs on a CPU, say). A paper knob
(binary = False) exists only in the paper's space (e.g. its ICP PipeDepth) and is not passed to
the binary. The design's canonical string is what `knobfusion knobs validate` prints,
"kernel:knob=label,..." over the binary knobs in the binary's order, and its hash is the
binary's FNV-1a 64 of that string; paper-only knobs are appended after a ';'.
"""
from __future__ import annotations

import dataclasses
import json
from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path

import numpy as np

from ..analysis import results_schema as rs
from .kernel_spaces import KernelSpaceError, kernel_space

# The binary's kernel names (knobfusion knobs list) per results_schema kernel.
BINARY_KERNEL = {"depth_fusion": "fusion", "raycasting": "raycast", "combined": "combined",
                 "icp": "icp", "baseline": ""}
MAX_ENUMERATION = 5_000_000  # combinations a space may have to be enumerated in memory


class SpaceError(ValueError):
    """A space file that cannot be used; names the file and the field."""

    def __init__(self, path, what: str):
        super().__init__(f"{path}: {what}")


@dataclass(frozen=True)
class Knob:
    name: str
    values: tuple[int, ...]
    labels: tuple[str, ...] = ()
    paper_name: str = ""
    csv_column: str = ""
    binary: bool = True
    help: str = ""

    @property
    def column(self) -> str:
        """Its results column: the paper's CSV column where it has one."""
        return self.csv_column or rs.KNOB_PREFIX + self.name

    def text(self, value: int) -> str:
        i = self.values.index(value)
        return self.labels[i] if i < len(self.labels) else str(value)

    def parse(self, text) -> int:
        if isinstance(text, (int, np.integer)) and int(text) in self.values:
            return int(text)
        if isinstance(text, str):
            if text in self.labels:
                return self.values[self.labels.index(text)]
            if text.lstrip("-").isdigit() and int(text) in self.values:
                return int(text)
        allowed = ", ".join(self.text(v) for v in self.values)
        raise ValueError(f"knob {self.name}: {text!r} is not one of {allowed}")


@dataclass(frozen=True)
class Rule:
    id: str
    text: str
    when: dict[str, tuple[int, ...]]
    require: dict[str, tuple[int, ...]]
    source: str = "ours"  # "ours": a rule of the binary; "paper": an extra one of its space
    never: bool = False  # a require no design meets (a parent's, on a knob the child fixed)

    def holds(self, columns: dict[str, np.ndarray]) -> np.ndarray:
        """Per design (rows of the value columns), whether the rule holds."""
        n = len(next(iter(columns.values())))
        applies = np.ones(n, dtype=bool)
        for name, vals in self.when.items():
            applies &= np.isin(columns[name], vals)
        met = np.full(n, not self.never)
        for name, vals in self.require.items():
            met &= np.isin(columns[name], vals)
        return ~applies | met


@dataclass
class DesignSpace:
    kernel: str  # a results_schema KERNELS key
    target: str
    knobs: list[Knob]
    rules: list[Rule]
    description: str = ""
    notes: list[str] = field(default_factory=list)
    expected: dict = field(default_factory=dict)  # {"combinations": n, "valid": m}
    name: str = ""  # the file's stem
    path: str = ""
    run_args: list[str] = field(default_factory=list)  # more `knobfusion run` flags, every design

    @property
    def binary_kernel(self) -> str:
        return BINARY_KERNEL[self.kernel]

    def knob(self, name: str) -> Knob:
        for k in self.knobs:
            if k.name == name:
                return k
        raise KeyError(f"space {self.name} has no knob '{name}'")

    @property
    def varying(self) -> list[Knob]:
        return [k for k in self.knobs if len(k.values) > 1]

    @property
    def combinations(self) -> int:
        return int(np.prod([len(k.values) for k in self.knobs], dtype=np.int64))

    def valid_mask(self, values: np.ndarray) -> np.ndarray:
        """values: (n, len(knobs)) array of knob values in knob order."""
        cols = {k.name: values[:, i] for i, k in enumerate(self.knobs)}
        ok = np.ones(len(values), dtype=bool)
        for r in self.rules:
            ok &= r.holds(cols)
        return ok

    def all_values(self) -> np.ndarray:
        """Every combination, in product order (the last knob varies fastest)."""
        if self.combinations > MAX_ENUMERATION:
            raise ValueError(f"space {self.name}: {self.combinations} combinations are too many "
                             f"to enumerate (limit {MAX_ENUMERATION})")
        grids = np.meshgrid(*[np.array(k.values, dtype=np.int32) for k in self.knobs],
                            indexing="ij")
        return np.stack([g.ravel() for g in grids], axis=1)

    @cached_property
    def valid_values(self) -> np.ndarray:
        """Every valid design as an (n, len(knobs)) array, in product order."""
        every = self.all_values()
        return every[self.valid_mask(every)]

    def broken_rule(self, design: tuple[int, ...]) -> Rule | None:
        cols = {k.name: np.array([v]) for k, v in zip(self.knobs, design)}
        return next((r for r in self.rules if not r.holds(cols)[0]), None)

    def canonical(self, design: tuple[int, ...]) -> str:
        """The binary's canonical string of the design (see the module docstring)."""
        if not self.binary_kernel:  # the run flags tell the CPU baselines apart
            args = f";args={' '.join(self.run_args)}" if self.run_args else ""
            return f"{self.kernel}:" + ",".join(f"{k.name}={k.text(v)}"
                                                  for k, v in zip(self.knobs, design)) + args
        ours = [f"{k.name}={k.text(v)}" for k, v in zip(self.knobs, design) if k.binary]
        extra = [f"{k.name}={k.text(v)}" for k, v in zip(self.knobs, design) if not k.binary]
        return f"{self.binary_kernel}:" + ",".join(ours) + (";" + ",".join(extra) if extra else "")

    def binary_knobs(self, design: tuple[int, ...]) -> str:
        """The value of --knobs-<kernel> for the binary: "knob=label,..."."""
        return ",".join(f"{k.name}={k.text(v)}" for k, v in zip(self.knobs, design) if k.binary)

    def parse_design(self, text: str) -> tuple[int, ...]:
        """Inverse of canonical(); unnamed knobs must have a single value."""
        body = text.split(":", 1)[1] if ":" in text.split(",", 1)[0] else text
        body = body.split(";args=", 1)[0]
        given = {}
        for part in filter(None, body.replace(";", ",").split(",")):
            name, _, value = part.partition("=")
            given[name.strip()] = self.knob(name.strip()).parse(value.strip())
        out = []
        for k in self.knobs:
            if k.name in given:
                out.append(given[k.name])
            elif len(k.values) == 1:
                out.append(k.values[0])
            else:
                raise ValueError(f"space {self.name}: design '{text}' leaves {k.name} unset")
        return tuple(out)

    def knob_columns(self, design: tuple[int, ...]) -> dict[str, float]:
        """The design's knob_* result columns (values, as the paper's CSVs code them)."""
        return {k.column: float(v) for k, v in zip(self.knobs, design)}


def design_hash(canonical: str) -> str:
    """FNV-1a 64 of the canonical string, as the binary's KnobSet::hash_hex()."""
    h = 14695981039346656037
    for byte in canonical.encode():
        h = ((h ^ byte) * 1099511628211) & 0xFFFFFFFFFFFFFFFF
    return f"{h:016x}"


def _values_of(knob: Knob, given, path, where: str) -> tuple[int, ...]:
    if not isinstance(given, list) or not given:
        raise SpaceError(path, f"{where}: {knob.name} needs a non-empty list of values")
    try:
        return tuple(knob.parse(v) for v in given)
    except ValueError as e:
        raise SpaceError(path, f"{where}: {e}") from None


def _knob(k: dict, path, where: str, binary: bool) -> Knob:
    try:
        knob = Knob(name=k["name"], values=tuple(int(v) for v in k["values"]),
                    labels=tuple(k.get("labels", ())), paper_name=k.get("paper_name", ""),
                    csv_column=k.get("csv_column", ""), binary=binary, help=k.get("help", ""))
    except (KeyError, TypeError, ValueError) as e:
        raise SpaceError(path, f"{where}: needs name and integer values ({e})") from None
    if not knob.values or len(set(knob.values)) != len(knob.values):
        raise SpaceError(path, f"{where} ({knob.name}): values must be distinct, non-empty")
    return knob


def _study_rules(specs, by_name: dict[str, Knob], path, field: str) -> list[Rule]:
    """The study file's own rules (the paper's extra restrictions): "when"/"require" maps."""
    rules = []
    for i, r in enumerate(specs):
        where = f"{field}[{i}] ({r.get('id', '?')})"
        parts = {}
        for part in ("when", "require"):
            spec = r.get(part)
            if not isinstance(spec, dict) or not spec:
                raise SpaceError(path, f"{where}: '{part}' must map knobs to value lists")
            unknown = sorted(set(spec) - set(by_name))
            if unknown:
                raise SpaceError(path, f"{where}: unknown knobs {unknown}")
            parts[part] = {n: _values_of(by_name[n], v, path, where) for n, v in spec.items()}
        rules.append(Rule(id=str(r.get("id", f"P{i + 1}")), text=r.get("text", ""),
                          when=parts["when"], require=parts["require"], source="paper"))
    return rules


def _kernel_rules(kernel_space: dict) -> list[Rule]:
    """The binary's rules, one Rule per clause of a rule's all_of (a rule holds when all do)."""
    return [Rule(id=r["id"], text=r["text"],
                 when={n: tuple(v) for n, v in c["when"].items()},
                 require={n: tuple(v) for n, v in c["require"].items()}, never=c["never"])
            for r in kernel_space.get("rules", []) for c in r["all_of"]]


def _kernel_knobs(doc: dict, kernel_space: dict, path) -> list[Knob]:
    """The kernel's knobs in the binary's order, each restricted to the study's value list."""
    knobs = [_knob(k, path, f"the binary's knob {k.get('name')}", True)
             for k in kernel_space["knobs"]]
    subsets = doc.get("values", {})
    if not isinstance(subsets, dict):
        raise SpaceError(path, "'values' must map knob names to value lists")
    names = {k.name for k in knobs}
    unknown = sorted(set(subsets) - names)
    if unknown:
        raise SpaceError(path, f"values: {unknown} are not knobs of the {kernel_space['kernel']} "
                               f"kernel (its knobs: {', '.join(k.name for k in knobs)})")
    return [_restricted(k, _values_of(k, subsets[k.name], path, "values"))
            if k.name in subsets else k for k in knobs]


def _restricted(knob: Knob, values: tuple[int, ...]) -> Knob:
    labels = tuple(knob.labels[knob.values.index(v)] for v in values) if knob.labels else ()
    return dataclasses.replace(knob, values=values, labels=labels)


def load_space(path, binary: str | None = None) -> DesignSpace:
    """A study's space file. For a kernel, its knobs and rules are the binary's
    (`knobfusion knobs list <kernel> --json`, from the knob space files); the study file adds a
    value subset per knob ("values"), the paper's CSV columns that are not knobs of ours
    ("paper_knobs") and the paper's extra restrictions ("paper_rules"). The CPU baselines,
    which no kernel has, list their own "knobs" (run indices)."""
    path = Path(path)
    try:
        doc = json.loads(path.read_text())
    except (OSError, json.JSONDecodeError) as e:
        raise SpaceError(path, f"cannot read the space file: {e}") from None
    for key in ("kernel", "target"):
        if key not in doc:
            raise SpaceError(path, f"missing field '{key}'")
    if doc["kernel"] not in BINARY_KERNEL:
        raise SpaceError(path, f"kernel '{doc['kernel']}' is not one of {list(BINARY_KERNEL)}")
    binary_kernel = BINARY_KERNEL[doc["kernel"]]
    if binary_kernel:
        for key in ("knobs", "rules"):
            if key in doc:
                raise SpaceError(path, f"'{key}' is the kernel space file's (the binary's); a "
                                       "study file gives 'values', 'paper_knobs', 'paper_rules'")
        try:
            exported = kernel_space(binary_kernel, binary)
        except KernelSpaceError as e:
            raise SpaceError(path, str(e)) from None
        knobs = _kernel_knobs(doc, exported, path)
        knobs += [_knob(k, path, f"paper_knobs[{i}]", False)
                  for i, k in enumerate(doc.get("paper_knobs", []))]
        rules = _kernel_rules(exported)
    else:
        if "knobs" not in doc:
            raise SpaceError(path, "missing field 'knobs'")
        knobs = [_knob(k, path, f"knobs[{i}]", False) for i, k in enumerate(doc["knobs"])]
        rules = []
    by_name = {k.name: k for k in knobs}
    if len(by_name) != len(knobs):
        raise SpaceError(path, "knob names must be unique")
    rules += _study_rules(doc.get("paper_rules", []), by_name, path, "paper_rules")
    return DesignSpace(kernel=doc["kernel"], target=doc["target"], knobs=knobs, rules=rules,
                       description=doc.get("description", ""), notes=list(doc.get("notes", [])),
                       expected=dict(doc.get("expected", {})), name=path.stem, path=str(path),
                       run_args=[str(a) for a in doc.get("run_args", [])])
