#!/usr/bin/env bash
# Runs every benchmark and regenerates BENCHMARKS.md from criterion's own estimates
# (target/criterion/*/*/new/{benchmark,estimates}.json) and the flattening counts example.
# Nothing in BENCHMARKS.md is typed by hand. Usage: bash benches/report.sh [criterion filter]
set -euo pipefail
cd "$(dirname "$0")/.."
if [ -z "${REPORT_ONLY:-}" ]; then  # REPORT_ONLY=1 rewrites the report from the last run
  rm -rf target/criterion  # only this run's estimates go into the report
  cargo bench --bench conversion --bench curves --bench parse --bench fit -- "$@" 2>&1 | tee target/bench-run.log >/dev/null
fi
counts=$(cargo run -q --release --example flatten_counts)
# batten and lyon flattening in alternation, so that the load of a shared machine falls on
# both alike (criterion times each in its own stretch of seconds).
paired=$(cargo run -q --release --example flatten_paired)
# The benches beside the code before issue 17's work, in alternation (benches/ab.py):
# whether the rows other than flattening, SVG path data and joint analysis held their
# speed. AB_BASE names another base commit, AB_ROUNDS the rounds; skipped where the base
# commit is not in the clone.
ab_base=${AB_BASE:-454b9ef}
ab=""
if git cat-file -e "$ab_base^{commit}" 2>/dev/null; then
    ab=$(python3 benches/ab.py "$ab_base" "${AB_ROUNDS:-5}" --skip flatten --skip analyze --skip svg \
        --skip "fit 20000 noisy points/kurbo fit_to_bezpath_opt")
fi
# The command line on generated big files: time and peak memory (benches/scale.py).
scale=$(python3 benches/scale.py)
# The fitting families' summary, as tests/fit_families.rs prints it.
families=$(cargo test -q --release --test fit_families -- --include-ignored --nocapture families 2>/dev/null \
    | sed -n '/listed shortfalls/,/^$/p' | grep -E '^(\||[0-9])')
# The Python bindings beside the Rust rows of this run, when BATTEN_PY names a Python with
# batten installed (pip install ./python) and scipy (geomdl too, if installed).
pybench=""
if [ -n "${BATTEN_PY:-}" ]; then
    pybench=$("$BATTEN_PY" python/benches/bench.py)
fi
# Where cubic flattening spends its instructions (callgrind, when valgrind is installed):
# per tolerance, the segments the workload emits, then callgrind_annotate's top functions,
# and the conditional branches and their mispredictions in callgrind's branch simulator
# (batten's, then lyon's).
profile=""
if command -v valgrind >/dev/null && command -v callgrind_annotate >/dev/null; then
    cargo build -q --release --example profile_kernels
    for tol in 0.1 0.001; do
        segs=$(target/release/examples/profile_kernels flatten "$tol")
        valgrind --tool=callgrind --branch-sim=yes --toggle-collect='*flatten_all*' \
            --callgrind-out-file="target/callgrind.flatten.$tol" \
            target/release/examples/profile_kernels flatten "$tol" >/dev/null 2>&1
        profile+="tol $tol segments $segs"$'\n'
        profile+=$(callgrind_annotate --show=Ir "target/callgrind.flatten.$tol" | grep -E '^ *[0-9,]+ \(' | head -7)$'\n'
        # The same cubics through lyon_geom, for instructions per cubic beside batten's.
        valgrind --tool=callgrind --branch-sim=yes --toggle-collect='*for_each_flattened*' \
            --callgrind-out-file="target/callgrind.flatten-lyon.$tol" \
            target/release/examples/profile_kernels flatten-lyon "$tol" >/dev/null 2>&1
        lyon=$(callgrind_annotate --show=Ir "target/callgrind.flatten-lyon.$tol" | grep 'PROGRAM TOTALS' | grep -oE '^ *[0-9,]+' | tr -d ' ,')
        profile+="tol $tol lyon $lyon"$'\n'
        for who in flatten flatten-lyon; do
            branches=$(callgrind_annotate --show=Bc,Bcm "target/callgrind.$who.$tol" | grep 'PROGRAM TOTALS' | grep -oE '[0-9,]+ \(' | tr -d ' ,(' | tr '\n' ' ')
            profile+="tol $tol branches $who $branches"$'\n'
        done
    done
fi
python3 - "$counts" "$families" "$pybench" "$scale" "$profile" "$paired" "$ab" <<'PY'
import json, os, sys, glob, subprocess, datetime, platform, re

counts = sys.argv[1]
families = sys.argv[2]
pybench = sys.argv[3]
scale = sys.argv[4]
profile = sys.argv[5]
paired = sys.argv[6]
ab = sys.argv[7]
rows = {}
measured = {}
for bench in glob.glob("target/criterion/**/new/benchmark.json", recursive=True):
    d = os.path.dirname(bench)
    b = json.load(open(bench))
    e = json.load(open(os.path.join(d, "estimates.json")))
    group, func = b["group_id"], b["function_id"] or ""
    if b.get("value_str"):
        func = f"{func}/{b['value_str']}"
    rows.setdefault(group, []).append((func, e["median"]["point_estimate"], b.get("throughput")))
    # When the group's estimates were written (a group runs as one, so its newest file).
    when = os.path.getmtime(os.path.join(d, "estimates.json"))
    measured[group] = max(measured.get(group, 0.0), when)

def fmt_time(ns):
    for unit, k in (("s", 1e9), ("ms", 1e6), ("µs", 1e3)):
        if ns >= k:
            return f"{ns / k:.3g} {unit}"
    return f"{ns:.3g} ns"

def thrpt(ns, t):
    if not t:
        return ""
    if "Bytes" in t:
        return f"{t['Bytes'] / ns * 1e9 / 2**20:.0f} MiB/s"
    if "Elements" in t:
        return f"{t['Elements'] / ns * 1e9 / 1e6:.1f} M/s"
    return ""

# The processor: its name, family and model (the name alone, "AMD EPYC", is the same on
# machines of different generations), and the vector extensions that choose the flattener's
# build (the AVX2 one, or the AVX-512 one where the processor has AVX-512F).
cpu, fields = "unknown", {}
try:
    for line in open("/proc/cpuinfo"):
        key, _, value = line.partition(":")
        key = key.strip()
        if key in ("model name", "cpu family", "model", "flags") and key not in fields:
            fields[key] = value.strip()
except OSError:
    pass
flags = set(fields.get("flags", "").split())
if "model name" in fields:
    vectors = "AVX-512" if "avx512f" in flags else ("AVX2, no AVX-512" if "avx2" in flags else "no AVX2")
    cpu = f"{fields['model name']} (family {fields.get('cpu family', '?')}, model {fields.get('model', '?')}; {vectors})"
avx512 = "avx512f" in flags
rustc = subprocess.run(["rustc", "--version"], capture_output=True, text=True).stdout.strip()
out = []
out.append("# Benchmarks\n")
out.append("Generated by `bash benches/report.sh` from `cargo bench` (each table from one run): medians from criterion's")
out.append("estimates, ratios against the peers measured in the same run (batten time / peer time:")
out.append("below 1 is faster). Do not edit by hand.\n")
out.append(f"- written: {datetime.datetime.now(datetime.timezone.utc).strftime('%Y-%m-%d %H:%M UTC')} (each criterion table says when it was measured; the others are measured as this is written)")
out.append(f"- machine: {cpu}, {os.cpu_count()} cores, {platform.system()} {platform.machine()}")
out.append(f"- compiler: {rustc}\n")
for group in sorted(rows):
    funcs = sorted(rows[group])
    floor = [f for f in funcs if f[0] == "copy floor"]
    if floor:
        # Conversion groups: every kernel against the copy of the same bytes.
        batten = [f for f in funcs if f[0] != "copy floor"]
        peers = floor
    else:
        batten = [f for f in funcs if f[0].startswith("batten")]
        peers = [f for f in funcs if not f[0].startswith("batten")]
    out.append(f"## {group}\n")
    stamp = datetime.datetime.fromtimestamp(measured[group], datetime.timezone.utc)
    out.append(f"Measured {stamp.strftime('%Y-%m-%d %H:%M UTC')}.\n")
    header = "| function | median | throughput |"
    sep = "|---|---|---|"
    if batten and peers:
        header += "".join(f" / {p[0]} |" if floor else f" batten / {p[0]} |" for p in peers)
        sep += "---|" * len(peers)
    out.append(header)
    out.append(sep)
    for f, ns, t in funcs:
        line = f"| {f} | {fmt_time(ns)} | {thrpt(ns, t)} |"
        if batten and peers:
            if any(f == b[0] for b in batten):
                line += "".join(f" {ns / p[1]:.2f}x |" for p in peers)
            else:
                line += " |" * len(peers)
        out.append(line)
    out.append("")
out.append("## Flattening: segment counts and deviation\n")
out.append("`cargo run --release --example flatten_counts`: the flatten benches' 1000 cubics and")
out.append("their mix of cubics, arcs and conics; then arcs, rational")
out.append("quadratics and NURBS circles against the fewest chords that meet the tolerance (for a")
out.append("circle `ceil(sweep / (2 acos(1 - tol / r)))`, for the ellipses a greedy search by sampling,")
out.append("each chord the longest that traces its piece in order within the tolerance: the")
out.append("distance alone would admit a chord from tip to tip over turns of the thin ellipse).")
out.append("Deviation: the largest distance of the curve from the polyline, each curve point's")
out.append("distance to every chord computed exactly at 16 samples per chord (at least 1001 per")
out.append("curve), each local maximum then refined by a golden-section search between its")
out.append("neighbouring samples; by this measure, not by the flattener's own bound:\n")
for line in counts.strip().splitlines():
    if line.startswith("|"):
        out.append(line)
    elif line.strip():
        out.append(f"- {line}")
    else:
        out.append("")
out.append("")
if paired.strip():
    out.append("## Flattening: batten and lyon in alternation\n")
    out.append("`cargo run --release --example flatten_paired`: the flatten benches' 1000 cubics, batten's")
    out.append("`flatten_cubics` and lyon_geom's `for_each_flattened` timed in alternation, round by round")
    out.append("(a pass of each untimed, then the mean of four timed passes of each, the order alternating),")
    out.append("so that a change of load on a shared machine falls on both alike. The criterion tables above")
    out.append("time each in its own stretch of seconds (15 s each in the 1000-cubic groups), and their ratio")
    out.append("moves with the load between the stretches. The best round of each is its time with the least")
    out.append("interference.\n")
    out.append("| tolerance | rounds | batten median (µs) | lyon median (µs) | batten / lyon, median of the rounds | quartiles | batten best (µs) | lyon best (µs) | best / best |")
    out.append("|---|---|---|---|---|---|---|---|---|")
    out.extend(line for line in paired.strip().splitlines() if line.startswith("|"))
    out.append("")
    # The same code in two binaries: each median here beside criterion's above. The two
    # binaries place the code differently, and a peer can run faster in one than the other.
    beside = []
    for line in paired.strip().splitlines():
        cells = [c.strip() for c in line.strip("|").split("|")]
        if len(cells) < 4 or not re.fullmatch(r"[0-9.]+", cells[0]):
            continue
        crit = dict((f, ns) for f, ns, _ in rows.get(f"flatten 1000 cubics tol {cells[0]}", []))
        if "batten" in crit and "lyon" in crit:
            b, l = float(cells[2]) * 1e3 / crit["batten"], float(cells[3]) * 1e3 / crit["lyon"]
            beside.append(f"tol {cells[0]}: batten {b:.3f}x, lyon {l:.3f}x")
    if beside:
        out.append("The medians of this example over criterion's medians of the same functions above (the")
        out.append("same code in another binary, placed differently, at another time): "
                   + "; ".join(beside) + ".")
        out.append("Where the two differ for one side more than the other, the ratios of the two")
        out.append("measures differ by as much.\n")
if ab.strip():
    lines = ab.strip().splitlines()
    ab_sha, ab_rounds = re.match(r"base (\S+), (\d+) rounds", lines[0]).groups()
    out.append("## The other rows beside the code before this work\n")
    out.append(f"`python3 benches/ab.py {ab_sha} {ab_rounds}` (the commit before the work on flattening, SVG path data")
    out.append("and joint analysis): each of the criterion benches above but those three and kurbo's")
    out.append("`fit_to_bezpath_opt` (seconds a call), built from that commit and from this tree (the")
    out.append("bench code of these groups is the same in both), run side by side in alternation, the")
    out.append("order changing from round to round, with half a second of warm-up and a second of")
    out.append("measurement (a group's own times where it sets them). The")
    out.append("time is criterion's median; the ratio is this tree's time over the base's in the same")
    out.append("round. The peers' rows and the copy floors run the same code on both sides: their")
    out.append(f"ratios show how far the method scatters on this machine.\n")
    out.extend(line for line in lines[1:] if line.startswith("|"))
    out.append("")
if profile.strip():
    out.append("## Flattening: where the instructions go\n")
    out.append("`valgrind --tool=callgrind --toggle-collect='*flatten_all*'` on `cargo run --release")
    out.append("--example profile_kernels flatten TOL` (1000 cubics through `flatten_cubics`, 20 times):")
    out.append("instructions per emitted segment, in all and in each of the costliest functions (with")
    out.append("what is inlined into them). Instructions, not time: they do not show how many of them")
    out.append("run at once. valgrind's virtual processor has no AVX-512, so these count the AVX2 build;")
    here = "this machine has it" if avx512 else "this machine does not have it"
    out.append(f"the bench rows above run the AVX-512 one where the processor has it ({here}).\n")
    out.append("| tolerance | function | instructions per segment |")
    out.append("|---|---|---|")
    segs = None
    per_cubic = []
    branches = {}
    for line in profile.strip().splitlines():
        m = re.match(r"tol (\S+) segments (\d+)", line)
        if m:
            tol, segs = m.group(1), int(float(m.group(2)))
            continue
        m = re.match(r"tol (\S+) lyon (\d+)", line)
        if m:
            per_cubic.append((m.group(1), batten_total, int(m.group(2))))
            continue
        m = re.match(r"tol (\S+) branches (\S+) (\d+) (\d+)", line)
        if m:
            branches[(m.group(1), m.group(2))] = (int(m.group(3)), int(m.group(4)))
            continue
        m = re.match(r"\s*([\d,]+) \([^)]*\)\s+.*PROGRAM TOTALS", line)
        if m:
            batten_total = int(m.group(1).replace(",", ""))
        m = re.match(r"\s*([\d,]+) \([^)]*\)\s+(.*)", line)
        if m and segs:
            n = int(m.group(1).replace(",", ""))
            name = m.group(2).split(" [")[0].split(":", 1)[-1]
            name = "all" if "PROGRAM TOTALS" in name else f"`{name}`"
            out.append(f"| {tol} | {name} | {n / segs:.1f} |")
    out.append("")
    if per_cubic:
        # profile_kernels flattens its 1000 cubics 20 times.
        out.append("Per cubic, beside lyon_geom's `for_each_flattened` on the same cubics (`profile_kernels")
        out.append("flatten-lyon TOL`, `--toggle-collect='*for_each_flattened*'`), which emits about twice")
        out.append("the segments. Set beside the time ratio of the flatten benches above, this separates the")
        out.append("instructions batten executes from how many of them run per cycle.\n")
        out.append("| tolerance | batten instructions per cubic | lyon instructions per cubic | batten / lyon |")
        out.append("|---|---|---|---|")
        for tol, b, l in per_cubic:
            out.append(f"| {tol} | {b / 20000:.0f} | {l / 20000:.0f} | {b / l:.2f}x |")
        out.append("")
    if branches:
        out.append("Conditional branches and mispredictions per cubic in callgrind's branch simulator")
        out.append("(`--branch-sim=yes`, the same runs), a model, not the processor's predictor:\n")
        out.append("| tolerance | batten branches | batten mispredicted | lyon branches | lyon mispredicted |")
        out.append("|---|---|---|---|---|")
        for tol in dict.fromkeys(t for t, _ in branches):
            b = branches.get((tol, "flatten"), (0, 0))
            l = branches.get((tol, "flatten-lyon"), (0, 0))
            out.append(f"| {tol} | {b[0] / 20000:.0f} | {b[1] / 20000:.1f} | {l[0] / 20000:.0f} | {l[1] / 20000:.1f} |")
        out.append("")
out.append("## Fitting at the noise floor: generated scans\n")
out.append("`cargo test --release --test fit_families -- --include-ignored --nocapture`: every family of")
out.append("tests/common/scan.rs at noise 0.05 %, 0.2 % and 1 % of its size, 1, 5 and 20 points per")
out.append("sigma, tolerance 1.3, 2 and 3 times the largest noise, fitted with free ends; segments")
out.append("against the known minimum, corners against the shape's, and the largest distance of a")
out.append("point to the output by exact nearest points. The test prints every case.\n")
for line in families.strip().splitlines():
    out.append(line if line.startswith("|") else f"{line}\n")
out.append("")
out.extend(scale.strip().splitlines())
out.append("")
if pybench.strip():
    out.append("## Python bindings\n")
    out.append("`python python/benches/bench.py` (run by this script after the benches above): best of")
    out.append("several wall-time runs, each job beside the Rust rows of this report (`bspline eval 1e6")
    out.append("parameters`, `fit 1000000 points`) and beside scipy and geomdl doing the same job.\n")
    for line in pybench.strip().splitlines():
        out.append(f"- {line.strip()}")
    out.append("")
open("BENCHMARKS.md", "w").write("\n".join(out))
print("wrote BENCHMARKS.md")
PY
