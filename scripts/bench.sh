#!/usr/bin/env bash
# Times ridechaos's reference studies next to the yardsticks of ../shared/peer (numba and a
# plain scalar Rust right-hand side), in one run on this machine, and prints the ratios.
# Usage: scripts/bench.sh [OUT_DIR]
#   PEER=path/to/peer (default ../shared/peer)   REPRODUCE=1 also times `reproduce --figure all`
#   CRITERION=1 also runs `cargo bench -p ridechaos-models --bench vehicle`
#   PAIRS=N times the trajectory against numba's in N pairs (default 10, 0 skips them)
# It also times the trajectory, exponent and sweep with the narrower instruction sets
# (RIDECHAOS_ISA=avx2 where AVX-512 is in use, as on Intel processors; RIDECHAOS_ISA=baseline).
# The machine may be shared: each ridechaos study is the best of REPS runs (default 3), and
# the yardsticks run before and after them, the better of the two runs counting.
set -euo pipefail
# Decimal points in $EPOCHREALTIME and awk whatever the user's locale.
export LC_ALL=C
if [ -z "${EPOCHREALTIME:-}" ]; then
  echo "bench.sh: needs bash 5 or later (\$EPOCHREALTIME)" >&2
  exit 2
fi
cd "$(dirname "$0")/.."
out=${1:-$(mktemp -d)}
mkdir -p "$out"
peer=${PEER:-../shared/peer}
if [ ! -f "$peer/run.sh" ]; then
  echo "bench.sh: no yardstick at $peer (its run.sh): set PEER=path/to/peer" >&2
  exit 2
fi
reps=${REPS:-3}
cargo build --release --locked -q -p ridechaos-cli
bin=target/release/ridechaos
cores=$(nproc)
echo "machine: $cores cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs)," \
  "load $(cut -d' ' -f1-3 /proc/loadavg)"

# Best wall time (s) of REPS runs and the peak RSS (kB): sets `secs` and `rss`. A timed run is
# the command alone between two readings of bash's $EPOCHREALTIME (microseconds, no process
# started: `date` and GNU time around the command added 1-2 ms to a 33 ms trajectory, and
# GNU time's %e has 10 ms steps). The peak RSS comes from one more run under GNU time, or
# from the only run when REPS is 1 (GNU time then adds about 1 ms to a study of seconds).
best() {
  local name=$1; shift
  local s
  secs=
  # One run: its wall time (s) in `s`; under GNU time (peak RSS into $out/time) if `$1` is 1.
  run_once() {
    local measure=$1; shift
    local wrap=() start end
    [ "$measure" = 1 ] && wrap=(/usr/bin/time -f '%M' -o "$out/time")
    rm -rf "$out/$name"
    start=$EPOCHREALTIME
    if ! "${wrap[@]}" "$bin" "$@" --out "$out/$name" --json > /dev/null 2> "$out/stderr"; then
      echo "bench.sh: ridechaos $* failed:" >&2
      cat "$out/stderr" >&2
      exit 1
    fi
    end=$EPOCHREALTIME
    s=$(awk -v a="$start" -v b="$end" 'BEGIN { print b - a }')
  }
  for _ in $(seq "$reps"); do
    run_once "$(( reps == 1 ))" "$@"
    secs=$(awk -v a="$s" -v b="${secs:-1e9}" 'BEGIN { print (a < b) ? a : b }')
  done
  [ "$reps" = 1 ] || run_once 1 "$@"
  read -r rss < "$out/time"
  printf '%-28s %8.4f s  %7d kB   ridechaos %s\n' "$name" "$secs" "$rss" "$*"
}
ratio() { awk -v a="$1" -v b="$2" 'BEGIN { printf "%.2f", a / b }'; }

# The yardsticks run twice, before and after ridechaos's studies; each of their figures is
# the better of the two runs.
peer_out=$("$peer/run.sh" 2>&1)
echo "$peer_out" | sed 's/^/peer | /'

best trajectory-1000T simulate --transient 0 --periods 1000 --samples-per-period 1 --no-figure
traj=$secs
best lyapunov-300+1000T lyapunov --transient 300 --periods 1000
mle=$secs
best sweep-121x500T bifurcation --param phase_fr --from 0 --to 360 --step 3 \
  --mode independent --coord z_s --transient 300 --periods 200
sweep=$secs
best figure6-361x500T bifurcation --param phase_fr --from 0 --to 360 --step 1 \
  --mode independent --coord z_s --transient 300 --periods 200
fig6=$secs; rss361=$rss
reps=1 best figure6-3601x500T bifurcation --param phase_fr --from 0 --to 360 --step 0.1 \
  --mode independent --coord z_s --transient 300 --periods 200
rss3601=$rss
reps=1 best figure5-up-and-down frequency-response --from 0.01 --to 10 --step 0.001 \
  --direction both --coord z_s --yes
fig5=$secs
if [ "${REPRODUCE:-0}" = 1 ]; then
  reps=1 best reproduce-all reproduce --figure all
fi
# The same studies with narrower instructions (RIDECHAOS_ISA: the same bytes, other speeds):
# AVX2 with four lanes, what Intel processors use, when this one uses AVX-512; the baseline.
used=$(sed -nE 's/.*"instructions": "([a-z0-9]+)".*/\1/p' "$out/trajectory-1000T/manifest.json")
narrower=()
[ "$used" = avx512 ] && narrower+=(avx2)
[ "$used" != baseline ] && narrower+=(baseline)
declare -A narrow_traj narrow_mle narrow_sweep
for isa in "${narrower[@]}"; do
  export RIDECHAOS_ISA=$isa
  best "trajectory-1000T-$isa" simulate --transient 0 --periods 1000 --samples-per-period 1 \
    --no-figure
  narrow_traj[$isa]=$secs
  best "lyapunov-300+1000T-$isa" lyapunov --transient 300 --periods 1000
  narrow_mle[$isa]=$secs
  best "sweep-121x500T-$isa" bifurcation --param phase_fr --from 0 --to 360 --step 3 \
    --mode independent --coord z_s --transient 300 --periods 200
  narrow_sweep[$isa]=$secs
  unset RIDECHAOS_ISA
done

# One trajectory in the process, as the yardsticks time theirs: no process start, no
# recording, no contact tally, no files (the library's `simulate`, tabulated road).
cargo build --release --locked -q -p ridechaos-models --features examples --example lanes_speed
traj_lib=$(target/release/examples/lanes_speed trajectory |
  sed -nE 's/^trajectory 1000 T, table true: ([0-9.]+) s/\1/p')
printf '%-28s %8.3f s             library simulate, best of 3 in one process\n' \
  trajectory-1000T-library "$traj_lib"

# The trajectory against numba's in pairs taken one right after the other (PAIRS, default
# 10; 0 skips them): on a machine whose speed drifts, the median of the pairs' ratios is
# steadier than the ratio of figures taken minutes apart.
pairs=${PAIRS:-10}
paired=
if [ "$pairs" -gt 0 ]; then
  cache=${PEER_CACHE:-$HOME/.cache/ridechaos-peer}
  paired=$(NUMBA_CACHE_DIR="$cache/numba" "$cache/venv/bin/python" scripts/paired_trajectory.py \
    "$peer" "$bin" target/release/examples/lanes_speed "$out" "$pairs")
  echo "$paired" | sed 's/^/paired | /'
fi

peer_after=$("$peer/run.sh" 2>&1)
echo "$peer_after" | sed 's/^/peer again | /'
# The smaller of a figure's two values (`peer_value SED_SCRIPT` on both outputs).
peer_value() {
  { echo "$peer_out"; echo "$peer_after"; } | sed -nE "$1" |
    awk 'NR == 1 || $1 < m { m = $1 } END { print m }'
}
num() { peer_value "s/^\{.*\"$1\": ([0-9.e+-]+).*/\1/p"; }
rhs_ns=$(peer_value 's/^rhs: ([0-9.]+) ns\/eval.*/\1/p')
scalar_traj=$(peer_value 's/^rk4 1000 T x 200 steps: median ([0-9.]+) s.*/\1/p')
rk4_ns=$(peer_value 's/^rk4 1000 T x 200 steps: .*\(([0-9.]+) ns\/RHS\).*/\1/p')
printf '\nyardsticks, the better of two runs: numba trajectory %.4f s, exponent %.3f s, sweep %.2f s;' \
  "$(num trajectory_1000T_s)" "$(num mle_300_1000T_s)" "$(num sweep_121x500T_s)"
printf ' plain scalar trajectory %.4f s, RHS %.1f ns\n' "$scalar_traj" "$rhs_ns"

# The plain scalar bound of the sweep: every RHS at its measured throughput, on all cores.
# The yardstick's throughput loop reads one output (dy[15]) at fixed body angles, so the
# compiler drops part of the right-hand side and hoists two of its three sin_cos out of the
# loop; the cost per RHS inside its own RK4 trajectory (every output used) gives a second
# bound, printed next to the first.
bound=$(awk -v ns="$rhs_ns" -v c="$cores" 'BEGIN { print 121 * 500 * 200 * 4 * ns * 1e-9 / c }')
rk4_bound=$(awk -v ns="$rk4_ns" -v c="$cores" 'BEGIN { print 121 * 500 * 200 * 4 * ns * 1e-9 / c }')
echo
echo "ratios (numba or bound / ridechaos; > 1 means ridechaos is faster), target in brackets:"
printf '  one trajectory 1000 T        %6s x numba %6s x plain scalar   [>= 3 x numba]\n' \
  "$(ratio "$(num trajectory_1000T_s)" "$traj")" "$(ratio "$scalar_traj" "$traj")"
printf '    in the process (library)   %6s x numba %6s x plain scalar\n' \
  "$(ratio "$(num trajectory_1000T_s)" "$traj_lib")" "$(ratio "$scalar_traj" "$traj_lib")"
if [ -n "$paired" ]; then
  echo "$paired" | sed -nE 's/^(command|library): median ratio ([0-9.]+) x numba over ([0-9]+) pairs (.*)/    paired, \1: median \2 x numba over \3 pairs \4/p'
fi
printf '  maximal exponent 300+1000 T  %6s x numba (two trajectories)      [>= 3]\n' \
  "$(ratio "$(num mle_300_1000T_s)" "$mle")"
printf '  sweep 121 x 500 T            %6s x numba %6s x scalar bound (%.2f s)   [>= 5, > 1]\n' \
  "$(ratio "$(num sweep_121x500T_s)" "$sweep")" "$(ratio "$bound" "$sweep")" "$bound"
printf '                               %6s x the bound at the RHS cost of its RK4 trajectory (%.2f s)\n' \
  "$(ratio "$rk4_bound" "$sweep")" "$rk4_bound"
printf '  figure 6, 361 x 500 T        %6.2f s, %s x numba (121-point sweep scaled by 361/121)   [<= 2.5 s]\n' \
  "$fig6" "$(ratio "$(awk -v s="$(num sweep_121x500T_s)" 'BEGIN { print s * 361 / 121 }')" "$fig6")"
printf '  figure 5 up and down         %6.2f s   [<= 10 s]\n' "$fig5"
echo "  instructions used: $used"
for isa in "${narrower[@]}"; do
  printf '  with RIDECHAOS_ISA=%-9s trajectory %s x numba, exponent %s x numba, sweep %s x numba, %s x scalar bound\n' \
    "$isa" "$(ratio "$(num trajectory_1000T_s)" "${narrow_traj[$isa]}")" \
    "$(ratio "$(num mle_300_1000T_s)" "${narrow_mle[$isa]}")" \
    "$(ratio "$(num sweep_121x500T_s)" "${narrow_sweep[$isa]}")" \
    "$(ratio "$bound" "${narrow_sweep[$isa]}")"
done
printf '  peak RSS 361 / 3601 points   %d / %d kB   [flat]\n' "$rss361" "$rss3601"
if [ "${CRITERION:-0}" = 1 ]; then
  cargo bench -q -p ridechaos-models --features bench --bench vehicle 2>/dev/null | grep -E 'time:|^[a-z]' || true
fi
