#!/usr/bin/env bash
# One entry point for a fresh Debian machine (run as root):
#   bash scripts/bootstrap.sh example   install, build, check and verify the segregation example, and
#                                       write its report (build/segregation-report.html)
#   bash scripts/bootstrap.sh test      install, build with ASan+UBSan, run every test, then check
#                                       the example's results with a release build
# Packages come from scripts/debian-packages.txt and are installed only when
# missing. Builds go to build/release and build/test.
set -euo pipefail
mode=${1:-example}
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cd "$root"

install_packages() {
  local wanted missing=()
  mapfile -t wanted < <(sed -e 's/#.*//' -e '/^[[:space:]]*$/d' scripts/debian-packages.txt)
  for p in "${wanted[@]}"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
  done
  if ((${#missing[@]})); then
    echo "bootstrap: installing ${missing[*]}" >&2
    local sudo=""
    [ "$(id -u)" -eq 0 ] || sudo="sudo"
    $sudo apt-get update -qq
    DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
  fi
}

jobs=$(nproc 2>/dev/null || echo 2)

case "$mode" in
  example)
    install_packages
    cmake -S . -B build/release -G Ninja -DCMAKE_BUILD_TYPE=Release -DXPMC_BUILD_TESTS=OFF -DXPMC_UNITY=ON >/dev/null
    cmake --build build/release -j "$jobs"
    build/release/cli/xpmc check examples/segregation.lulu
    # The report: every property of examples/segregation.props checked, the
    # colony compared with the paper's FSM, one HTML page (docs/report.md).
    # Exit code 1: three properties of the example are violated on purpose
    # (README, "The segregation controller"); anything else is a failure.
    status=0
    build/release/cli/xpmc report examples/segregation.report.toml -o build/segregation-report.html || status=$?
    if [ "$status" -ne 1 ]; then
      echo "bootstrap: xpmc report exited with $status; the example expects 1 (three violations on purpose)" >&2
      exit 1
    fi
    echo "bootstrap: done; the three violated properties above are the example's deliberate ones (README)." >&2
    echo "bootstrap: the report is build/segregation-report.html" >&2
    ;;
  test)
    install_packages
    cmake -S . -B build/test -G Ninja -DCMAKE_BUILD_TYPE=Debug -DXPMC_SANITIZE=ON \
      -DXPMC_WARNINGS_AS_ERRORS=ON -DXPMC_BUILD_TESTS=ON -DXPMC_BUILD_BENCH=ON -DXPMC_UNITY=ON >/dev/null
    cmake --build build/test -j "$jobs"
    ctest --test-dir build/test --output-on-failure -j "$jobs"
    # The README's main job, whose swarm runs are too slow under the
    # sanitizers: built for release, every verdict and figure checked, and
    # its report loaded in headless Chromium (screenshot in build/artifacts).
    cmake -S . -B build/release -G Ninja -DCMAKE_BUILD_TYPE=Release -DXPMC_BUILD_TESTS=OFF -DXPMC_UNITY=ON >/dev/null
    cmake --build build/release -j "$jobs" --target xpmc
    python3 scripts/check_example.py build/release/cli/xpmc build/artifacts
    # The black-box mutation test at full size on the release build: a few
    # hundred seeded mutations per input kind (tests/mutation/mutate.py).
    python3 tests/mutation/mutate.py build/release/cli/xpmc . build/mutation --cases 200 --seed 7 --timeout 60
    # --max-memory bounds the process: the peak resident set (wait4) of the
    # issue-20 reproductions under the limit plus the documented constant.
    python3 tests/memory/rss_limits.py build/release/cli/xpmc .
    ;;
  *)
    echo "usage: bash scripts/bootstrap.sh example|test" >&2
    exit 2
    ;;
esac
