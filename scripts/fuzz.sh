#!/usr/bin/env bash
# Fuzzes the Lulu parser with libFuzzer under ASan+UBSan.
#   bash scripts/fuzz.sh [SECONDS]      (default 600)
# Seeds: the Lulu corpus, the golden test inputs and tests/fuzz/regressions.
# Findings go to fuzz-work/artifacts; copy each, once fixed, into
# tests/fuzz/regressions so the replay test keeps it fixed.
set -euo pipefail
seconds=${1:-600}
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cd "$root"
CXX=clang++ cmake -S . -B build/fuzz -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DXPMC_FUZZ=ON \
  -DXPMC_SANITIZE=ON -DXPMC_BUILD_TESTS=ON >/dev/null
cmake --build build/fuzz --target lulu_parser_fuzzer
mkdir -p fuzz-work/corpus fuzz-work/artifacts
cp -n ../shared/corpus/lulu/*.lulu fuzz-work/corpus/ 2>/dev/null || true
cp -n tests/golden/*/*.lulu tests/fuzz/regressions/*.lulu fuzz-work/corpus/ 2>/dev/null || true
exec build/fuzz/tests/fuzz/lulu_parser_fuzzer -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 \
  -dict=tests/fuzz/lulu.dict -artifact_prefix=fuzz-work/artifacts/ -print_final_stats=1 fuzz-work/corpus
