#!/usr/bin/env python3
"""--max-memory bounds the process (issue 20, item 13), measured as the
kernel sees it: the peak resident set (ru_maxrss from wait4, the largest of
the process and the layout's child) of each of the issue's reproductions,
run on a release build (the sanitizers inflate the resident set), must stay
under the limit plus the documented constant (docs/cli.md, "Memory"), and
the run must stop with exit 3 (or finish), never be killed. Then a sweep
of limits from far below to just above what the segregation controller's
robot properties need: every run ends with exit 0, 1 or 3 and one JSON
document, and no verdict it gives differs from the unlimited run's (a
limit may only make a verdict inconclusive).

  python3 tests/memory/rss_limits.py build/release/cli/xpmc [SOURCE_DIR]
"""
import os
import sys
import tempfile
import time

MIB = 1 << 20
CONSTANT = 32 * MIB  # docs/cli.md, "Memory": the reserve, the code and the libraries' own data


def run(xpmc, args, limit):
    """Runs xpmc with --max-memory LIMIT; returns (exit code, peak RSS bytes, seconds, stderr tail)."""
    err = tempfile.TemporaryFile()
    start = time.monotonic()
    pid = os.fork()
    if pid == 0:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, 1)
        os.dup2(err.fileno(), 2)
        os.execv(xpmc, [xpmc] + args + ["--max-memory", str(limit)])
    _, status, usage = os.wait4(pid, 0)
    seconds = time.monotonic() - start
    err.seek(0)
    tail = err.read().decode(errors="replace").strip().splitlines()[-1:]
    code = os.waitstatus_to_exitcode(status)
    return code, usage.ru_maxrss * 1024, seconds, tail


def verdicts(xpmc, args, limit=None):
    """Runs a verify --json; returns (exit code, {property: verdict} or the document's result)."""
    import json
    import subprocess
    extra = ["--max-memory", str(limit)] if limit else []
    p = subprocess.run([xpmc] + args + ["--json", "--no-progress"] + extra, capture_output=True, text=True,
                       timeout=300)
    doc = json.loads(p.stdout)
    if "properties" not in doc:
        return p.returncode, doc.get("result")
    return p.returncode, {f"{q['name']}: {q['text']}": q["verdict"] for q in doc["properties"]}


def sweep(xpmc, ex):
    """Limits from 64 KiB up: clean ends, and no verdict that the unlimited run contradicts."""
    props = tempfile.NamedTemporaryFile("w", suffix=".props", delete=False)
    with open(os.path.join(ex, "segregation.props")) as f:
        sections = 0
        for line in f:  # the %robot section alone
            sections += line.startswith("%")
            if sections > 1:
                break
            props.write(line)
    props.close()
    args = ["verify", os.path.join(ex, "segregation.lulu"), "--props", props.name]
    code, truth = verdicts(xpmc, args)
    if code != 1 or not isinstance(truth, dict):
        print(f"FAIL sweep: the unlimited run exited {code}")
        return 1
    failed = 0
    limit = 64 * 1024
    while limit <= 4 * MIB:
        code, got = verdicts(xpmc, args, limit)
        bad = code not in (0, 1, 3)
        if isinstance(got, dict):
            wrong = [k for k, v in got.items() if v != "inconclusive" and v != truth.get(k)]
        else:
            wrong = [] if got == "stopped" and code == 3 else [f"result {got}"]
        inconclusive = sum(v == "inconclusive" for v in got.values()) if isinstance(got, dict) else len(truth)
        if bad or wrong:
            failed += 1
            print(f"FAIL sweep at {limit} bytes: exit {code}, verdicts unlike the unlimited run's: {wrong[:3]}")
        else:
            print(f"ok   sweep at {limit / 1024:.0f} KiB: exit {code}, {inconclusive} of {len(truth)} inconclusive")
        limit = limit * 3 // 2
    os.unlink(props.name)
    return failed


def main():
    if len(sys.argv) < 2:
        print(__doc__, file=sys.stderr)
        return 2
    xpmc = os.path.abspath(sys.argv[1])
    src = os.path.abspath(sys.argv[2] if len(sys.argv) > 2 else os.path.join(os.path.dirname(__file__), "..", ".."))
    ex = os.path.join(src, "examples")
    wild = os.path.join(src, "..", "shared", "corpus", "lulu", "lulu_pcol_sim_c__wild_pcol.lulu")
    out_dir = tempfile.mkdtemp(prefix="xpmc_rss_")
    segregated = ["verify", os.path.join(ex, "segregation.lulu"), "--scenario",
                  os.path.join(ex, "scenarios", "segregated.toml"), "-p", "AG EF quiet", "-p",
                  "latency robot[3].recv(R) ~> robot[3].led == red", "-p",
                  "AG (robot[3].led == red -> AG robot[3].led == red)", "--no-progress"]
    cases = [
        ("CTL and latency on a swarm, 64M", segregated, 64 * MIB),
        ("CTL and latency on a swarm, 256M", segregated, 256 * MIB),
        ("wildcards over 8000 robots, 256M",
         ["verify", wild, "--robots", "8000", "-p", "no_error", "--no-progress"], 256 * MIB),
        ("render states, dot, 256M",
         ["render", os.path.join(ex, "segregation.lulu"), "--view", "states", "--robot", "--max-nodes", "100000",
          "--max-edges", "1000000", "-o", os.path.join(out_dir, "states.svg")], 256 * MIB),
        ("render states, neato, 64M",
         ["render", os.path.join(ex, "segregation.lulu"), "--view", "states", "--robot", "--max-nodes", "100000",
          "--max-edges", "1000000", "--layout", "neato", "-o", os.path.join(out_dir, "states.svg")], 64 * MIB),
        ("diff colony and FSM, 16M",
         ["diff", os.path.join(ex, "segregation.lulu"), "fsm:segregation", "--no-progress"], 16 * MIB),
    ]
    if not os.path.exists(wild):
        cases = [c for c in cases if "wildcards" not in c[0]]
        print("rss_limits: the corpus is missing: the wildcard case is left out", file=sys.stderr)
    failed = 0
    for name, args, limit in cases:
        code, rss, seconds, tail = run(xpmc, args, limit)
        ok = code in (0, 1, 3) and rss <= limit + CONSTANT
        failed += not ok
        print(f"{'ok  ' if ok else 'FAIL'} {name}: exit {code}, peak RSS {rss / MIB:.1f} MiB "
              f"(limit {limit / MIB:.0f} MiB + {CONSTANT / MIB:.0f}), {seconds:.1f} s"
              + (f"; {tail[0]}" if tail and not ok else ""))
    print(f"rss_limits: {len(cases) - failed} of {len(cases)} within their limit")
    swept = sweep(xpmc, ex)
    return 1 if failed or swept else 0


if __name__ == "__main__":
    sys.exit(main())
