#!/usr/bin/env python3
"""Runs the README's main job (xpmc report on the segregation example) and
checks every verdict, latency and state count of its xpmc-verify document
against the figures established for it (docs/segregation.md, README), then
loads the HTML report in headless Chromium (tests/browser/check_html.py):
no console error, the properties table, every picture drawn, a screenshot
kept. The %robot section's figures are also pinned by
tests/explorer/segregation_test.cpp; the swarm sections take too long under
the sanitizers, so this script runs them with a release build:
`python3 scripts/check_example.py build/release/cli/xpmc [ARTIFACTS_DIR]`.
"""
import json
import os
import pathlib
import shutil
import subprocess
import sys

# per run: (scenario, states, transitions, complete)
RUNS = [
    (None, 2869, 25288, True),
    ("examples/scenarios/only_red.toml", 28, 56, True),
    # two red neighbours heard every tick: one more R per tick than the
    # colony takes; the search stops at the first count of 256
    ("examples/scenarios/crowd.toml", 384, 384, False),
    ("examples/scenarios/crowd_limited.toml", 12, 12, True),
    ("examples/scenarios/two_leaders.toml", 22288, 202496, True),
    ("examples/scenarios/segregated.toml", 614656, 9834496, True),
]

HOLDS, VIOLATED = "holds", "violated"
# name: (run, verdict, latency (min, max) or None)
PROPERTIES = {
    "no_conflict": (0, HOLDS, None), "no_halt": (0, HOLDS, None), "fits_firmware": (0, HOLDS, None),
    "at_most_one": (0, HOLDS, None), "one_colour": (0, HOLDS, None), "colour_kept": (0, HOLDS, None),
    "one_led_object": (0, HOLDS, None), "stop_with_colour": (0, HOLDS, None), "white_iff_moving": (0, HOLDS, None),
    "stopped_red": (0, HOLDS, None), "stopped_green": (0, HOLDS, None), "stopped_blue": (0, HOLDS, None),
    "stopped_red_naive": (0, VIOLATED, None), "one_broadcast": (0, HOLDS, None),
    "reach_red": (0, HOLDS, None), "reach_green": (0, HOLDS, None), "reach_blue": (0, HOLDS, None),
    "reach_white": (0, HOLDS, None), "reach_straight": (0, HOLDS, None), "reach_left": (0, HOLDS, None),
    "reach_right": (0, HOLDS, None), "reach_sent_red": (0, HOLDS, None), "red_always_possible": (0, HOLDS, None),
    "recv_red": (0, VIOLATED, (0, None)),
    "recv_taken": (0, HOLDS, (0, 4)), "adopt_red_led": (0, HOLDS, (3, 3)), "adopt_red_stop": (0, HOLDS, (3, 3)),
    "adopt_red_sent": (0, HOLDS, (5, 5)), "white_silent": (0, HOLDS, (2, 2)), "stop_red_led": (0, HOLDS, (0, 3)),
    "stop_red_stop": (0, HOLDS, (0, 3)), "decide_stop": (0, HOLDS, (2, 2)), "decide_move": (0, HOLDS, (3, 3)),
    "move_after_other": (0, HOLDS, (3, 3)), "decide_several": (0, HOLDS, (4, 4)),
    "move_after_several": (0, HOLDS, (4, 4)), "recv_several_move": (0, HOLDS, (0, 6)),
    "red_only_no_conflict": (1, HOLDS, None), "red_only_no_halt": (1, HOLDS, None),
    "red_only_led": (1, HOLDS, (0, 3)), "red_only_stop": (1, HOLDS, (0, 3)),
    "red_only_never_other": (1, HOLDS, None), "red_only_never_moves": (1, HOLDS, None),
    "red_only_stays_red": (1, HOLDS, None), "red_only_sends": (1, HOLDS, (1, 2)),
    "crowd_overflows": (2, VIOLATED, None),
    "crowd_limited_fits": (3, HOLDS, None), "crowd_limited_bounded": (3, HOLDS, None),
    "crowd_limited_no_conflict": (3, HOLDS, None), "crowd_limited_red": (3, HOLDS, (0, 3)),
    "two_no_conflict": (4, HOLDS, None), "two_no_halt": (4, HOLDS, None), "two_lonely_red": (4, HOLDS, None),
    "two_never_blue": (4, HOLDS, None), "two_settled_red": (4, HOLDS, None), "two_settled_green": (4, HOLDS, None),
    "two_both_move": (4, HOLDS, (0, 6)),
    "seg_no_conflict": (5, HOLDS, None), "seg_fits": (5, HOLDS, None), "segregated": (5, HOLDS, None),
    "seg_settles": (5, HOLDS, None),
}


def main():
    xpmc = sys.argv[1] if len(sys.argv) > 1 else "build/release/cli/xpmc"
    artifacts = pathlib.Path(sys.argv[2] if len(sys.argv) > 2 else "build/artifacts")
    artifacts.mkdir(parents=True, exist_ok=True)
    page = artifacts / "segregation-report.html"
    document = artifacts / "segregation-verify.json"
    run = subprocess.run([xpmc, "report", "examples/segregation.report.toml", "-o", str(page),
                          "--verify-json", str(document)], capture_output=True, text=True)
    problems = []
    if run.returncode != 1:
        problems.append(f"exit code {run.returncode}, expected 1 (three properties are violated on purpose)")
    if run.returncode not in (0, 1):
        print(f"check_example: xpmc report failed ({run.returncode}):\n{run.stderr}", file=sys.stderr)
        return 1
    doc = json.loads(document.read_text())
    runs = doc["runs"]
    if len(runs) != len(RUNS):
        problems.append(f"{len(runs)} runs, expected {len(RUNS)}")
    for i, (scenario, states, transitions, complete) in enumerate(RUNS[:len(runs)]):
        r = runs[i]
        got_scenario = r["robot"]["scenario"] if r["robot"] else None
        e = r["exploration"]
        got = (got_scenario, e["states"], e["transitions"], e["complete"])
        if got != (scenario, states, transitions, complete):
            problems.append(f"run {i}: got {got}, expected {(scenario, states, transitions, complete)}")
    # the followers of segregated.toml hear one leader each and no one
    # else: the swarm is the product of four robots like only_red's
    if len(runs) == len(RUNS) and runs[5]["exploration"]["states"] != runs[1]["exploration"]["states"] ** 4:
        problems.append("the 3-leader, 4-follower swarm is not the product of its four followers")
    kinds = [f["kind"] for f in runs[2]["findings"]] if len(runs) > 2 else []
    if "firmware-overflow" not in kinds:
        problems.append(f"crowd.toml: no firmware-overflow finding (got {kinds})")
    seen = set()
    for p in doc["properties"]:
        name = p["name"]
        seen.add(name)
        if name not in PROPERTIES:
            problems.append(f"unexpected property {name}")
            continue
        want_run, want_verdict, want_latency = PROPERTIES[name]
        got_latency = (p["latency"]["min"], p["latency"]["max"]) if "latency" in p else None
        if (p["run"], p["verdict"], got_latency) != (want_run, want_verdict, want_latency):
            problems.append(f"{name}: got run {p['run']} {p['verdict']} {got_latency}, "
                            f"expected run {want_run} {want_verdict} {want_latency}")
        if p["verdict"] == VIOLATED and not p["evidence"]:
            problems.append(f"{name}: violated without a counterexample")
    for name in PROPERTIES:
        if name not in seen:
            problems.append(f"missing property {name}")
    problems += check_page(page, len(doc["properties"]), artifacts / "segregation-report.png")
    if problems:
        print("check_example: the main job's results differ:", file=sys.stderr)
        for p in problems:
            print("  " + p, file=sys.stderr)
        return 1
    print(f"check_example: {len(PROPERTIES)} verdicts, their latencies and {len(RUNS)} runs' state counts as "
          f"expected; the report {page} loads cleanly in Chromium")
    return 0


def check_page(page, properties, screenshot):
    """The report in a real browser: every property a row, every picture
    drawn (the structure, each counterexample and finding, the FSM), no
    console error. Without Chromium this is skipped, except under CI."""
    chromium = shutil.which("chromium") or shutil.which("chromium-browser")
    if not chromium:
        if os.environ.get("CI", "") not in ("", "0", "false"):
            return ["chromium is missing (Debian package chromium): the report cannot be checked in a browser"]
        print("check_example: chromium not found; the report's browser check is skipped", file=sys.stderr)
        return []
    checker = pathlib.Path(__file__).resolve().parent.parent / "tests" / "browser" / "check_html.py"
    run = subprocess.run([sys.executable, str(checker), str(page), "--chromium", chromium,
                          "--expect-selector", f"table#properties tr:{properties + 1}",
                          "--expect-selector", "section#counterexamples article:3",
                          "--expect-selector", "section#diff figure svg:2",
                          "--expect-svgs", "8", "--screenshot", str(screenshot), "--timeout", "120"],
                         capture_output=True, text=True)
    print(run.stdout, end="")
    if run.returncode != 0:
        return [f"the report's browser check failed ({run.returncode}):\n{run.stdout}{run.stderr}"]
    return []


if __name__ == "__main__":
    sys.exit(main())
