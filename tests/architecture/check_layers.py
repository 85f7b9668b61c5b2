#!/usr/bin/env python3
"""The module graph of docs/architecture.md, checked (ctest architecture.layers).

Fails, naming the file and line, when
- a module's code (MODULE/include, MODULE/src) includes a header of a module
  it may not depend on (`#include "xpmc/OTHER/..."`);
- a module's CMakeLists.txt links an xpmc module it may not depend on;
- a file outside a module includes one of its private headers
  (MODULE/src/*.hpp), other than the module's own unit tests (tests/MODULE/,
  white-box tests of its internals);
- a test includes something of bench/ (test helpers live in tests/support/,
  which the benchmarks use too).

  python3 tests/architecture/check_layers.py [SOURCE_DIR]
  python3 tests/architecture/check_layers.py --self-test   (a tree with one of each, found)
"""
import os
import re
import sys

# Each module and what it may depend on (docs/architecture.md). cli uses all.
ALLOWED = {
    "model": set(),
    "kilobot_abstraction": {"model"},
    "explorer": {"model", "kilobot_abstraction"},
    "smt": {"model", "kilobot_abstraction", "explorer"},
    "fsm_export": {"model", "kilobot_abstraction", "explorer"},
    "reports": {"model", "kilobot_abstraction", "explorer", "fsm_export"},
    "cli": {"model", "kilobot_abstraction", "explorer", "smt", "fsm_export", "reports"},
}
SOURCES = (".cpp", ".hpp", ".h", ".c")
INCLUDE = re.compile(r'^\s*#\s*include\s+"([^"]+)"')


def files_under(root, top):
    for base, dirs, files in os.walk(os.path.join(root, top)):
        dirs[:] = [d for d in dirs if d not in ("build", "fuzz-work", "bench-work", ".git")]
        for name in files:
            if name.endswith(SOURCES):
                yield os.path.join(base, name)


def self_test():
    """Three violations planted in a scratch tree: each must be found."""
    import tempfile
    with tempfile.TemporaryDirectory() as root:
        def write(rel, text):
            os.makedirs(os.path.dirname(os.path.join(root, rel)), exist_ok=True)
            with open(os.path.join(root, rel), "w") as f:
                f.write(text)
        write("model/src/a.cpp", '#include "xpmc/explorer/explore.hpp"\n')
        write("explorer/CMakeLists.txt", "xpmc_module(explorer PUBLIC_DEPS xpmc::model xpmc::smt)\n")
        write("fsm_export/src/inner.hpp", "")
        write("tests/reports/r.cpp", '#include "../../fsm_export/src/inner.hpp"\n')
        write("tests/fsm_export/f.cpp", '#include "../../fsm_export/src/inner.hpp"\n')  # its own tests: allowed
        write("tests/model/m.cpp", '#include "../../bench/helper.hpp"\n')
        found = check(root)
    expected = ["model includes xpmc/explorer", "explorer links xpmc::smt", "a private header of fsm_export",
                "test helpers live in tests/support/"]
    missing = [e for e in expected if not any(e in p for p in found)]
    print(f"check_layers self-test: {len(found)} found, expected {len(expected)}; missing: {missing}")
    return 0 if not missing and len(found) == len(expected) else 1


def main():
    if sys.argv[1:] == ["--self-test"]:
        return self_test()
    root = os.path.abspath(sys.argv[1] if len(sys.argv) > 1 else os.path.join(os.path.dirname(__file__), "..", ".."))
    problems = check(root)
    for p in problems:
        print(p)
    print(f"check_layers: {len(problems)} problem(s) in the module graph")
    return 1 if problems else 0


def check(root):
    problems = []
    # 1. includes of other modules' public headers from module code
    for module, allowed in ALLOWED.items():
        for path in files_under(root, module):
            with open(path, encoding="utf-8", errors="replace") as f:
                for number, line in enumerate(f, 1):
                    m = INCLUDE.match(line)
                    if not m:
                        continue
                    target = m.group(1)
                    hit = re.match(r"xpmc/([a-z_]+)/", target)
                    if hit and hit.group(1) in ALLOWED and hit.group(1) != module and hit.group(1) not in allowed:
                        problems.append(f"{os.path.relpath(path, root)}:{number}: {module} includes {target}, "
                                        f"but may depend only on {', '.join(sorted(allowed)) or 'nothing'}")
    # 2. the modules' link dependencies
    for module, allowed in ALLOWED.items():
        cmake = os.path.join(root, module, "CMakeLists.txt")
        if not os.path.exists(cmake):
            continue
        with open(cmake, encoding="utf-8") as f:
            for number, line in enumerate(f, 1):
                for dep in re.findall(r"xpmc::([a-z_]+)", line.split("#")[0]):
                    if dep in ALLOWED and dep != module and dep not in allowed:
                        problems.append(f"{module}/CMakeLists.txt:{number}: {module} links xpmc::{dep}, which the "
                                        f"module graph does not allow")
    # 3. private headers from outside their module
    for top in sorted(os.listdir(root)):
        if top.startswith(".") or top in ("build", "fuzz-work", "bench-work") or not os.path.isdir(os.path.join(root, top)):
            continue
        for path in files_under(root, top):
            rel = os.path.relpath(path, root)
            with open(path, encoding="utf-8", errors="replace") as f:
                for number, line in enumerate(f, 1):
                    m = INCLUDE.match(line)
                    if not m:
                        continue
                    target = os.path.normpath(os.path.join(os.path.dirname(rel), m.group(1)))
                    parts = target.split(os.sep)
                    if len(parts) < 3 or parts[0] not in ALLOWED or parts[1] != "src":
                        continue
                    owner = parts[0]
                    inside = rel.startswith(owner + os.sep)
                    own_tests = rel.startswith(os.path.join("tests", owner) + os.sep)
                    if not inside and not own_tests:
                        problems.append(f"{rel}:{number}: includes {target}, a private header of {owner}")
            if rel.startswith("tests" + os.sep):
                with open(path, encoding="utf-8", errors="replace") as f:
                    for number, line in enumerate(f, 1):
                        m = INCLUDE.match(line)
                        if m and os.path.normpath(os.path.join(os.path.dirname(rel), m.group(1))).startswith("bench" + os.sep):
                            problems.append(f"{rel}:{number}: a test includes {m.group(1)}: test helpers live in "
                                            f"tests/support/")
    return problems


if __name__ == "__main__":
    sys.exit(main())
