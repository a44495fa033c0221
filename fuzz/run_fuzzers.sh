#!/usr/bin/env bash
# Builds the libFuzzer targets with Debian's clang (ASan + UBSan) and runs each for a bounded
# time. Not part of the gcc build. Usage: fuzz/run_fuzzers.sh [SECONDS_PER_TARGET] [BUILD_DIR]
# KF_FUZZ_OPT overrides the optimisation flag (default -O1). Exit status: 0 when no target
# crashed, 1 when one did (its crash-* file is in BUILD_DIR), 2 when clang's libFuzzer is not
# available.
set -euo pipefail
cd "$(dirname "$0")/.."
seconds="${1:-60}"
out="${2:-build/fuzz}"
cxx="${KF_FUZZ_CXX:-clang++-14}"
if ! command -v "$cxx" >/dev/null; then
  echo "fuzz: $cxx not found (apt-get install clang-14 libclang-rt-14-dev)" >&2
  exit 2
fi
mkdir -p "$out"
if ! echo 'extern "C" int LLVMFuzzerTestOneInput(const char*, unsigned long) { return 0; }' |
    "$cxx" -x c++ -fsanitize=fuzzer - -o "$out/probe" 2>/dev/null; then
  echo "fuzz: $cxx cannot link libFuzzer (apt-get install libclang-rt-14-dev)" >&2
  exit 2
fi

server=src/knobfusion/server
common=("$server/byte_io.cpp" "$server/compression.cpp" src/knobfusion/core/pose.cpp)
flags=(-std=c++20 "${KF_FUZZ_OPT:--O1}" -g -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined
       -Isrc -I/usr/include/eigen3)
declare -A sources=(
  [fuzz_kf_protocol]="$server/kf_protocol_parse.cpp $server/kf_protocol_encode.cpp"
  [fuzz_tablet_protocol]="$server/tablet_protocol.cpp"
  [fuzz_png_gray16]="src/knobfusion/io/png_gray16_fast.cpp"
)

# Seeds: one valid conversation / message per target, so the fuzzer starts inside the formats.
python3 - "$out" <<'PY'
import os, struct, sys
out = sys.argv[1]
def header(kind, payload, seq=0):
    return b"KFSP" + struct.pack("<HHIIQ", 1, kind, len(payload), 0, seq) + payload
hello = struct.pack("<HHffffBBH", 16, 12, 20, 20, 7.5, 5.5, 1, 1, 0) + struct.pack("<H", 0) + struct.pack("<H", 4) + b"seed"
depth = struct.pack("<192f", *([1.0] * 192))
frame = struct.pack("<dBBBBfII", 0.5, 2, 0, 0, 0, 1.0, len(depth), 0) + depth
os.makedirs(f"{out}/seeds_fuzz_kf_protocol", exist_ok=True)
open(f"{out}/seeds_fuzz_kf_protocol/conversation", "wb").write(
    header(1, hello) + header(3, frame, 1) + header(5, b""))
points = struct.pack("<9f", 0, 0, 1, 0.1, 0.1, 1.5, -0.2, 0.05, 2)
os.makedirs(f"{out}/seeds_fuzz_tablet_protocol", exist_ok=True)
open(f"{out}/seeds_fuzz_tablet_protocol/points", "wb").write(struct.pack("<Q", len(points)) + points)
# A small 16-bit grey PNG, Sub-filtered, as TUM's depth frames are.
import zlib
w, h = 6, 4
raw = b"".join(b"\x01" + bytes((x * 7 + y) % 256 for x in range(2 * w)) for y in range(h))
def chunk(kind, body):
    return struct.pack(">I", len(body)) + kind + body + struct.pack(">I", zlib.crc32(kind + body))
png = (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 16, 0, 0, 0, 0))
       + chunk(b"IDAT", zlib.compress(raw)) + chunk(b"IEND", b""))
os.makedirs(f"{out}/seeds_fuzz_png_gray16", exist_ok=True)
open(f"{out}/seeds_fuzz_png_gray16/sub_filtered.png", "wb").write(png)
PY

status=0
for target in "${!sources[@]}"; do
  # shellcheck disable=SC2086
  "$cxx" "${flags[@]}" "fuzz/$target.cpp" ${sources[$target]} "${common[@]}" -lfmt -lz -ldeflate \
    -o "$out/$target"
  mkdir -p "$out/corpus_$target"
  echo "fuzz: running $target for ${seconds}s"
  if ! (cd "$out" && "./$target" -max_total_time="$seconds" -rss_limit_mb=2048 -print_final_stats=1 \
        "corpus_$target" "seeds_$target" 2>"$target.log"); then
    echo "fuzz: $target FAILED; see $out/$target.log and $out/crash-*" >&2
    tail -30 "$out/$target.log" >&2
    status=1
  else
    grep -E "stat::number_of_executed_units|Done" "$out/$target.log" | tail -2
  fi
done
exit $status
