#!/usr/bin/env python3
"""The ctest driver behind xpmc_browser_check() (tests/browser/CMakeLists.txt).

    run_browser_check.py [OPTIONS] [--produce CMD ARG...] --check HTML CHECK_ARG...

Runs, in order: the command that writes the HTML (when --produce is given; its
exit code must be one of --produce-exit), then check_html.py on the HTML with
the check arguments; then compares check_html's exit code with --expect-exit
and its output with every --expect-output regular expression. So a test of a
page that must fail checks that it fails for the right reason, not merely that
it fails.

--produce and --check are section markers: every argument after --produce up
to --check is the producing command, every argument after --check goes to
check_html.py (the HTML file first).

Chromium: --chromium names the browser CMake found (or its NOTFOUND value; then
PATH is searched again, for a browser installed after configuring). With no
browser the test is skipped (exit 77, the test's SKIP_RETURN_CODE), except
under CI (CI set and not 0/false), where it fails.
"""
import os
import pathlib
import re
import shutil
import subprocess
import sys

SKIP = 77


def in_ci():
    value = os.environ.get("CI", "")
    return value not in ("", "0", "false")


def fail(message):
    print(f"run_browser_check: FAIL {message}")
    sys.exit(1)


def split_sections(argv):
    if "--check" not in argv:
        fail("usage: run_browser_check.py [OPTIONS] [--produce CMD...] --check HTML ARGS...")
    at = argv.index("--check")
    head, check = argv[:at], argv[at + 1:]
    produce = []
    if "--produce" in head:
        p = head.index("--produce")
        head, produce = head[:p], head[p + 1:]
        if not produce:
            fail("--produce needs a command")
    if not check:
        fail("--check needs the HTML file")
    return head, produce, check


def parse_options(head):
    options = {"expect_exit": 0, "expect_output": [], "produce_exit": [0],
               "chromium": None, "screenshot": None, "check_html": None, "python": sys.executable}
    it = iter(head)
    for flag in it:
        try:
            value = next(it)
        except StopIteration:
            fail(f"{flag} needs a value")
        if flag == "--expect-exit":
            options["expect_exit"] = int(value)
        elif flag == "--expect-output":
            options["expect_output"].append(value)
        elif flag == "--produce-exit":
            options["produce_exit"] = [int(v) for v in value.split(",")]
        elif flag == "--chromium":
            options["chromium"] = value
        elif flag == "--screenshot":
            options["screenshot"] = value
        elif flag == "--check-html":
            options["check_html"] = value
        else:
            fail(f"unknown option {flag}")
    if not options["check_html"]:
        fail("--check-html SCRIPT is required")
    return options


def find_browser(configured):
    if configured and not configured.endswith("NOTFOUND") and os.access(configured, os.X_OK):
        return configured
    for name in ("chromium", "chromium-browser"):
        found = shutil.which(name)
        if found:
            return found
    message = ("chromium not found (Debian package `chromium`, listed in scripts/debian-packages.txt; "
               "install it and rerun)")
    if in_ci():
        fail(message + "; under CI its absence is a failure")
    print(f"run_browser_check: SKIPPED: {message}")
    sys.exit(SKIP)


def main(argv):
    head, produce, check = split_sections(argv)
    options = parse_options(head)
    html = pathlib.Path(check[0])
    check_args = list(check)

    if options["chromium"] is not None:
        check_args += ["--chromium", find_browser(options["chromium"])]

    if produce:
        # a file left by an earlier run must not be checked in place of a new one
        html.unlink(missing_ok=True)
        html.parent.mkdir(parents=True, exist_ok=True)
        print(f"run_browser_check: producing {html}: {' '.join(produce)}", flush=True)
        try:
            rc = subprocess.run(produce).returncode
        except OSError as e:
            fail(f"cannot run {produce[0]}: {e.strerror}")
        if rc not in options["produce_exit"]:
            fail(f"{produce[0]} exited with {rc}, expected {' or '.join(map(str, options['produce_exit']))}")
        if not html.is_file():
            fail(f"{produce[0]} exited with {rc} but wrote no {html}")

    screenshot = options["screenshot"]
    if screenshot:
        screenshot = pathlib.Path(screenshot)
        screenshot.unlink(missing_ok=True)
        check_args += ["--screenshot", str(screenshot)]

    command = [options["python"], options["check_html"]] + check_args
    result = subprocess.run(command, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    print(result.stdout, end="")

    if result.returncode != options["expect_exit"]:
        fail(f"check_html exited with {result.returncode}, expected {options['expect_exit']}")
    for pattern in options["expect_output"]:
        if not re.search(pattern, result.stdout, re.MULTILINE):
            fail(f"check_html's output does not match /{pattern}/")
    if screenshot and options["expect_exit"] in (0, 1):
        if not screenshot.is_file() or screenshot.read_bytes()[:8] != b"\x89PNG\r\n\x1a\n":
            fail(f"no PNG screenshot at {screenshot}")
        print(f"run_browser_check: screenshot kept at {screenshot}")
    print("run_browser_check: as expected")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
