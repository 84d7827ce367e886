#!/usr/bin/env python3
"""The mutation fuzzer of the `batten` command (issue "Bounded work at any magnitude").

Takes the sample files (formats/) and the shared corpus (svg, svg-structure, obj, gltf,
dxf; files up to 256 KiB), mutates one at a time (byte flips, truncation, a number token
replaced by a hostile number: 1e20, 1e308, 5e-324, -0, nan, inf, 4294967296; a line
duplicated or deleted), and runs on each mutant `batten convert` to svg, obj, glb, dxf
and R12 dxf, and `batten inspect`. It reports as a find:
  - an exit that is not 0, 1 or 2 (a panic exits 101, a signal is negative),
  - a run over 10 s (killed),
  - an output of a run that exited 0 which batten cannot read back (`batten convert` of it
    fails or runs over 10 s).
Finds are kept in fuzz/mutate-finds/ (the mutant, and a line saying what happened).

Usage: python3 fuzz/mutate.py --minutes 30 [--batten target/release/batten] [--seed N]
Standard library only.
"""

import argparse
import os
import random
import re
import subprocess
import sys
import tempfile
import time

HOSTILE = [b"1e20", b"99999999999999999999", b"1e308", b"-1e308", b"5e-324", b"-0",
           b"nan", b"inf", b"4294967296", b"1e300", b"0"]
NUMBER = re.compile(rb"-?\d+(\.\d+)?([eE][-+]?\d+)?")
EXTS = (".svg", ".obj", ".gltf", ".glb", ".dxf")
LIMIT = 10.0


def inputs(root, corpus):
    files = []
    dirs = [os.path.join(root, "formats")]
    if corpus:
        dirs += [os.path.join(corpus, d) for d in ("svg", "svg-structure", "obj", "gltf", "dxf")]
    for d in dirs:
        for base, _, names in os.walk(d):
            for n in names:
                p = os.path.join(base, n)
                if n.lower().endswith(EXTS) and os.path.getsize(p) <= 256 * 1024:
                    files.append(p)
    files.sort()
    return files


def mutate(data, rng):
    kind = rng.randrange(5)
    if kind == 0 and data:  # byte flips
        b = bytearray(data)
        for _ in range(rng.randint(1, 8)):
            b[rng.randrange(len(b))] ^= 1 << rng.randrange(8)
        return bytes(b), "flip"
    if kind == 1 and data:  # truncation
        return data[: rng.randrange(len(data))], "truncate"
    if kind == 2:  # a hostile number
        nums = list(NUMBER.finditer(data))
        if nums:
            m = rng.choice(nums)
            return data[: m.start()] + rng.choice(HOSTILE) + data[m.end():], "number"
    lines = data.split(b"\n")
    if len(lines) > 1:
        k = rng.randrange(len(lines))
        if kind == 3:
            return b"\n".join(lines[:k] + [lines[k]] + lines[k:]), "duplicate line"
        return b"\n".join(lines[:k] + lines[k + 1:]), "delete line"
    return data, "none"


def run(cmd):
    start = time.monotonic()
    try:
        p = subprocess.run(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
                           timeout=LIMIT)
        return p.returncode, time.monotonic() - start, p.stderr[-400:]
    except subprocess.TimeoutExpired:
        return None, LIMIT, b""


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--minutes", type=float, default=30.0)
    ap.add_argument("--batten", default="target/release/batten")
    ap.add_argument("--seed", type=int, default=int(time.time()))
    a = ap.parse_args()
    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    files = inputs(root, os.environ.get("BATTEN_CORPUS"))
    rng = random.Random(a.seed)
    finds_dir = os.path.join(root, "fuzz", "mutate-finds")
    deadline = time.monotonic() + a.minutes * 60
    mutants = runs = finds = 0
    slowest = (0.0, "")
    with tempfile.TemporaryDirectory() as tmp:
        while time.monotonic() < deadline:
            src = rng.choice(files)
            ext = os.path.splitext(src)[1].lower()
            with open(src, "rb") as f:
                data, how = mutate(f.read(), rng)
            mutant = os.path.join(tmp, "in" + ext)
            with open(mutant, "wb") as f:
                f.write(data)
            mutants += 1
            jobs = [([a.batten, "inspect", mutant], None)]
            for to in ("svg", "obj", "glb", "dxf"):
                out = os.path.join(tmp, "out." + to)
                jobs.append(([a.batten, "convert", mutant, "-o", out, "--force", "-q"], out))
            out = os.path.join(tmp, "r12.dxf")
            jobs.append(([a.batten, "convert", mutant, "-o", out, "--force", "-q",
                          "--dxf-version", "r12"], out))
            for cmd, out in jobs:
                if out and os.path.exists(out):
                    os.remove(out)
                code, took, err = run(cmd)
                runs += 1
                if took > slowest[0]:
                    slowest = (took, f"{how} of {src}: {' '.join(cmd[1:2] + cmd[3:4])}")
                problem = None
                if code is None:
                    problem = f"over {LIMIT} s"
                elif code not in (0, 1, 2):
                    problem = f"exit {code}: {err.decode('utf-8', 'replace')}"
                elif code == 0 and out and os.path.exists(out):
                    # Read back by converting (inspect's joint analysis is slower, issue 17).
                    back, _, berr = run([a.batten, "convert", out, "-o",
                                         os.path.join(tmp, "back.obj"), "--force", "-q",
                                         "--basis", "bezier"])
                    runs += 1
                    if back is None:
                        problem = f"reading its output back ran over {LIMIT} s"
                    elif back != 0:
                        problem = f"its output does not read back: {berr.decode('utf-8', 'replace')}"
                if problem:
                    finds += 1
                    os.makedirs(finds_dir, exist_ok=True)
                    name = os.path.join(finds_dir, f"find-{a.seed}-{mutants}{ext}")
                    with open(name, "wb") as f:
                        f.write(data)
                    with open(name + ".txt", "w") as f:
                        f.write(f"{how} of {src}\n{' '.join(cmd)}\n{problem}\n")
                    print(f"FIND {name}: {problem}", flush=True)
    print(f"seed {a.seed}: {mutants} mutants, {runs} runs in {a.minutes} min, {finds} finds; "
          f"slowest run {slowest[0]:.2f} s ({slowest[1]})")
    return 1 if finds else 0


if __name__ == "__main__":
    sys.exit(main())
