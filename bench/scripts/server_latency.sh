#!/usr/bin/env bash
# Round-trip latency of the live server on loopback (docs/benchmarks.md, "Live server round
# trip"): a 30 Hz replay of TUM fr1/xyz in our protocol, one as fast as answered, and a 30 Hz
# tablet-protocol replay against a fresh server; prints median / p95 per run from the CSVs.
# Usage: bench/scripts/server_latency.sh [FRAMES] [extra knobfusion serve flags...]
set -euo pipefail
cd "$(dirname "$0")/../.."
frames=${1:-300}
shift || true
kf=${KF_BINARY:-build/knobfusion}
data=$("$kf" info --data-dir)/tum_fr1_xyz  # KF_DATA_DIR or the build's default
work=$(mktemp -d)
server_pid=
stop_server() {
  if [ -n "$server_pid" ]; then kill -INT "$server_pid" 2>/dev/null || true; wait "$server_pid" || true; fi
  server_pid=
}
trap 'stop_server; rm -rf "$work"' EXIT
start_server() {  # $1: run name, then extra serve flags
  local name=$1
  shift
  rm -f "$work/ports.json"
  "$kf" serve --port 0 --tablet-port 0 --http-port 0 --tablet-image-port 45311 --no-mesh \
    --ports-file "$work/ports.json" --out "$work/served-$name" "$@" >"$work/serve-$name.log" 2>&1 &
  server_pid=$!
  for _ in $(seq 100); do [ -s "$work/ports.json" ] && break; sleep 0.1; done
  [ -s "$work/ports.json" ] || { cat "$work/serve-$name.log"; exit 1; }
}
port() { python3 -c "import json,sys; print(json.load(open(sys.argv[1]))[sys.argv[2]])" "$work/ports.json" "$1"; }
extra=("$@")
start_server kf ${extra[@]+"${extra[@]}"}
kf_port=$(port kf)
"$kf" stream "$data" --to "127.0.0.1:$kf_port" --rate real --frames "$frames" \
  --latency-csv "$work/kf_30hz.csv" -q
"$kf" stream "$data" --to "127.0.0.1:$kf_port" --rate max --first "$frames" \
  --frames $((frames / 2)) --latency-csv "$work/kf_max.csv" -q
stop_server
start_server tablet ${extra[@]+"${extra[@]}"}
"$kf" stream "$data" --to "127.0.0.1:$(port tablet)" --protocol tablet --udp-port 45311 \
  --rate real --frames "$frames" --latency-csv "$work/tablet_30hz.csv" -q
stop_server
python3 - "$work" <<'PY'
import csv, statistics, sys
from pathlib import Path
def q(v, p):
    v = sorted(v); return v[min(len(v) - 1, int(round(p * (len(v) - 1))))]
print("| run | frames | answered with an image | round trip median | p95 | server pipeline median |")
print("|---|---|---|---|---|---|")
for name in ("kf_30hz", "kf_max", "tablet_30hz"):
    rows = list(csv.DictReader(open(Path(sys.argv[1]) / f"{name}.csv")))
    lat = [float(r["latency_ms"]) for r in rows if r["latency_ms"] not in ("nan", "")]
    images = sum(1 for r in rows if int(r["image_bytes"]) > 0)
    server = [float(r["server_ms"]) for r in rows if float(r["server_ms"]) > 0]
    srv = f"{statistics.median(server):.1f} ms" if server else "-"
    print(f"| {name} | {len(rows)} | {images} | {statistics.median(lat):.1f} ms | {q(lat, 0.95):.1f} ms | {srv} |")
PY
