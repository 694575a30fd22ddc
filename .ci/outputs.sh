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
# The stages one by one on one model, with the second bundled profile, run inside the output
# folder so that no absolute path enters a file.
s="$out/stages"
mkdir -p "$s"
cp "$models/torus.obj" "$s/"
cd "$s"
"$bin" generate torus.obj --method edges -q -o net.json --force
"$bin" paths net.json -q -o paths.json --force
"$bin" plan paths.json --profile marlin -q -o plan.json --force
"$bin" emit plan.json --profile marlin -q -o programs --force
"$bin" simulate programs/wire-01.gcode --profile marlin --compare plan.json \
  -q -o formed.obj --report sim.json --force
"$bin" sheet plan.json -q -o sheets --force
"$bin" tubes plan.json -q -o tubes.obj --force
"$bin" eval torus.obj net.json --json > eval.json
"$bin" info torus.obj --json > info.json
