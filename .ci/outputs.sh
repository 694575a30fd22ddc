#!/usr/bin/env bash
# .ci/outputs.sh BIN DIR: write what `wireart` makes from the bundled models into DIR, so two
# builds can be compared byte for byte (`diff -r A B`). A refactoring must leave it unchanged.
#
#   git stash; cargo build --release; .ci/outputs.sh target/release/wireart /tmp/before
#   git stash pop; cargo build --release; .ci/outputs.sh target/release/wireart /tmp/after
#   diff -r /tmp/before /tmp/after && echo identical
set -euo pipefail
bin=$(realpath "$1")
out=$2
models=$(cd "$(dirname "$0")/../examples/models" && pwd)
mkdir -p "$out"
out=$(realpath "$out")
for m in cube plate-holes spot torus; do
  for method in edges patches; do
    "$bin" make "$models/$m.obj" --method "$method" -q -o "$out/make-$m-$method" --force
  done
done
# The stages one by one on one model, with the second bundled profile.
s="$out/stages"
mkdir -p "$s"
"$bin" generate "$models/torus.obj" --method edges -q -o "$s/net.json" --force
"$bin" paths "$s/net.json" -q -o "$s/paths.json" --force
"$bin" plan "$s/paths.json" --profile marlin -q -o "$s/plan.json" --force
"$bin" emit "$s/plan.json" --profile marlin -q -o "$s/programs" --force
"$bin" simulate "$s/programs/wire-01.gcode" --profile marlin --compare "$s/plan.json" \
  -q -o "$s/formed.obj" --report "$s/sim.json" --force
"$bin" sheet "$s/plan.json" -q -o "$s/sheets" --force
"$bin" tubes "$s/plan.json" -q -o "$s/tubes.obj" --force
"$bin" eval "$models/torus.obj" "$s/net.json" --json > "$s/eval.json"
"$bin" info "$models/torus.obj" --json > "$s/info.json"
