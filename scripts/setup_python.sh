#!/usr/bin/env bash
# Creates build/venv and installs into it what pyproject.toml names: the build requirements
# (scikit-build-core, nanobind: the CMake build compiles the Python module with them), the
# runtime dependencies and the test extra. Skipped when pyproject.toml has not changed.
set -euo pipefail
cd "$(dirname "$0")/.."
venv=build/venv
python=${KF_BOOTSTRAP_PYTHON:-python3}
mkdir -p build
if [ ! -x "$venv/bin/python" ]; then
  "$python" -m venv "$venv"
fi
stamp="$venv/.pyproject.sha256"
want=$(sha256sum pyproject.toml | cut -d' ' -f1)
if [ ! -f "$stamp" ] || [ "$(cat "$stamp")" != "$want" ]; then
  "$venv/bin/python" -m pip install -q --upgrade pip
  "$venv/bin/python" -c "import tomllib" 2>/dev/null || "$venv/bin/python" -m pip install -q tomli
  mapfile -t requirements < <("$venv/bin/python" - <<'PY'
try:
    import tomllib
except ModuleNotFoundError:  # Python < 3.11
    import tomli as tomllib
doc = tomllib.load(open("pyproject.toml", "rb"))
for r in (doc["build-system"]["requires"] + doc["project"]["dependencies"]
          + doc["project"]["optional-dependencies"]["test"]):
    print(r)
PY
  )
  "$venv/bin/python" -m pip install -q "${requirements[@]}"
  echo "$want" > "$stamp"
fi
