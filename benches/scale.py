"""The command line at scale (issue 17): `batten` on the generated drawings of
examples/scale_inputs.rs, each command run five times (the commands of a table taking
turns), the median wall time and the largest peak resident memory from /usr/bin/time.
Prints the BENCHMARKS.md section.
Usage (from the repository root, as benches/report.sh does): python3 benches/scale.py"""

import os
import statistics
import subprocess
import sys

RUNS = 5
work = os.path.join("target", "scale")
os.makedirs(work, exist_ok=True)
for args in (["-p", "batten-cli"], ["-p", "batten", "--example", "scale_inputs"]):
    subprocess.run(["cargo", "build", "-q", "--release", *args], check=True)
batten = os.path.join("target", "release", "batten")
gen = os.path.join("target", "release", "examples", "scale_inputs")
inputs = {}
for kind in ("obj", "svg"):
    path = os.path.join(work, f"big.{kind}")
    subprocess.run([gen, kind, path], check=True)
    inputs[kind] = path


def run(args):
    """Seconds and peak memory (MB) of one run of `batten ARGS`."""
    r = subprocess.run(
        ["/usr/bin/time", "-f", "%e %M", batten, *args],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
        text=True,
    )
    last = r.stderr.strip().splitlines()[-1].split()
    return float(last[0]), int(last[1]) / 1024


def measure(cmds):
    """Median seconds and largest peak memory (MB) of each command over RUNS rounds, the
    commands taking turns within a round, so that a slow spell of the shared machine falls
    on all of them alike rather than on one."""
    times = [[] for _ in cmds]
    peaks = [[] for _ in cmds]
    for _ in range(RUNS):
        for k, c in enumerate(cmds):
            t, m = run(c)
            times[k].append(t)
            peaks[k].append(m)
    return [(statistics.median(t), max(m)) for t, m in zip(times, peaks)]

obj, svg = inputs["obj"], inputs["svg"]
out = lambda ext: os.path.join(work, f"out.{ext}")
groups = [
    (
        f"`{obj}` ({os.path.getsize(obj) / 1e6:.1f} MB: 2,000 polylines, 1.1 million joints)",
        ["convert", obj, "-o", out("obj")],
        [
            ["inspect", "--json", obj],
            ["inspect", obj],
            ["inspect", "--require", "g1", obj],
            ["inspect", "--summary", "--require", "g1", obj],
        ],
    ),
    (
        f"`{svg}` ({os.path.getsize(svg) / 1e6:.1f} MB: 100,000 paths of about 20 mm on a 1 m sheet, half polylines, half two cubics)",
        ["convert", svg, "-o", out("obj")],
        [["convert", svg, "-o", out("glb")]],
    ),
]
lines = ["## The command line at scale\n"]
lines.append(
    "`python3 benches/scale.py`: `batten` on the drawings `examples/scale_inputs.rs` generates, "
    f"median wall time of {RUNS} rounds (the commands of a table taking turns) and the largest "
    "peak resident memory (`/usr/bin/time`), "
    "each against `convert` of the same input to OBJ (stdout and stderr to /dev/null).\n"
)
for title, ref, cmds in groups:
    (rt, rm), *rest = measure([ref, *cmds])
    lines.append(f"{title}\n")
    lines.append("| command | time | peak memory | time / convert | memory / convert |")
    lines.append("|---|---|---|---|---|")
    lines.append(f"| `batten {' '.join(ref)}` | {rt:.2f} s | {rm:.0f} MB | 1 | 1 |")
    for c, (t, m) in zip(cmds, rest):
        lines.append(
            f"| `batten {' '.join(c)}` | {t:.2f} s | {m:.0f} MB | {t / rt:.2f}x | {m / rm:.2f}x |"
        )
    lines.append("")
print("\n".join(lines))
