#!/usr/bin/env python3
"""Validates every JSON document xpmc writes against schema/xpmc-output.schema.json.

    validate_outputs.py --xpmc XPMC --source-dir SRC --work-dir DIR GROUP

runs the built xpmc over the examples and the fixtures beside this file,
one GROUP of commands at a time (check, simulate, verify, verify_smt, diff,
export, render, report; one ctest test each, tests/schema/CMakeLists.txt),
and checks that

  - every --json document, and every trace file that verify --trace-dir
    writes, is one JSON document with a known `format` that validates
    (jsonschema.Draft202012Validator, after check_schema on the schema);
  - what the schema cannot say holds too: each trace file equals the trace
    the report embeds for it, steps are numbered 1..n, verify's top-level
    properties are those of its runs;
  - each command gives the format and exit code it promises, and the
    variants the inputs were chosen for really occur (a violated property
    with its evidence, findings, every kind of run and trace, ...), so that
    a change of the examples cannot quietly shrink what is covered;
  - the schema rejects mutated documents: a wrong or missing version or
    format, a required top-level key removed, an unknown key added to any
    object, a leaf of the wrong type, an unknown enum value (a verdict, a
    status, a view, ...). These make the test fail when the schema stops
    constraining what it claims to.

Exit codes: 0 passed, 1 failed, 77 skipped (python3-jsonschema missing;
under CI, with CI set, its absence is a failure instead).
"""

import argparse
import importlib.metadata
import json
import os
import re
import shutil
import subprocess
import sys
import time

SKIP = 77

# Keys a document of each format may lack (the emitters add them only in
# some cases). Removing any other top-level key must be rejected.
OPTIONAL_TOP = {
    "xpmc-check": {"model", "canonical", "expanded", "expansion", "expand_error"},
    "xpmc-trace": {"loop_start", "error"},
    "xpmc-robot-trace": {"loop_start"},
    "xpmc-swarm-trace": {"loop_start"},
    "xpmc-export": {"text"},
}
TRACE_FORMATS = {"xpmc-trace", "xpmc-robot-trace", "xpmc-swarm-trace"}

# Enum-valued keys and a value none of them takes.
BAD_ENUM = {
    "verdict": "maybe",
    "kind": "unknown-kind",
    "status": "paused",
    "engine": "quantum",
    "result": "undecided",
    "mode": "fuzzy",
    "led": "purple",
    "motion": "backwards",
    "view": "picture",
    "shown": "pixels",
    "severity": "fatal",
    "equivalence": "weak",
    "limit": "patience",
    "search": "random",
    "theory": "real",
    "trace_side": "C",
    "missing_from": "nowhere",
    "delivery": "carrier-pigeon",
    "class": "no such class",
    "export": "fortran",
    "wildcards": "some-ids",
}


class Checker:
    def __init__(self, args, jsonschema):
        self.args = args
        self.src = os.path.abspath(args.source_dir)
        self.work = os.path.abspath(args.work_dir)
        self.xpmc = os.path.abspath(args.xpmc)
        schema_path = args.schema or os.path.join(self.src, "schema", "xpmc-output.schema.json")
        with open(schema_path, encoding="utf-8") as f:
            self.schema = json.load(f)
        jsonschema.Draft202012Validator.check_schema(self.schema)
        self.validator = jsonschema.Draft202012Validator(self.schema)
        self.failures = []
        self.docs = []  # (label, document): every valid document, for the mutations
        self.calls = 0
        self.validations = 0

    # ------------------------------------------------------------ helpers
    def path(self, *parts):
        return os.path.join(self.src, *parts)

    def fixture(self, name):
        return os.path.join(self.src, "tests", "schema", "fixtures", name)

    def scratch(self, name):
        return os.path.join(self.work, name)

    def fail(self, message):
        self.failures.append(message)
        print(f"FAIL {message}", flush=True)

    def expect(self, condition, message):
        if not condition:
            self.fail(f"not covered: {message}")

    def errors_of(self, document):
        self.validations += 1
        return sorted(self.validator.iter_errors(document), key=lambda e: list(e.absolute_path))

    def validate(self, label, document, expect_format=None):
        if not isinstance(document, dict):
            self.fail(f"{label}: not a JSON object")
            return False
        fmt = document.get("format")
        if expect_format is not None and fmt not in (expect_format if isinstance(expect_format, set)
                                                      else {expect_format}):
            self.fail(f"{label}: format {fmt!r}, expected {expect_format!r}")
        errors = self.errors_of(document)
        if errors:
            self.fail(f"{label}: {len(errors)} schema error(s) (format {fmt!r}):")
            for e in errors[:8]:
                where = "/".join(str(p) for p in e.absolute_path) or "(top)"
                print(f"    at {where}: {e.message[:400]}")
            return False
        # what the schema cannot say about a trace: its steps are numbered 1..n, a lasso's loop
        # starts at one of them
        for node in walk_objects(document):
            if node.get("format") in TRACE_FORMATS:
                numbers = [step.get("step", step.get("tick")) for step in node["steps"]]
                if numbers != list(range(1, len(numbers) + 1)):
                    self.fail(f"{label}: a {node['format']} whose steps are numbered {numbers[:10]}...")
                if node.get("loop_start", 0) > len(numbers):
                    self.fail(f"{label}: a {node['format']} whose loop starts after its last step")
        self.docs.append((label, document))
        return True

    def run(self, args, codes, expect_format, label=None):
        """Runs xpmc ARGS; its stdout must be one JSON document that validates."""
        label = label or "xpmc " + " ".join(os.path.relpath(a, self.src) if a.startswith(self.src) else a
                                           for a in args)
        start = time.monotonic()
        p = subprocess.run([self.xpmc, *args], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                           cwd=self.work, timeout=self.args.timeout)
        self.calls += 1
        seconds = time.monotonic() - start
        print(f"  {seconds:6.2f} s  exit {p.returncode}  {label}", flush=True)
        if p.returncode not in codes:
            self.fail(f"{label}: exit {p.returncode}, expected {sorted(codes)}; stderr:\n{p.stderr[-2000:]}")
            return None
        try:
            document = json.loads(p.stdout)
        except json.JSONDecodeError as e:
            self.fail(f"{label}: stdout is not one JSON document ({e}); it begins:\n{p.stdout[:500]}")
            return None
        return document if self.validate(label, document, expect_format) else None

    def trace_files(self, directory, documents=()):
        """Validates every trace in DIRECTORY; each must equal the trace embedded where the report names it."""
        embedded = {}
        for d in documents:
            for node in walk_objects(d):
                if "trace_file" in node and "trace" in node:
                    embedded[os.path.abspath(os.path.join(self.work, node["trace_file"]))] = node["trace"]
        names = sorted(os.listdir(directory)) if os.path.isdir(directory) else []
        formats = set()
        for name in names:
            full = os.path.join(directory, name)
            with open(full, encoding="utf-8") as f:
                try:
                    trace = json.load(f)
                except json.JSONDecodeError as e:
                    self.fail(f"{full}: not JSON: {e}")
                    continue
            if self.validate(f"trace file {os.path.relpath(full, self.work)}", trace, TRACE_FORMATS):
                formats.add(trace["format"])
            if documents and full in embedded and embedded[full] != trace:
                self.fail(f"{full}: differs from the trace the report embeds for it")
            if documents and full not in embedded:
                self.fail(f"{full}: no trace_file of the report names it")
        return names, formats

    # ------------------------------------------------------------ mutations
    def rejects(self, label, document, what):
        self.validations += 1
        if self.validator.is_valid(document):
            self.fail(f"the schema accepts {label} with {what}")
            return False
        return True

    def mutations(self):
        """Every mutation below must be rejected; returns how many were tried."""
        tried = 0
        # per document: its version, its format, each required top-level key
        for label, doc in self.docs:
            fmt = doc["format"]
            for what, change in (
                    ("version + 1", lambda d: d.__setitem__("version", d["version"] + 1)),
                    ("version as a string", lambda d: d.__setitem__("version", str(d["version"]))),
                    ("an unknown format", lambda d: d.__setitem__("format", "xpmc-nonsense")),
                    ("no format", lambda d: d.pop("format")),
                    ("an unknown top-level key", lambda d: d.__setitem__("surplus_key", 1))):
                m = dict(doc)
                change(m)
                tried += 1
                self.rejects(label, m, what)
            for key in doc:
                if key in OPTIONAL_TOP.get(fmt, set()) or key in ("format",):
                    continue
                m = dict(doc)
                del m[key]
                tried += 1
                self.rejects(label, m, f"its required key '{key}' removed")
        # every kind of nested object and leaf, once: in the smallest document that has it (a
        # trace embedded in a report counts as the trace it is, so its trace file is used)
        smallest = {}
        for index, (label, doc) in enumerate(self.docs):
            size = len(json.dumps(doc))
            for path, value in walk(doc):
                key = pattern_key(doc, path)
                if key not in smallest or smallest[key][0] > size:
                    smallest[key] = (size, index, path, value)
        for _, (_, index, path, value) in sorted(smallest.items(), key=lambda kv: str(kv[0])):
            label, doc = self.docs[index]
            where = "/".join(str(p) for p in path) or "(top)"
            if isinstance(value, dict) and path:
                tried += 1
                self.rejects(label, with_value(doc, path, {**value, "surplus_key": 1}), f"an unknown key in {where}")
            leaf = {str: 12345, bool: "yes", int: "7", float: "7.5"}
            if type(value) in leaf and path:
                tried += 1
                self.rejects(label, with_value(doc, path, leaf[type(value)]),
                             f"{where} of the wrong type ({type(value).__name__})")
            if isinstance(value, str) and path and isinstance(path[-1], str) and path[-1] in BAD_ENUM:
                tried += 1
                self.rejects(label, with_value(doc, path, BAD_ENUM[path[-1]]),
                             f"an unknown value '{BAD_ENUM[path[-1]]}' at {where}")
        # traces embedded in reports are checked there too, each as the format its run asks for
        for label, doc in self.docs:
            if doc["format"] in TRACE_FORMATS:
                continue
            first = {}
            for path, value in walk(doc):
                # (verify's top-level `properties` repeat those of its runs: group_verify checks that)
                if path and path[-1] == "trace" and isinstance(value, dict) and "format" in value and \
                        not (doc["format"] == "xpmc-verify" and path[0] == "properties"):
                    first.setdefault(value["format"], (path, value))
            for fmt, (path, trace) in sorted(first.items()):
                where = "/".join(str(p) for p in path)
                for what, bad in (("no steps", {k: v for k, v in trace.items() if k != "steps"}),
                                  ("version 99", {**trace, "version": 99})):
                    tried += 1
                    self.rejects(label, with_value(doc, path, bad), f"the trace at {where} with {what}")
                for other, (_, replacement) in sorted(first.items()):
                    if other != fmt:
                        tried += 1
                        self.rejects(label, with_value(doc, path, replacement),
                                     f"an {other} in place of the {fmt} at {where}")
        return tried


def walk(node, path=()):
    yield path, node
    if isinstance(node, dict):
        for k, v in node.items():
            yield from walk(v, path + (k,))
    elif isinstance(node, list):
        for i, v in enumerate(node):
            yield from walk(v, path + (i,))


def walk_objects(node):
    for _, v in walk(node):
        if isinstance(v, dict):
            yield v


def pattern_of(path):
    return tuple("*" if isinstance(p, int) else p for p in path)


def pattern_key(document, path):
    """(format, pattern) of the node at PATH, relative to the innermost trace around it."""
    fmt, start, node = document.get("format"), 0, document
    for i, p in enumerate(path):
        node = node[p]
        if isinstance(node, dict) and node.get("format") in TRACE_FORMATS and i + 1 < len(path):
            fmt, start = node["format"], i + 1
    return fmt, pattern_of(path[start:])


def with_value(document, path, value):
    """A copy of DOCUMENT with the node at PATH replaced (the rest shared, not copied)."""
    if not path:
        return value
    head = path[0]
    if isinstance(document, dict):
        out = dict(document)
    else:
        out = list(document)
    out[head] = with_value(document[head], path[1:], value)
    return out


def values(documents, key):
    """Every value of KEY anywhere in DOCUMENTS."""
    out = []
    for d in documents:
        for node in walk_objects(d):
            if key in node:
                out.append(node[key])
    return out


# ---------------------------------------------------------------- groups

def group_check(c):
    docs = []
    ok = {0}
    bad = {2}
    lf = c.path("examples", "light_follower.lulu")
    for args, codes in (
            ([lf], ok),
            ([c.path("examples", "segregation.lulu"), "--print"], ok),
            ([c.fixture("wildcard_swarm.lulu"), "--expand", "--robots", "2"], ok),
            ([c.fixture("wildcard_swarm.lulu"), "--expand"], bad),
            ([c.fixture("errors.lulu")], bad),
            ([c.fixture("errors.lulu"), "--strict"], bad),
            ([c.fixture("unparsable.lulu")], bad),
            ([c.scratch("no-such-file.lulu")], bad)):
        d = c.run(["check", *args, "--json"], codes, "xpmc-check")
        if d:
            docs.append(d)
    c.expect({"ok", "error"} <= set(values(docs, "status")), "check statuses ok and error")
    for key in ("canonical", "expanded", "expand_error", "error"):
        c.expect(any(key in d for d in docs), f"check --json with '{key}'")
    c.expect(any("model" not in d and "diagnostics" in d for d in docs), "a check document without a model")
    c.expect(any(d.get("model", {}).get("kind") == "swarm" for d in docs), "a P swarm's summary")
    c.expect(any(n.get("notes") for n in walk_objects(docs) if "severity" in n), "a diagnostic with notes")
    c.expect({"error", "warning"} <= set(values(docs, "severity")), "error and warning diagnostics")


def group_simulate(c):
    docs = []
    for args, codes in (
            ([c.path("examples", "light_follower.lulu")], {0}),
            ([c.path("examples", "segregation.lulu"), "--steps", "5"], {0}),
            ([c.fixture("conflict.lulu")], {1}),
            ([c.fixture("wildcard_swarm.lulu"), "--robots", "3", "--id", "1", "--wildcards", "every-other-id",
              "--mode", "formal", "--seed", "7", "--steps", "20"], {0, 1})):
        d = c.run(["simulate", *args, "--json"], codes, "xpmc-trace")
        if d:
            docs.append(d)
    c.expect({"halted", "step-limit", "error"} <= set(values(docs, "result")), "simulate results")
    c.expect(any(d.get("expansion", {}).get("used") for d in docs), "a simulation with wildcards")
    c.expect(any("error" in s for d in docs for s in d.get("steps", [])), "an error step")


def verify(c, name, args, codes):
    """verify --json --trace-dir; the report and its trace files."""
    trace_dir = c.scratch(f"traces-{name}")
    shutil.rmtree(trace_dir, ignore_errors=True)
    d = c.run(["verify", *args, "--json", "--no-progress", "--trace-dir", trace_dir], codes, "xpmc-verify")
    # what the schema cannot say: the top-level properties are those of the runs, in order, each
    # naming its run
    if d and d["properties"] != [p for r in d["runs"] for p in r["properties"]]:
        c.fail(f"verify {name}: the top-level properties are not those of the runs")
    if d and any(p["run"] != i for i, r in enumerate(d["runs"]) for p in r["properties"]):
        c.fail(f"verify {name}: a property's run is not the run it is in")
    names, formats = c.trace_files(trace_dir, [d] if d else [])
    return d, names, formats


def group_verify(c):
    ex = lambda *p: c.path("examples", *p)
    sc = lambda n: ex("scenarios", n)
    docs, trace_formats = [], set()
    for name, args, codes in (
            # the colony alone, the robot (free inputs, a scenario) and a swarm, in one report
            ("runs", [ex("segregation.lulu"), "--props", c.fixture("runs.props")], {1}),
            # findings: a count past --count-bound and past 255, each with its trace
            ("findings", [c.fixture("grow.lulu")], {1}),
            # a counterexample ending in an error step, depth-first
            ("conflict", [c.fixture("conflict.lulu"), "--search", "dfs"], {1}),
            # a limit: inconclusive
            ("limit", [ex("light_follower.lulu"), "--max-depth", "1", "--count-bound", "7"], {3}),
            # a colony with wildcards
            ("wildcards", [c.fixture("wildcard_swarm.lulu"), "--robots", "2", "-p", "reachable halted",
                           "--mode", "formal"], {0, 1}),
            # a colony robot with sensor answers
            ("answers", [ex("light_follower.lulu"), "--robot", "-p", "reachable motion[m_S] > 0"], {0}),
            # FSMs: a lasso of one robot, a swarm's witness, a sensor's answers
            ("fsm", [ "fsm:segregation", "-p", "recv_red_starves: latency recv[R] ~> led == red"], {1}),
            ("fsm-swarm", ["fsm:segregation", "--scenario", sc("two_leaders.toml"),
                           "-p", "reachable robot[3].led == red", "-p", "invariant robot[4].led != green"], {1}),
            ("fsm-sensor", [ex("fsm", "dispersion.toml"), "-p", "reachable led == white"], {0})):
        d, names, formats = verify(c, name, args, codes)
        if d:
            docs.append(d)
            trace_formats |= formats
            c.expect(names or name == "limit", f"trace files of verify {name}")
    runs = [r for d in docs for r in d["runs"]]
    c.expect(any(r["robot"] is None for r in runs), "a colony run")
    c.expect(any(r["robot"] and not r["robot"]["swarm"] for r in runs), "a robot run")
    c.expect(any(r["robot"] and r["robot"]["swarm"] for r in runs), "a swarm run")
    c.expect(any(len(d["runs"]) >= 4 for d in docs), "a report of several runs")
    c.expect(trace_formats == TRACE_FORMATS, f"trace files of every format (got {sorted(trace_formats)})")
    c.expect({"holds", "violated", "inconclusive"} <= set(values(docs, "verdict")), "every verdict")
    c.expect({"path", "lasso", "error"} <= set(v for v in values(docs, "result") if v not in
                                                ("holds", "violated", "inconclusive")), "trace results")
    c.expect({"bound-exceeded", "firmware-overflow"} <= {f["kind"] for r in runs for f in r["findings"]},
             "both kinds of finding")
    c.expect(any(r["exploration"]["limit"] for r in runs), "an exploration stopped by a limit")
    c.expect(any("latency" in p for d in docs for p in d["properties"]), "latency figures")
    c.expect(any(p["verdict"] == "violated" and p["evidence"] for d in docs for p in d["properties"]),
             "a violated property with its evidence")
    c.expect(any(d.get("controller") == "fsm" for d in docs), "an FSM's report")
    answers = [a for given in values(docs, "answers") for a in given]
    c.expect(any("sensor" in a for a in answers) and any("agent" in a for a in answers),
             "sensor answers of an FSM and of a colony")


def group_verify_smt(c):
    ex = lambda *p: c.path("examples", *p)
    sc = lambda n: ex("scenarios", n)
    smt = ["--depth", "3"]
    docs, trace_formats = [], set()
    for name, args, codes in (
            ("smt-colony", [c.fixture("conflict.lulu"), "--engine", "smt", *smt], {1}),
            ("smt-induction", [c.fixture("conflict.lulu"), "--engine", "smt", *smt, "--induction",
                               "-p", "invariant first[p] + second[p] <= 2"], {0}),
            ("both-colony", [c.fixture("conflict.lulu"), "--engine", "both", *smt, "-p", "no_error",
                             "-p", "reachable halted"], {1}),
            ("smt-fsm", ["fsm:segregation", "--engine", "smt", *smt, "--theory", "bv",
                         "-p", "reach_red: reachable led == red", "-p", "invariant sent[*] <= 1"], {3}),
            ("both-robot", [ex("light_follower.lulu"), "--robot", "--engine", "both", *smt,
                            "-p", "invariant motion[m_S] == 0", "-p", "reachable led_rgb[c_G] > 0"], {1}),
            ("smt-swarm", ["fsm:segregation", "--scenario", sc("two_leaders.toml"), "--engine", "smt", *smt,
                           "-p", "reachable robot[4].led == green"], {0}),
            ("both-swarm", [ex("segregation.lulu"), "--scenario", sc("crowd_limited.toml"), "--engine", "both",
                            *smt, "-p", "counts_fit(1)"], {1})):
        d, names, formats = verify(c, name, args, codes)
        if d:
            docs.append(d)
            trace_formats |= formats
    runs = [r for d in docs for r in d["runs"]]
    c.expect({"smt", "both"} <= {d["engine"] for d in docs}, "engines smt and both")
    c.expect(any(r["engine"] == "smt" and r["robot"] is None for r in runs), "an smt run of a colony")
    c.expect(any(r["engine"] == "smt" and r["robot"] and not r["robot"]["swarm"] for r in runs), "an smt robot run")
    c.expect(any(r["engine"] == "smt" and r["robot"] and r["robot"]["swarm"] for r in runs), "an smt swarm run")
    c.expect(any(e.get("engine") == "smt" for d in docs for p in d["properties"] for e in p["evidence"]),
             "evidence the SMT engine found")
    c.expect(any(p["smt"]["diameter"] is not None for d in docs for p in d["properties"] if "smt" in p),
             "an SMT result with its diameter")
    c.expect(trace_formats == TRACE_FORMATS, f"SMT traces of every format (got {sorted(trace_formats)})")


def group_diff(c):
    ex = lambda *p: c.path("examples", *p)
    docs = []
    for args, codes in (
            ([ex("segregation.lulu"), "fsm:segregation", "--scenario", ex("scenarios", "only_red.toml"),
              "--assume", "slow", "--assume", c.fixture("only_green.toml")], {1}),
            ([ex("fsm", "segregation.toml"), "fsm:segregation", "--observe", "led,motion"], {0}),
            ([ex("segregation.lulu"), "fsm:segregation", "--max-states", "10", "--no-latency",
              "-e", "trace", "-e", "strong"], {3})):
        d = c.run(["diff", *args, "--json"], codes, "xpmc-diff")
        if d:
            docs.append(d)
    c.expect(any(len(d["parts"]) >= 3 for d in docs), "a diff with assumptions")
    c.expect({"equivalent", "not equivalent", "inconclusive"} <= set(values(docs, "verdict")), "every diff verdict")
    verdicts = [v for part in values(docs, "verdicts") for v in part]
    c.expect(any("formula" in v and "trace" in v for v in verdicts), "a distinguishing trace and formula")
    c.expect(any(v is None for s in values(docs, "minimised") for v in s.values()), "a minimisation past a limit")
    c.expect({"colony", "FSM", "built-in FSM"} <= set(values(docs, "kind")), "every controller kind")


def group_export(c):
    docs = []
    out = c.scratch("light_follower.pml")
    d = c.run(["export", "promela", c.path("examples", "light_follower.lulu"), "-o", out, "--no-assert",
               "--end-label", "--json"], {0}, "xpmc-export")
    if d:
        docs.append(d)
        size = os.path.getsize(out) if os.path.exists(out) else -1
        if d["bytes"] != size or d["output"] != out:
            c.fail(f"export: the summary says {d['bytes']} bytes to {d['output']}; {out} has {size}")
    d = c.run(["export", "promela", c.fixture("wildcard_swarm.lulu"), "--robots", "2", "--print-states", "--json"],
              {0}, "xpmc-export")
    if d:
        docs.append(d)
        if d.get("text") is None or len(d["text"].encode()) != d["bytes"] or d["text"].count("\n") != d["lines"]:
            c.fail("export without -o: the text in the summary does not match its bytes and lines")
    c.expect(any(d["output"] is None for d in docs) and any(d["output"] for d in docs), "export to stdout and -o")
    # export firmware: written and verified, and written --unverified (exit 1: a property is violated)
    d = c.run(["export", "firmware", c.path("examples", "segregation.lulu"), "--props",
               c.path("examples", "segregation.firmware.props"), "-o", c.scratch("firmware"), "--json"],
              {0}, "xpmc-firmware")
    if d:
        c.expect(d["verified"] and d["result"] == "holds", "export firmware of the segregation colony: verified")
        for f in d["files"]:
            path = os.path.join(d["output"], f["name"])
            if not os.path.exists(path) or os.path.getsize(path) != f["bytes"]:
                c.fail(f"export firmware: {path} is not the {f['bytes']} bytes the summary says")
    d = c.run(["export", "firmware", c.path("examples", "light_follower.lulu"), "--props",
               c.path("examples", "light_follower.props"), "--unverified", "-o", c.scratch("firmware_lf"), "--json"],
              {1}, "xpmc-firmware")
    if d:
        c.expect(not d["verified"] and d["result"] == "violated", "export firmware --unverified: not verified")


def render_views(c):
    """The --view values `xpmc render --help` lists."""
    p = subprocess.run([c.xpmc, "render", "--help"], stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    m = re.search(r"--view\s+TEXT:\{([^}]*)\}", p.stdout)
    if not m:
        c.fail("render --help lists no --view values")
        return []
    return [v.strip() for v in m.group(1).split(",") if v.strip()]


def group_render(c):
    ex = lambda *p: c.path("examples", *p)
    only_red = ["--scenario", ex("scenarios", "only_red.toml")]
    # a trace to highlight: a simulation, written to a file
    trace = c.scratch("light_follower.trace.json")
    p = subprocess.run([c.xpmc, "simulate", ex("light_follower.lulu"), "--json"], stdout=subprocess.PIPE, text=True)
    with open(trace, "w", encoding="utf-8") as f:
        f.write(p.stdout)
    inputs = {
        "structure": [[ex("segregation.lulu"), "-o", c.scratch("structure.svg")]],
        "fsm": [["fsm:segregation", "-o", c.scratch("fsm.dot")]],
        "states": [[ex("light_follower.lulu"), "--trace", trace, "-o", c.scratch("states.svg")],
                   [ex("segregation.lulu"), *only_red, "-o", c.scratch("states-robot.svg")],
                   [ex("segregation.lulu"), *only_red, "--max-nodes", "3", "--max-edges", "3",
                    "-o", c.scratch("states-levels.dot")],
                   ["fsm:segregation", "--scenario", ex("scenarios", "two_leaders.toml"),
                    "-o", c.scratch("states-swarm.dot")]],
        "quotient": [["fsm:segregation", "-o", c.scratch("quotient.svg")],
                     [ex("segregation.lulu"), *only_red, "--equivalence", "trace", "-o", c.scratch("quotient2.dot")]],
        "diff": [[ex("segregation.lulu"), "--against", "fsm:segregation", *only_red, "-o", c.scratch("diff.svg")],
                 [ex("fsm", "segregation.toml"), "--against", "fsm:segregation", *only_red,
                  "-o", c.scratch("diff-same.dot")]],
    }
    views = render_views(c)
    c.expect(set(inputs) <= set(views), f"the views of render --help ({views})")
    docs = []
    for view in views:
        runs = inputs.get(view)
        if runs is None:
            # a view this test does not know yet: the most likely inputs, the first that renders
            runs = [[spec, "-o", c.scratch(f"{view}.dot")] for spec in ("fsm:segregation", ex("segregation.lulu"))]
            print(f"  (no inputs known for view '{view}': trying {len(runs)} guesses)")
        drawn = 0
        for args in runs:
            args = ["render", *args, "--view", view, "--json"]
            if view not in inputs and subprocess.run([c.xpmc, *args], stdout=subprocess.DEVNULL,
                                                     stderr=subprocess.DEVNULL, cwd=c.work).returncode != 0:
                continue
            d = c.run(args, {0}, "xpmc-render")
            if d:
                drawn += 1
                docs.append(d)
                out = d["output"]
                size = os.path.getsize(os.path.join(c.work, out)) if os.path.exists(os.path.join(c.work, out)) else -1
                if size != d["bytes"]:
                    c.fail(f"render --view {view}: the summary says {d['bytes']} bytes, {out} has {size}")
        c.expect(drawn, f"a render --json of view '{view}'")
    c.expect({"states", "components", "levels"} <= set(values(docs, "shown")), "every 'shown' of the states view")
    c.expect(any(d.get("trace") for d in docs) and any(d.get("view") == "diff" and d["trace"] is None
                                                       for d in docs), "diff views with and without a trace")


def group_report(c):
    p = subprocess.run([c.xpmc, "--help"], stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    if not re.search(r"^\s+report\s", p.stdout, re.M):
        print("xpmc has no report command: nothing to validate")
        return
    d = c.run(["report", c.fixture("report.toml"), "-o", c.scratch("report.html"), "--no-date", "--json"], {1},
              "xpmc-report")
    if d:
        size = os.path.getsize(c.scratch("report.html")) if os.path.exists(c.scratch("report.html")) else -1
        if size != d["bytes"]:
            c.fail(f"report: the summary says {d['bytes']} bytes, the page has {size}")
        c.expect(d["compare"] is not None and d["violated"] >= 1 and d["holds"] >= 1, "a report with a comparison")


GROUPS = {
    "check": group_check,
    "simulate": group_simulate,
    "verify": group_verify,
    "verify_smt": group_verify_smt,
    "diff": group_diff,
    "export": group_export,
    "render": group_render,
    "report": group_report,
}


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--xpmc", required=True, help="the xpmc binary")
    ap.add_argument("--source-dir", required=True, help="the repository (examples/, schema/, tests/schema/)")
    ap.add_argument("--work-dir", required=True, help="a scratch directory (emptied first)")
    ap.add_argument("--schema", help="the schema (default: SOURCE/schema/xpmc-output.schema.json)")
    ap.add_argument("--timeout", type=float, default=240, help="seconds per xpmc call")
    ap.add_argument("group", choices=sorted(GROUPS))
    args = ap.parse_args()
    try:
        import jsonschema
    except ImportError:
        why = f"{sys.executable} has no jsonschema module (Debian: python3-jsonschema)"
        if os.environ.get("CI"):
            print(f"validate_outputs: FAIL {why}, and CI is set")
            return 1
        print(f"validate_outputs: skipped: {why}")
        return SKIP
    shutil.rmtree(args.work_dir, ignore_errors=True)
    os.makedirs(args.work_dir)
    start = time.monotonic()
    c = Checker(args, jsonschema)
    print(f"validate_outputs {args.group}: jsonschema {importlib.metadata.version('jsonschema')}, "
          f"schema {c.schema.get('$id')}", flush=True)
    GROUPS[args.group](c)
    if not c.docs:
        c.fail("no document validated")
    tried = c.mutations()
    print(f"validate_outputs {args.group}: {c.calls} xpmc calls, {len(c.docs)} documents valid, "
          f"{tried} mutations tried, {c.validations} validations in {time.monotonic() - start:.1f} s")
    if c.failures:
        print(f"validate_outputs {args.group}: FAILED ({len(c.failures)} failure(s))")
        return 1
    print(f"validate_outputs {args.group}: passed")
    return 0


if __name__ == "__main__":
    sys.exit(main())
