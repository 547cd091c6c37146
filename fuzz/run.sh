#!/bin/sh
# Runs each fuzz target for SECONDS (default 600) on one core, its corpus in fuzz/corpus/
# (grown by the fuzzer, not committed) seeded from fuzz/seeds/, and prints libFuzzer's last
# status line per target. Crashes land in fuzz/artifacts/; keep the ones worth keeping as
# regression inputs in tests/data/fuzz/. Seeds: short logs of fuzz/seeds/*.toml
# (`splashdown run SCENE --steps 2 --out F`, compressions none, lz4 and zstd) and their
# last checkpoints.
# Usage: fuzz/run.sh [SECONDS] [TARGET ...]   (needs cargo-fuzz; stable rustc works with
# RUSTC_BOOTSTRAP=1, which this script sets)
set -eu
cd "$(dirname "$0")"
seconds=${1:-600}
[ $# -gt 0 ] && shift
targets=${*:-"scene_parser scene_to_simulation checkpoint_decoder log_reader"}
export RUSTC_BOOTSTRAP=1
cargo fuzz build -O
for t in $targets; do
    mkdir -p "corpus/$t"
    seeds=""
    [ -d "seeds/$t" ] && seeds="seeds/$t"
    cargo fuzz run -O "$t" "corpus/$t" $seeds -- -max_total_time="$seconds" -timeout=20 \
        -rss_limit_mb=4096 -max_len=65536 -print_final_stats=1 >"/tmp/fuzz-$t.log" 2>&1 || true
    echo "$t: $(grep -E '^(#[0-9]+|Done)' "/tmp/fuzz-$t.log" | tail -1)"
    grep -E "ERROR|SUMMARY|panicked" "/tmp/fuzz-$t.log" | head -5 || true
done
