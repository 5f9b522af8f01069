#!/usr/bin/env bash
# Writes the md5 of every CLI output of a fixed set of commands to
# SNAPSHOT.md5, so that a refactor can show it changed no output:
#   scripts/output-snapshot.sh /tmp/before && ... && scripts/output-snapshot.sh /tmp/after
#   diff /tmp/before/SNAPSHOT.md5 /tmp/after/SNAPSHOT.md5
# With QUADCOG_BIN=PATH it runs that binary instead of building one (a copy
# of a commit's `target/release/quadcog`, so that work can go on meanwhile).
# Lines that say how long things took (report.md's "wall clock") are dropped
# before hashing. Takes about three minutes on two cores.
set -euo pipefail
out=${1:?usage: output-snapshot.sh DIR}
cd "$(dirname "$0")/.."
rm -rf "$out"; mkdir -p "$out"
bin=${QUADCOG_BIN:-}
if [ -z "$bin" ]; then
  cargo build --release -p quadcog --locked -q
  bin=./target/release/quadcog
fi
q() { "$bin" "$@"; }
q compare paper-payload-0.2kg --out "$out/compare-paper" > "$out/compare-paper.txt" 2>/dev/null || true
q compare release-during-doublet --out "$out/compare-release" > "$out/compare-release.txt" 2>/dev/null || true
q compare lateral-payload-0.2kg --quick --out "$out/compare-quick" > "$out/compare-quick.txt" 2>/dev/null || true
for m in equations compound welded; do q run paper-payload-0.2kg --model $m --out "$out/run" > /dev/null 2>&1; done
q claims > "$out/claims.md" 2>/dev/null
q mutants > "$out/mutants.txt" 2>/dev/null
q sweep --mass 0:0.4:3 --x 0 --z -0.15:0:2 --out "$out/sweep" > /dev/null 2>&1
q linearise --mass 0:0.4:3 > "$out/linearise.txt" 2>/dev/null
q events grasp-climb-release --out "$out/events" > "$out/events.txt" 2>/dev/null
q power hover-no-payload --only part.centre.inertia.2 --out "$out/power" > /dev/null 2>&1 || true
q golden > "$out/golden.txt" 2>/dev/null || true
q golden --diff "$out/golden-diff" > /dev/null 2>&1 || true
q run nonexistent > "$out/error.txt" 2>&1 || true
find "$out" -name report.md -exec sed -i "/wall clock/d" {} +
# The output folder is named in what the commands print.
find "$out" -name "*.txt" -exec sed -i "s|$out|OUT|g" {} +
(cd "$out" && find . -type f ! -name SNAPSHOT.md5 | sort | xargs md5sum) > "$out/SNAPSHOT.md5"
echo "$(wc -l < "$out/SNAPSHOT.md5") files hashed into $out/SNAPSHOT.md5"
