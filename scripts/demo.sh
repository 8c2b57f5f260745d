#!/usr/bin/env bash
# The main job on the shipped defaults: `lgts run doorkey` (lgts/rl/pipeline.py).
# It replays the shipped LLM answer (specs/doorkey/llm.json), builds the LLM graph and the
# oracle graph and compares them, trains LgTS on LgTS-DoorKey-v0 with the default budget,
# evaluates the chained policies and writes report.md, comparison.json, graphs.png,
# curves.png and the run directory into one folder: runs/demo-<time>/, so an earlier
# demo is never overwritten. Continue an interrupted demo with `lgts run --resume DIR`.
set -euo pipefail
cd "$(dirname "$0")/.."
BIN=${VENV:-.venv}/bin
OUT=${OUT:-runs/demo-$(date +%Y%m%d-%H%M%S)}

status=0
"$BIN/lgts" run doorkey --out "$OUT" || status=$?
if [ "$status" -gt 1 ]; then exit "$status"; fi  # 1: budget spent before the goal
echo "open $OUT/report.md"
