#!/usr/bin/env python3
"""Black-box mutation test of every xpmc reader (issue 20).

Each input kind (Lulu model, property file, scenario, profile, FSM, report
spec, trace, and the search limits on the command line) starts from real
seed files. A seeded generator mutates them (lines deleted, duplicated or
swapped, numbers replaced by boundary values, names misspelt, bytes
inserted, the file cut short) and runs the command that reads them. Every
run must:

  - exit with 0, 1, 2 or 3 (4 is an internal error: a bug), never by a
    signal, within its time bound;
  - print no sanitizer report, no uncaught exception, no internal error;
  - print a message on stderr when it exits 2;
  - never say "holds" of a property that the unmutated run found violated,
    and never say "violated" of one it found to hold, when the property and
    the model it is checked on are unchanged (property-file and limit
    mutations: a limit may only make a verdict inconclusive).

usage: mutate.py XPMC SOURCE_DIR WORK_DIR [--cases N] [--seed S] [--timeout SECONDS]
"""
import argparse
import json
import os
import random
import re
import shutil
import signal
import subprocess
import sys
import time

BOUNDARY_NUMBERS = ["0", "1", "-1", "2", "254", "255", "256", "65535", "65536", "2147483647", "2147483648",
                    "4294967295", "4294967296", "9223372036854775807", "9223372036854775808", "-9223372036854775808",
                    "18446744073709551615", "18446744073709551616", "1e309", "nan", "0.5", "00", "1_000"]
HOSTILE = ["\x00", "\x1b[31m", "\xff", "\"", "'", "\\", "??/", "*/", "/*", "\n", "\r", "\t", "{", "}", "[", "]",
           "<", ">", "&", "%", "$", "`", ";", ",", "=", "#", "\u202e", "\ud7ff", "é"]
BAD_STDERR = ["AddressSanitizer", "LeakSanitizer", "runtime error:", "terminate called", "internal error",
              "Segmentation fault", "Assertion", "core dumped"]


def mutate(text: str, rng: random.Random) -> str:
    """One to three random edits of `text`."""
    for _ in range(rng.randint(1, 3)):
        lines = text.split("\n")
        op = rng.randrange(10)
        if op == 0 and len(lines) > 1:  # delete a line
            del lines[rng.randrange(len(lines))]
        elif op == 1 and lines:  # duplicate a line
            i = rng.randrange(len(lines))
            lines.insert(i, lines[i])
        elif op == 2 and len(lines) > 1:  # swap two lines
            i, j = rng.randrange(len(lines)), rng.randrange(len(lines))
            lines[i], lines[j] = lines[j], lines[i]
        elif op == 3:  # a number becomes a boundary value
            numbers = list(re.finditer(r"-?\d+(\.\d+)?", text))
            if numbers:
                m = rng.choice(numbers)
                text = text[:m.start()] + rng.choice(BOUNDARY_NUMBERS) + text[m.end():]
                continue
        elif op == 4:  # a name is misspelt or replaced by another name of the file
            names = list(re.finditer(r"[A-Za-z_][A-Za-z0-9_]*", text))
            if names:
                m = rng.choice(names)
                word = m.group(0)
                if rng.random() < 0.5 and len(word) > 1:
                    k = rng.randrange(len(word))
                    word = word[:k] + word[k + 1:] if rng.random() < 0.5 else word[:k] + word[k] + word[k:]
                else:
                    word = rng.choice(names).group(0)
                text = text[:m.start()] + word + text[m.end():]
                continue
        elif op == 5 and text:  # a hostile character or string is inserted
            k = rng.randrange(len(text) + 1)
            text = text[:k] + rng.choice(HOSTILE) + text[k:]
            continue
        elif op == 6 and text:  # the file is cut short
            text = text[:rng.randrange(len(text))]
            continue
        elif op == 7 and text:  # one character is deleted
            k = rng.randrange(len(text))
            text = text[:k] + text[k + 1:]
            continue
        elif op == 8 and lines:  # a line is repeated many times
            i = rng.randrange(len(lines))
            lines[i:i + 1] = [lines[i]] * rng.choice([10, 100])
        elif op == 9 and text:  # a random printable byte
            k = rng.randrange(len(text) + 1)
            text = text[:k] + chr(rng.randrange(32, 127)) + text[k:]
            continue
        text = "\n".join(lines)
    return text


class Harness:
    def __init__(self, xpmc, source, work, timeout):
        self.xpmc, self.source, self.work, self.timeout = xpmc, source, work, timeout
        self.failures = []
        self.runs = 0
        self.codes = {}

    def run(self, args, what, cwd=None):
        """Runs xpmc; returns (code, stdout, stderr) or None when it failed a rule."""
        self.runs += 1
        env = dict(os.environ)
        # a sanitizer's report must not look like "violated" (exit 1)
        env["ASAN_OPTIONS"] = env.get("ASAN_OPTIONS", "") + ":exitcode=86:detect_leaks=0"
        env["UBSAN_OPTIONS"] = env.get("UBSAN_OPTIONS", "") + ":exitcode=87:print_stacktrace=1"
        started = time.monotonic()
        try:
            p = subprocess.run([self.xpmc] + args, capture_output=True, timeout=self.timeout, cwd=cwd or self.work,
                               env=env, stdin=subprocess.DEVNULL)
        except subprocess.TimeoutExpired:
            self.fail(what, args, f"no answer within {self.timeout} s")
            return None
        seconds = time.monotonic() - started
        out = p.stdout.decode("utf-8", "replace")
        err = p.stderr.decode("utf-8", "replace")
        self.codes[p.returncode] = self.codes.get(p.returncode, 0) + 1
        if p.returncode < 0:
            self.fail(what, args, f"ended by signal {signal.Signals(-p.returncode).name}\n{err[-2000:]}")
            return None
        if p.returncode not in (0, 1, 2, 3):
            self.fail(what, args, f"exit code {p.returncode} ({seconds:.1f} s)\n{err[-3000:]}")
            return None
        for bad in BAD_STDERR:
            if bad in err:
                self.fail(what, args, f"'{bad}' on stderr (exit {p.returncode})\n{err[-3000:]}")
                return None
        if p.returncode == 2 and not err.strip():
            self.fail(what, args, "exit code 2 without a message")
            return None
        return p.returncode, out, err

    def fail(self, what, args, why):
        self.failures.append(f"{what}: xpmc {' '.join(args)}: {why}")

    def write(self, name, text):
        path = os.path.join(self.work, name)
        with open(path, "w", encoding="utf-8", errors="surrogateescape", newline="") as f:
            f.write(text)
        return path


def verdicts(doc):
    """(run context, name, text) -> verdict of an xpmc-verify document."""
    out = {}
    runs = doc.get("runs", [])
    for p in doc.get("properties", []):
        run = runs[p["run"]] if isinstance(p.get("run"), int) and p["run"] < len(runs) else {}
        robot = run.get("robot")
        context = json.dumps(robot, sort_keys=True)
        out[(context, p.get("name"), p.get("text"))] = p.get("verdict")
    return out


def compare_verdicts(h, what, args, before, after):
    for key, v in after.items():
        b = before.get(key)
        if b is None or v == b or v == "inconclusive":
            continue
        h.fail(what, args, f"property {key[1] or key[2]!r} ({key[0]}): {b} before the mutation, {v} after")


def read(path):
    with open(path, encoding="utf-8") as f:
        return f.read()


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("xpmc")
    ap.add_argument("source")
    ap.add_argument("work")
    ap.add_argument("--cases", type=int, default=20, help="mutations per input kind")
    ap.add_argument("--seed", type=int, default=20)
    ap.add_argument("--timeout", type=float, default=60)
    a = ap.parse_args()
    src = os.path.abspath(a.source)
    ex = os.path.join(src, "examples")
    seeds = os.path.join(src, "tests", "mutation", "seeds")
    work = os.path.abspath(a.work)
    shutil.rmtree(work, ignore_errors=True)
    os.makedirs(work)
    # scenario files name their neighbours by relative path: keep the layout
    shutil.copytree(os.path.join(ex, "scenarios"), os.path.join(work, "scenarios"))
    h = Harness(os.path.abspath(a.xpmc), src, work, a.timeout)
    rng = random.Random(a.seed)
    light = os.path.join(ex, "light_follower.lulu")
    segregation = os.path.join(ex, "segregation.lulu")
    limits = ["--max-states", "20000", "--time-limit", "20", "--no-progress"]
    started = time.monotonic()

    # The traces to mutate: real ones, written by verify.
    trace_dir = os.path.join(work, "traces")
    for model, props in ((light, ["-p", "no_error", "-p", "reachable motor[m_L] > 0", "-p", "deadlock_free"]),
                         (segregation, ["--robot", "-p", "reachable led == red", "-p", "invariant led != green"])):
        h.run(["verify", model, "--trace-dir", os.path.join(trace_dir, os.path.basename(model))] + props + limits,
              "seed traces")
    traces = []
    for root, _, files in os.walk(trace_dir):
        traces += [(os.path.join(root, f), light if "light" in root else segregation) for f in sorted(files)]

    kinds = {
        "lulu": [(read(light), lambda f: ["verify", f, "-p", "no_error", "-p", "deadlock_free"] + limits),
                 (read(segregation), lambda f: ["verify", f, "--robot", "-p", "counts_fit(255)"] + limits),
                 (read(segregation), lambda f: ["check", "--print", f])],
        "props": [(read(os.path.join(ex, "light_follower.props")), lambda f: ["verify", light, "--props", f, "--json"] + limits),
                  (read(os.path.join(ex, "dispersion.props")),
                   lambda f: ["verify", os.path.join(src, "..", "shared", "corpus", "lulu", "lulu_kilobot_c__test_disperse.lulu"),
                              "--props", f, "--json"] + limits),
                  (read(os.path.join(ex, "segregation_fsm.props")),
                   lambda f: ["verify", "fsm:segregation", "--props", f, "--json"] + limits)],
        "scenario": [(read(os.path.join(ex, "scenarios", n)),
                      lambda f: ["verify", segregation, "--scenario", f, "-p", "no_error", "-p", "deadlock_free"] + limits)
                     for n in ("only_red.toml", "crowd_limited.toml", "two_leaders.toml")],
        "profile": [(read(os.path.join(seeds, "segregation.profile.toml")),
                     lambda f: ["verify", segregation, "--profile", f, "-p", "no_error",
                                "-p", "invariant motion == stop -> led != white"] + limits)],
        "fsm": [(read(os.path.join(ex, "fsm", n)), lambda f: ["verify", f, "-p", "deadlock_free"] + limits)
                for n in ("segregation.toml", "dispersion.toml")],
        "report": [(read(os.path.join(seeds, "light.report.toml")).replace("../../../", src + "/"),
                    lambda f: ["report", f, "-o", os.path.join(work, "report.html")])],
        "trace": [(read(t), (lambda model: lambda f: ["simulate", model, "--replay", f])(m)) for t, m in traces],
    }
    missing = [k for k, v in kinds.items() if not v]
    for k in missing:
        h.fail(k, [], "no seed input")

    # Unmutated verdicts of the property runs, for the comparison.
    baseline = {}
    for index, (text, command) in enumerate(kinds["props"]):
        f = h.write(f"props-seed-{index}.props", text)
        r = h.run(command(f), "props seed")
        if r and r[1].strip():
            try:
                baseline[index] = verdicts(json.loads(r[1]))
            except ValueError:
                h.fail("props seed", command(f), "--json did not print a JSON document")

    for kind, inputs in kinds.items():
        if not inputs:
            continue
        for case in range(a.cases):
            index = rng.randrange(len(inputs))
            text, command = inputs[index]
            suffix = {"lulu": ".lulu", "props": ".props", "trace": ".json"}.get(kind, ".toml")
            f = h.write(f"{kind}-{case}{suffix}", mutate(text, rng))
            args = command(f)
            r = h.run(args, f"{kind} case {case}")
            if r and kind == "props" and index in baseline and r[1].strip():
                try:
                    compare_verdicts(h, f"{kind} case {case}", args, baseline[index], verdicts(json.loads(r[1])))
                except ValueError:
                    h.fail(f"{kind} case {case}", args, "--json did not print a JSON document")

    # Limits: the same properties under random limits and search orders may
    # only become inconclusive.
    for case in range(a.cases):
        index = rng.randrange(len(kinds["props"]))
        if index not in baseline:
            continue
        f = os.path.join(work, f"props-seed-{index}.props")
        args = kinds["props"][index][1](f)
        extra = rng.choice([["--max-states", str(rng.choice([1, 2, 10, 100, 1000]))],
                            ["--max-depth", str(rng.choice([0, 1, 2, 5, 20]))],
                            ["--max-memory", rng.choice(["1K", "64K", "1M"])],
                            ["--search", "dfs"],
                            ["--time-limit", "0.001"]])
        if extra[0] in args:  # the limit replaces the one the command already gives
            at = args.index(extra[0])
            args = args[:at] + args[at + 2:]
        r = h.run(args + extra, f"limits case {case}")
        if r and r[1].strip():
            try:
                compare_verdicts(h, f"limits case {case}", args + extra, baseline[index], verdicts(json.loads(r[1])))
            except ValueError:
                h.fail(f"limits case {case}", args + extra, "--json did not print a JSON document")

    seconds = time.monotonic() - started
    codes = ", ".join(f"{c}: {n}" for c, n in sorted(h.codes.items()))
    print(f"mutation: {h.runs} runs in {seconds:.0f} s, {a.cases} cases per input kind; exit codes {codes}")
    for f in h.failures[:30]:
        print("FAIL " + f)
    if len(h.failures) > 30:
        print(f"... and {len(h.failures) - 30} more")
    passed = h.runs - len(h.failures)
    print(f"{passed} passed, {len(h.failures)} failed")
    return 1 if h.failures else 0


if __name__ == "__main__":
    sys.exit(main())
