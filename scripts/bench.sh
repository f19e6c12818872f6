#!/usr/bin/env bash
# Times the reference studies (release build). Usage: scripts/bench.sh [OUT_DIR]
# Prints one line per study: wall seconds and the command.
set -euo pipefail
cd "$(dirname "$0")/.."
out=${1:-$(mktemp -d)}
mkdir -p "$out"
cargo build --release --locked -q -p ridechaos-cli
bin=target/release/ridechaos
run() {
  local name=$1; shift
  local start end
  start=$(date +%s.%N)
  "$bin" "$@" --out "$out/$name" --json > /dev/null
  end=$(date +%s.%N)
  printf '%-22s %7.2f s   ridechaos %s\n' "$name" "$(awk -v a="$start" -v b="$end" 'BEGIN { print b - a }')" "$*"
}
echo "machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs)"
run lyapunov-default lyapunov --transient 300 --periods 1000
run figure6-independent bifurcation --param phase_fr --from 0 --to 360 --step 1 \
  --mode independent --coord z_s --transient 300 --periods 200
run figure5-continuation frequency-response --from 0.01 --to 10 --step 0.001 \
  --direction up --coord z_s
cargo bench -q -p ridechaos-models --features bench --bench vehicle 2>/dev/null | grep -E 'time:|^[a-z]' || true
