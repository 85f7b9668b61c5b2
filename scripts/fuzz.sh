#!/usr/bin/env bash
# Fuzzes one of xpmc's readers with libFuzzer under ASan+UBSan.
#   bash scripts/fuzz.sh [SECONDS] [READER]     (default 600 s, the Lulu parser)
# READER: lulu (the default), props, scenario, profile, fsm, report_spec or
# trace (tests/fuzz/reader_oracle.hpp says what each checks).
# Seeds: the Lulu corpus and golden inputs, or the project's files of that
# kind, and tests/fuzz/regressions. Findings go to fuzz-work/READER/artifacts;
# copy each, once fixed, into tests/fuzz/regressions (READER/ for the
# readers) so the replay test keeps it fixed.
set -euo pipefail
seconds=${1:-600}
reader=${2:-lulu}
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cd "$root"
case "$reader" in
  lulu) target=lulu_parser_fuzzer ;;
  props|scenario|profile|fsm|report_spec|trace) target=${reader}_fuzzer ;;
  *) echo "usage: bash scripts/fuzz.sh [SECONDS] [lulu|props|scenario|profile|fsm|report_spec|trace]" >&2; exit 2 ;;
esac
CXX=clang++ CC=clang cmake -S . -B build/fuzz -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DXPMC_FUZZ=ON \
  -DXPMC_SANITIZE=ON -DXPMC_BUILD_TESTS=ON >/dev/null
cmake --build build/fuzz --target "$target" $([ "$reader" = trace ] && echo xpmc)
work=fuzz-work/$reader
mkdir -p "$work/corpus" "$work/artifacts"
case "$reader" in
  lulu) cp -n ../shared/corpus/lulu/*.lulu tests/golden/*/*.lulu tests/fuzz/regressions/*.lulu "$work/corpus/" 2>/dev/null || true
        dict=(-dict=tests/fuzz/lulu.dict) ;;
  props) cp -n examples/*.props "$work/corpus/" ;;
  scenario) cp -n examples/scenarios/*.toml "$work/corpus/" ;;
  profile) cp -n tests/mutation/seeds/*.profile.toml "$work/corpus/" ;;
  fsm) cp -n examples/fsm/*.toml "$work/corpus/" ;;
  report_spec) cp -n examples/*.report.toml tests/mutation/seeds/*.report.toml "$work/corpus/" ;;
  trace) mkdir -p "$work/traces"
         build/fuzz/cli/xpmc verify examples/light_follower.lulu -p no_error -p deadlock_free \
           -p 'reachable motor[m_L] > 0' --trace-dir "$work/traces" >/dev/null || true
         build/fuzz/cli/xpmc simulate examples/light_follower.lulu --seed 3 --steps 20 --json > "$work/traces/sim.json" || true
         cp -n "$work"/traces/*.json "$work/corpus/" ;;
esac
[ "$reader" = lulu ] || cp -n tests/fuzz/regressions/"$reader"/* "$work/corpus/" 2>/dev/null || true
exec build/fuzz/tests/fuzz/"$target" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 ${dict[@]+"${dict[@]}"} \
  -artifact_prefix="$work/artifacts/" -print_final_stats=1 "$work/corpus"
