#!/usr/bin/env bash
# Builds a corpus of registry crates instrumented (not only transpiled) and lists every failure
# with its first compiler error (code, message, file:line:column). Run by hand, not in CI: it
# builds each crate's library with `examples/whole_crate.rs --build-only`, one crate at a time,
# niced, in one shared target directory (the runtime's dependencies build once).
#
#   transpiler/scripts/build_corpus.sh                 # the default corpus below
#   transpiler/scripts/build_corpus.sh smallvec memchr # chosen crates
#
# Crates must be in this workspace's dependency graph (their sources are in the cargo registry
# cache; nothing is downloaded). Output: a markdown table on standard output, each crate's full
# log in $OUT/<crate>.log (default OUT=/tmp/pylic-corpus-build). Exit status 1 when any failed.
set -u
cd "$(dirname "$0")/../.."
OUT=${OUT:-/tmp/pylic-corpus-build}
mkdir -p "$OUT"
export PYLIC_WHOLE_CRATE_DIR="$OUT/crates"
export PYLIC_WHOLE_CRATE_TARGET=${PYLIC_WHOLE_CRATE_TARGET:-$OUT/target}
export PYLIC_WHOLE_CRATE_JOBS=${PYLIC_WHOLE_CRATE_JOBS:-2}
CORPUS=(smallvec arrayvec either num-traits approx bitflags ordered-float itoa memchr fnv
        strsim libm num-integer num-complex same-file slab cast oorandom fastrand rand_core
        unicode-width heck bit-vec equivalent anstyle utf8parse itertools)
if [ $# -gt 0 ]; then CORPUS=("$@"); fi
cargo build --release -q -p pylic-transpiler --example whole_crate || exit 2
exe=target/release/examples/whole_crate
echo "| crate | edition | files | lines | sites | result | build s | first error |"
echo "|---|---|---:|---:|---:|---|---:|---|"
failed=0
for c in "${CORPUS[@]}"; do
    log="$OUT/$c.log"
    start=$(date +%s)
    nice -n 10 "$exe" "$c" --build-only >"$log" 2>&1
    status=$?
    secs=$(( $(date +%s) - start ))
    name=$(head -1 "$log" | cut -d: -f1)
    manifest="$PYLIC_WHOLE_CRATE_DIR/$c/crate/Cargo.toml"
    edition=$(grep -m1 '^edition' "$manifest" 2>/dev/null | cut -d'"' -f2)
    read -r files lines <<<"$(sed -n 's/^transpiled \([0-9]*\) files, \([0-9]*\) lines.*/\1 \2/p' "$log" | head -1)"
    sites=$(sed -n 's/^instrumented (\([0-9]*\) sites.*/\1/p' "$log" | head -1)
    if [ $status -eq 0 ]; then
        result=builds; cause=
    else
        failed=$((failed + 1)); result=FAILS
        err=$(grep -m1 -E '^ *error(\[E[0-9]+\])?:' "$log" | sed 's/^ *//; s/|/\\|/g')
        at=$(grep -m1 -E '^ +--> ' "$log" | sed 's/^ *--> //')
        cause="$err at $at"
    fi
    echo "| ${name:-$c} | ${edition:-2015} | ${files:-} | ${lines:-} | ${sites:-} | $result | $secs | $cause |"
done
echo
echo "$(( ${#CORPUS[@]} - failed )) of ${#CORPUS[@]} crates build instrumented"
[ $failed -eq 0 ]
