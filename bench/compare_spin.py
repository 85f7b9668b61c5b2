#!/usr/bin/env python3
"""xpmc verify against SPIN's pan, side by side, on one scalable model family.

The family (tests/support/workload.hpp, swarm_family_text): a P swarm of k copies of
one small colony (a single agent that takes one of the two tokens of the
shared global environment, holds it for a while and gives it back, with
choices on the way), k = 1..K. Every model is
checked for no_error and deadlock_free by xpmc (its explicit explorer, BFS)
and by pan built from `xpmc export promela` (-O2 -DSAFETY, then with
-DCOLLAPSE too), with the same memory budget for both (--memory-mb: xpmc's
--max-memory over its search structures, pan's -DMEMLIM over everything it
allocates). The state counts must agree (the script stops otherwise).

Usage: bench/compare_spin.py [--xpmc build/release/cli/xpmc] [--max-k 8]
                             [--bench-bin build/release/bench/xpmc_explore_bench]
                             [--memory-mb 1024] [--work bench-work/spin]
Prints a Markdown table (the one recorded in bench/README.md).
"""
import argparse
import json
import os
import re
import shutil
import subprocess
import sys
import time


def family(bench_bin, k):
    """The k-copy swarm, as Lulu text: tests/support/workload.hpp's swarm_family_text,
    printed by the explorer benchmark, so that one source defines it."""
    p = subprocess.run([bench_bin, f"--print_family={k}"], capture_output=True, text=True)
    if p.returncode != 0:
        sys.exit(f"{bench_bin} --print_family={k} failed:\n{p.stderr}")
    return p.stdout


def run(cmd, cwd=None, timeout=None):
    start = time.perf_counter()
    p = subprocess.run(cmd, cwd=cwd, capture_output=True, text=True, timeout=timeout)
    return p, time.perf_counter() - start


def xpmc_run(xpmc, model, memory_mb, timeout):
    p, wall = run([xpmc, "verify", model, "-p", "no_error", "-p", "deadlock_free", "--json", "--no-progress",
                   "--max-memory", f"{memory_mb}M"], timeout=timeout)
    if p.returncode not in (0, 1, 3):
        sys.exit(f"xpmc failed on {model}:\n{p.stderr}")
    doc = json.loads(p.stdout)
    e = doc["runs"][0]["exploration"]
    return {
        "states": e["states"], "complete": e["complete"], "limit": e["limit"],
        "seconds": e["seconds"], "wall": wall,
        "bytes_per_state": e["memory_bytes"] / max(1, e["states"]),
        "peak_rss": e["peak_rss_bytes"],
        "verdicts": [p_["verdict"] for p_ in doc["properties"]],
    }


def pan_build(work, pml, flags, memory_mb):
    p, _ = run(["spin", "-a", os.path.basename(pml)], cwd=work)
    if p.returncode != 0:
        sys.exit(f"spin -a failed:\n{p.stdout}{p.stderr}")
    exe = os.path.abspath(os.path.join(work, "pan" + "".join(f.replace("-D", "_") for f in flags)))
    p, _ = run(["cc", "-O2", "-DSAFETY", f"-DMEMLIM={memory_mb}", *flags, "-o", exe, "pan.c"], cwd=work)
    if p.returncode != 0:
        sys.exit(f"cc pan.c failed:\n{p.stderr}")
    return exe


def pan_run(exe, work, timeout, expected_states):
    # -m: a depth-first trail can be as long as there are states (pan
    # reserves its stack for it up front); -w: a hash table of about one slot
    # per state, as pan advises (its table does not grow); -c0: do not stop
    # at errors.
    depth = min(max(expected_states * 64, 100_000), 10_000_000)  # atomic steps count too
    width = max(10, (expected_states - 1).bit_length())
    p, wall = run([exe, f"-m{depth}", "-c0", f"-w{width}"], cwd=work, timeout=timeout)
    text = p.stdout + p.stderr
    stored = re.search(r"(\d+) states, stored", text)
    mem = re.search(r"([\d.]+)\s+total actual memory usage", text)
    # what the stored states take: their storage and the hash table (the
    # DFS stack that -m reserves is left out, as xpmc's BFS needs none)
    states_mb = re.search(r"([\d.]+)\s+actual memory usage for states", text)
    hash_mb = re.search(r"([\d.]+)\s+memory used for hash table", text)
    elapsed = re.search(r"pan: elapsed time ([\d.e+-]+) seconds", text)
    out_of_memory = "out of memory" in text or "reached -DMEMLIM bound" in text
    if "max search depth too small" in text:
        sys.exit(f"{exe}: max search depth too small")
    return {
        "states": int(stored.group(1)) if stored else None,
        "memory_mb": float(mem.group(1)) if mem else None,
        "store_mb": (float(states_mb.group(1)) if states_mb else 0) + (float(hash_mb.group(1)) if hash_mb else 0),
        "seconds": float(elapsed.group(1)) if elapsed else wall,
        "wall": wall,
        "out_of_memory": out_of_memory,
        "errors": int(re.search(r"errors: (\d+)", text).group(1)) if re.search(r"errors: (\d+)", text) else None,
    }


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--xpmc", default="build/release/cli/xpmc")
    ap.add_argument("--max-k", type=int, default=8)
    ap.add_argument("--min-k", type=int, default=1)
    ap.add_argument("--bench-bin", default="build/release/bench/xpmc_explore_bench",
                    help="the explorer benchmark, which prints the model family")
    ap.add_argument("--memory-mb", type=int, default=1024)
    ap.add_argument("--timeout", type=float, default=900)
    ap.add_argument("--work", default="bench-work/spin")
    args = ap.parse_args()
    if not shutil.which("spin") or not shutil.which("cc"):
        sys.exit("needs spin and cc (Debian packages spin, build-essential)")
    os.makedirs(args.work, exist_ok=True)
    rows = []
    print(f"memory budget {args.memory_mb} MiB for each tool; pan -O2 -DSAFETY (-DCOLLAPSE), xpmc BFS")
    print("B/state: xpmc's store, table, parents and kinds; pan's state storage and hash table\n")
    print("| k | states | xpmc states/s | pan states/s | collapse states/s | xpmc B/state | pan B/state |"
          " collapse B/state | speed xpmc/pan | memory pan/xpmc |")
    print("|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|")
    for k in range(args.min_k, args.max_k + 1):
        work = os.path.join(args.work, f"k{k}")
        os.makedirs(work, exist_ok=True)
        model = os.path.join(work, "swarm.lulu")
        with open(model, "w") as f:
            f.write(family(args.bench_bin, k))
        pml = os.path.join(work, "swarm.pml")
        p, _ = run([args.xpmc, "export", "promela", model, "-o", pml])
        if p.returncode != 0:
            sys.exit(f"export failed:\n{p.stderr}")
        x = xpmc_run(args.xpmc, model, args.memory_mb, args.timeout)
        plain = pan_run(pan_build(work, pml, [], args.memory_mb), work, args.timeout, x["states"])
        collapse = pan_run(pan_build(work, pml, ["-DCOLLAPSE"], args.memory_mb), work, args.timeout, x["states"])

        def rate(states, seconds):
            return f"{states / seconds:,.0f}" if states and seconds > 0 else "-"

        def per_state(total_bytes, states):
            return f"{total_bytes / states:.1f}" if states and total_bytes else "-"

        note = []
        if not x["complete"]:
            note.append(f"xpmc stopped at {x['limit']}")
        if plain["out_of_memory"]:
            note.append("pan out of memory")
        if collapse["out_of_memory"]:
            note.append("pan -DCOLLAPSE out of memory")
        agree = x["complete"] and not plain["out_of_memory"] and plain["states"] == x["states"]
        if x["complete"] and not plain["out_of_memory"] and not agree:
            sys.exit(f"k={k}: xpmc stores {x['states']} states, pan {plain['states']}: the engines disagree")
        pan_bytes = plain["store_mb"] * 1048576 if plain["store_mb"] else None
        col_bytes = collapse["store_mb"] * 1048576 if collapse["store_mb"] else None
        xr = x["states"] / x["seconds"] if x["seconds"] > 0 else 0
        pr = plain["states"] / plain["seconds"] if plain["states"] and plain["seconds"] > 0 else 0
        speed = f"{xr / pr:.2f}" if pr else "-"
        memory = f"{(pan_bytes / plain['states']) / x['bytes_per_state']:.2f}" if pan_bytes and plain["states"] else "-"
        print(f"| {k} | {x['states']:,}{' (' + '; '.join(note) + ')' if note else ''} | {rate(x['states'], x['seconds'])}"
              f" | {rate(plain['states'], plain['seconds'])} | {rate(collapse['states'], collapse['seconds'])}"
              f" | {x['bytes_per_state']:.1f} | {per_state(pan_bytes, plain['states'])}"
              f" | {per_state(col_bytes, collapse['states'])} | {speed} | {memory} |", flush=True)
        rows.append((k, x, plain, collapse))
    return 0


if __name__ == "__main__":
    sys.exit(main())
