#!/usr/bin/env python3
"""The criterion benches of a base commit and of the working tree, timed in alternation.

Usage: python3 benches/ab.py BASE [ROUNDS] [--skip PREFIX ...] [--only PREFIX ...]

Builds the benches of BASE (extracted with `git archive` into target/ab/, built into a
target directory of its own) and of the working tree, then, bench by bench, runs it from
each side ROUNDS times (default 5), the order alternating from round to round, so that the
two sides of a row are measured seconds apart and a change of load on a shared machine
falls on both alike. `--skip` leaves out the benches whose ids (group/function) start with
PREFIX, `--only` keeps only those. Each run has its own CRITERION_HOME, so
target/criterion (the report's tables) is left alone; the time taken is criterion's
median, as in the report.

Prints a Markdown table: per bench, the median time of each side over the rounds and the
median and range of the per-round ratio working tree / base. The peers' rows (kurbo, lyon,
tobj, the dxf crate, the copy floors) run the same code on both sides, so their ratios
show how far the method itself scatters.
"""

import glob
import json
import os
import shutil
import subprocess
import sys
import tempfile

BENCHES = ["conversion", "curves", "parse", "fit"]


def bench_binaries(tree, target):
    """Builds the four bench targets of `tree` into `target`; returns {name: executable}."""
    out = subprocess.run(
        ["cargo", "bench", "--no-run", "--message-format=json"]
        + [a for b in BENCHES for a in ("--bench", b)],
        cwd=tree,
        env={**os.environ, "CARGO_TARGET_DIR": target},
        capture_output=True,
        text=True,
        check=True,
    ).stdout
    bins = {}
    for line in out.splitlines():
        m = json.loads(line)
        if m.get("reason") == "compiler-artifact" and m.get("executable"):
            if "bench" in m["target"]["kind"]:
                bins[m["target"]["name"]] = m["executable"]
    return bins


def listed(binary, tree):
    """The bench ids (group/function) a criterion binary lists."""
    out = subprocess.run(
        [binary, "--bench", "--list"], cwd=tree, capture_output=True, text=True, check=True
    ).stdout
    return [l[: -len(": benchmark")] for l in out.splitlines() if l.endswith(": benchmark")]


def run_bench(binary, tree, ident):
    """Runs one bench of a criterion binary; returns criterion's median in ns."""
    home = tempfile.mkdtemp(prefix="batten-ab-")
    try:
        subprocess.run(
            [binary, "--bench", "--warm-up-time", "0.5", "--measurement-time", "1",
             "--nresamples", "1000", "--noplot", "--exact", ident],
            cwd=tree,
            env={**os.environ, "CRITERION_HOME": home},
            stdout=subprocess.DEVNULL,
            stderr=subprocess.DEVNULL,
            check=True,
        )
        (bench,) = glob.glob(f"{home}/**/new/estimates.json", recursive=True)
        return json.load(open(bench))["median"]["point_estimate"]
    finally:
        shutil.rmtree(home, ignore_errors=True)


def median(v):
    s = sorted(v)
    n = len(s)
    return s[n // 2] if n % 2 else (s[n // 2 - 1] + s[n // 2]) / 2


def fmt_time(ns):
    for unit, k in (("s", 1e9), ("ms", 1e6), ("µs", 1e3)):
        if ns >= k:
            return f"{ns / k:.3g} {unit}"
    return f"{ns:.3g} ns"


def main():
    args = sys.argv[1:]
    picks = {"--skip": [], "--only": []}
    for flag, chosen in picks.items():
        while flag in args:
            i = args.index(flag)
            chosen.append(args[i + 1])
            del args[i : i + 2]
    skip, only = picks["--skip"], picks["--only"]
    base = args[0]
    rounds = int(args[1]) if len(args) > 1 else 5
    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    target = os.path.join(root, "target")
    sha = subprocess.run(
        ["git", "rev-parse", "--short", base], cwd=root, capture_output=True, text=True, check=True
    ).stdout.strip()
    base_tree = os.path.join(target, "ab", sha)
    if not os.path.isdir(base_tree):
        part = base_tree + ".part"
        shutil.rmtree(part, ignore_errors=True)
        os.makedirs(part)
        archive = subprocess.run(["git", "archive", sha], cwd=root, capture_output=True, check=True)
        subprocess.run(["tar", "-x", "-C", part], input=archive.stdout, check=True)
        os.rename(part, base_tree)
    # The base builds into a target directory of its own: cargo names the artifacts of a
    # path package alike wherever the tree lies, so in one directory the two builds would
    # overwrite each other and both sides would run the same binaries.
    sides = {"base": (base_tree, bench_binaries(base_tree, base_tree + "-target")),
             "head": (root, bench_binaries(root, target))}
    rows = []  # (bench id, base times, head times, ratios)
    for bench in BENCHES:
        if sides["base"][1][bench] == sides["head"][1][bench]:
            sys.exit(f"ab: both sides would run {sides['base'][1][bench]}")
        base_ids = listed(sides["base"][1][bench], base_tree)
        for ident in listed(sides["head"][1][bench], root):
            if ident not in base_ids or any(ident.startswith(s) for s in skip):
                continue
            if only and not any(ident.startswith(s) for s in only):
                continue
            t = {"base": [], "head": []}
            for r in range(rounds):
                for side in ["base", "head"] if r % 2 == 0 else ["head", "base"]:
                    tree, bins = sides[side]
                    t[side].append(run_bench(bins[bench], tree, ident))
            rows.append((ident, t["base"], t["head"], [h / b for b, h in zip(t["base"], t["head"])]))
            each = " ".join(f"{b:.4g}/{h:.4g}" for b, h in zip(t["base"], t["head"]))
            print(f"ab: {ident} (base/head ns per round: {each})", file=sys.stderr)
    print(f"base {sha}, {rounds} rounds")
    print("| bench | base median | working tree median | working tree / base, median of the rounds | lowest | highest |")
    print("|---|---|---|---|---|---|")
    for ident, b, h, r in rows:
        print(f"| {ident} | {fmt_time(median(b))} | {fmt_time(median(h))} | "
              f"{median(r):.3f}x | {min(r):.3f}x | {max(r):.3f}x |")


if __name__ == "__main__":
    main()
