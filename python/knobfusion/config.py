"""Settings of a pipeline: every setting of `knobfusion run`, under the names of report.json's
"settings" (nested sections: map, icp, raycast, preprocess, backend, ...)."""
from __future__ import annotations

import copy
import json
from pathlib import Path
from typing import Any, Mapping

from ._native import core

Intrinsics = core.Intrinsics


class Config:
    """A validated, complete set of settings.

    Config() has the defaults; Config({"icp": {"num_levels": 3}}) or
    Config.from_dict(...) / from_json(path) apply overrides onto them. Unknown keys, values of
    the wrong type and out-of-range values raise ValueError naming the key ("icp.num_levels").
    cfg["icp.num_levels"] reads one setting, cfg.replace({...}) returns a changed copy.
    """

    def __init__(self, overrides: Mapping[str, Any] | None = None):
        self._settings = json.loads(core.resolve_settings_json(json.dumps(dict(overrides or {}))))

    @classmethod
    def from_dict(cls, settings: Mapping[str, Any]) -> "Config":
        return cls(settings)

    @classmethod
    def from_json(cls, path_or_text: str | Path) -> "Config":
        """A JSON file (or JSON text), in the shape of `knobfusion run --config`."""
        text = str(path_or_text)
        if not text.lstrip().startswith("{"):
            try:
                text = Path(path_or_text).read_text()
            except OSError as e:
                raise ValueError(f"{path_or_text}: cannot read the config file ({e})") from None
        try:
            return cls(json.loads(text))
        except json.JSONDecodeError as e:
            raise ValueError(f"{path_or_text}: not valid JSON ({e})") from None

    def to_dict(self) -> dict:
        return copy.deepcopy(self._settings)

    def to_json(self, indent: int | None = 2) -> str:
        return json.dumps(self._settings, indent=indent, sort_keys=True)

    def replace(self, overrides: Mapping[str, Any]) -> "Config":
        """A copy with `overrides` (nested, like the constructor's) applied."""
        merged = self.to_dict()
        _merge(merged, dict(overrides))
        return Config(merged)

    def __getitem__(self, dotted: str) -> Any:
        node: Any = self._settings
        for part in dotted.split("."):
            if not isinstance(node, dict) or part not in node:
                raise KeyError(f"no setting '{dotted}'")
            node = node[part]
        return copy.deepcopy(node)

    def __eq__(self, other) -> bool:
        return isinstance(other, Config) and self._settings == other._settings

    def __repr__(self) -> str:
        return f"Config({self.to_json(indent=None)})"


def _merge(into: dict, overrides: dict) -> None:
    for key, value in overrides.items():
        if isinstance(value, dict) and isinstance(into.get(key), dict):
            _merge(into[key], value)
        else:
            into[key] = value
