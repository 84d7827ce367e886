#!/usr/bin/env bash
# Fuzzes one target for SECONDS (default 600) with the limits of the robustness issue:
# 1 s per input, 2 GB of memory. Seeds: corpus/<target> (made from ../formats), plus the
# shared external corpus read in place. Usage: bash fuzz/run.sh TARGET [SECONDS]
set -euo pipefail
cd "$(dirname "$0")"
t="$1"; secs="${2:-600}"
extra=()
limits=()
shared="${BATTEN_CORPUS:-../../shared/corpus}"
case "$t" in
  svg_document) extra=("$shared/svg" "$shared/svg-structure") ;;
  obj|roundtrip) extra=("$shared/obj") ;;
  gltf_json|glb) extra=("$shared/gltf") ;;
  # The corpus's DXF files run to 2.7 MB; under the fuzzer's instrumentation one of 1 MB
  # takes over the 1 s limit (0.2 s in a release build), so inputs are cut at 64 KiB.
  dxf) extra=("$shared/dxf"); limits=(-max_len=65536) ;;
esac
mkdir -p "corpus/$t"
RUSTC_BOOTSTRAP=1 cargo fuzz run -O "$t" "corpus/$t" "${extra[@]}" -- \
  -max_total_time="$secs" -timeout=1 -rss_limit_mb=2048 -print_final_stats=1 "${limits[@]}"
