#!/usr/bin/env bash
# Benchmarks of BENCHMARKS.md: the tlm kernel against its SystemC 2.3 peers (benches/systemc/),
# run alternately side by side; instruction counts under cachegrind (when valgrind is
# installed); the accelerator model's simulation wall time at each fidelity through
# `rtaccel render`, and the peak memory of large streamed renders and traces (GNU time,
# /usr/bin/time). Prints BENCHMARKS.md's tables on stdout; with --write, also replaces them
# in BENCHMARKS.md (between the "benches/run.sh" marker comments).
#
#   benches/run.sh [--write] [ROUNDS]      (ROUNDS: alternations per command, default 3)
#
# Needs g++ and SystemC 2.3 (Debian: apt-get install -y libsystemc-dev; installed here when
# missing and apt-get is usable). Builds everything in release; the peers go to a temporary
# directory removed on exit.
set -euo pipefail

write=0
if [ "${1:-}" = "--write" ]; then
  write=1
  shift
fi
rounds=${1:-3}
case $rounds in '' | *[!0-9]* | 0) echo "usage: benches/run.sh [--write] [ROUNDS]" >&2; exit 2 ;; esac

root=$(cd "$(dirname "$0")/.." && pwd)
cd "$root"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

# --- build ---------------------------------------------------------------------------------
if [ ! -e /usr/include/systemc ] && [ ! -e /usr/local/include/systemc ]; then
  if command -v apt-get >/dev/null && [ "$(id -u)" = 0 ]; then
    echo "installing libsystemc-dev" >&2
    apt-get update -qq >&2 && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq libsystemc-dev >&2
  else
    echo "SystemC 2.3 headers not found: install libsystemc-dev (Debian/Ubuntu)" >&2
    exit 1
  fi
fi
cxxflags="-O2 -std=c++17"
for p in pipeline clocks registers; do
  g++ $cxxflags -o "$work/systemc_$p" "benches/systemc/$p.cpp" -lsystemc
done
export SC_COPYRIGHT_MESSAGE=DISABLE
# SystemC's `clocks 100000 10` maps a stack and a guard page per thread: 200,000 mappings,
# beyond Linux's default vm.max_map_count (65,530), where it fails with E518. Raised here when
# lower and root (as the packages above are installed), else that run is reported failed.
if [ "$(cat /proc/sys/vm/max_map_count 2>/dev/null || echo 262144)" -lt 262144 ] && [ "$(id -u)" = 0 ]; then
  sysctl -q -w vm.max_map_count=262144 >&2 || echo "could not raise vm.max_map_count" >&2
fi
cargo build -q --release -p tlm --example pipeline --example clocks --example registers --example churn
cargo build -q --release -p testbenches --bin rtaccel
cargo build -q --release -p modules --example accel_bench
tlm_bin=${CARGO_TARGET_DIR:-target}/release/examples
rtaccel=${CARGO_TARGET_DIR:-target}/release/rtaccel

# --- helpers -------------------------------------------------------------------------------
commit=$(git rev-parse --short HEAD 2>/dev/null || echo unknown)
git diff --quiet HEAD -- tlm modules testbenches benches 2>/dev/null || commit="$commit (with uncommitted changes)"
cpu=$(lscpu | sed -n 's/^Model name: *//p' | head -1)
cores=$(nproc)
rustc_v=$(rustc --version | cut -d' ' -f2)
gxx_v=$(g++ -dumpfullversion)
load() { cut -d' ' -f1 /proc/loadavg; }
stamp() { date -u '+%Y-%m-%d %H:%M UTC'; }
wall_of() { sed -n 's/^wall_s=\([0-9.]*\).*/\1/p' "$1"; }
elab_of() { sed -n 's/^wall_s=.* elab_s=\([0-9.]*\).*/\1/p' "$1"; }
median() { sort -g | awk '{a[NR]=$1} END {print (NR ? a[int((NR+1)/2)] : "")}'; }
least() { sort -g | head -1; }
group() { sed ':a;s/\B[0-9]\{3\}\>/,&/;ta'; } # 1234567 -> 1,234,567
header() { # subject line: command, commit, CPU, date, load
  echo "Measured $(stamp), commit \`$commit\`, CPU \`$cpu\` ($cores cores), load average $(load) at the start; command: \`$1\`."
  echo
}

# One tlm run and one SystemC run of "$@": appends to the per-command lists.
declare -A tlm_walls sc_walls tlm_out sc_out tlm_elabs sc_elabs
run_pair() {
  local skip_sc=$1
  shift
  local key="$*"
  if "$tlm_bin/$1" "${@:2}" >"$work/o" 2>"$work/e"; then
    tlm_walls[$key]+="$(wall_of "$work/e") "
    tlm_elabs[$key]+="$(elab_of "$work/e") "
    tlm_out[$key]=$(cat "$work/o")
  else
    tlm_out[$key]="failed: $(tail -1 "$work/e")"
  fi
  [ "$skip_sc" = 1 ] && return 0
  if timeout 300 "$work/systemc_$1" "${@:2}" >"$work/o" 2>"$work/e"; then
    sc_walls[$key]+="$(wall_of "$work/e") "
    sc_elabs[$key]+="$(elab_of "$work/e") "
    sc_out[$key]=$(cat "$work/o")
  else
    local why
    why=$(cat "$work/o" "$work/e" | grep -m1 -o 'Error: .*' | sed 's/^Error: //' || true)
    sc_out[$key]="failed${why:+: $why}"
  fi
}

# --- kernel against SystemC ----------------------------------------------------------------
commands=("pipeline 1000000" "pipeline 1000000 methods" "clocks 10000 100" "clocks 100000 10" "clocks 100 10000" "registers 1000 10000")
kernel_head=$(header "benches/run.sh $rounds")
for r in $(seq "$rounds"); do
  for c in "${commands[@]}"; do
    # SystemC's 100,000 threads take minutes when it gets their stacks at all: one round.
    skip=0
    [ "$c" = "clocks 100000 10" ] && [ "$r" -gt 1 ] && skip=1
    # shellcheck disable=SC2086
    run_pair $skip $c
  done
done

kernel_table() {
  echo "| command | stdout (tlm) | stdout (SystemC) | tlm wall_s median (each) | SystemC wall_s median (each) | SystemC / tlm |"
  echo "|---|---|---|---:|---:|---:|"
  for c in "${commands[@]}"; do
    local t s ratio same
    t=$(echo "${tlm_walls[$c]:-}" | tr ' ' '\n' | grep . | median || true)
    s=$(echo "${sc_walls[$c]:-}" | tr ' ' '\n' | grep . | median || true)
    ratio=""
    if [ -n "$t" ] && [ -n "$s" ]; then
      ratio=$(awk -v a="$s" -v b="$t" 'BEGIN {printf "%.1fx", a / b}')
    fi
    same="${sc_out[$c]:-}"
    case $same in
      "${tlm_out[$c]:-}") same="same" ;;
      failed*) ;;
      *) same="\`$same\` (differs)" ;;
    esac
    local sc_cell="-"
    [ -n "$s" ] && sc_cell="$s (${sc_walls[$c]% })"
    echo "| \`$c\` | \`${tlm_out[$c]:-}\` | $same | ${t:-} (${tlm_walls[$c]% }) | $sc_cell | ${ratio:--} |"
  done
}

# Cost per activation with 100,000 processes against 100 (1,000,000 activations each), the
# simulation alone and with the elaboration (creating the processes, `elab_s=`) included: the
# medians of each run's wall_s and of each run's elab_s + wall_s.
scaling_table() {
  echo "| kernel | processes | wall_s median | elab_s + wall_s median | ns per activation, elaboration included | 100,000 / 100 processes: simulation alone | elaboration included |"
  echo "|---|---:|---:|---:|---:|---:|---:|"
  local side c many few
  for side in tlm SystemC; do
    declare -A w=() t=()
    for c in "clocks 100000 10" "clocks 100 10000"; do
      local walls elabs
      if [ $side = tlm ]; then walls=${tlm_walls[$c]:-}; elabs=${tlm_elabs[$c]:-}; else walls=${sc_walls[$c]:-}; elabs=${sc_elabs[$c]:-}; fi
      w[$c]=$(echo "$walls" | tr ' ' '\n' | grep . | median || true)
      t[$c]=$(paste -d" " <(echo "$walls" | tr ' ' '\n' | grep .) <(echo "$elabs" | tr ' ' '\n' | grep .) | awk "{print \$1 + \$2}" | median || true)
    done
    many="clocks 100000 10" few="clocks 100 10000"
    for c in "$many" "$few"; do
      local n=${c#clocks } ratios="| | |"
      n=${n% *}
      if [ "$c" = "$many" ] && [ -n "${w[$many]}" ] && [ -n "${w[$few]}" ] && [ -n "${t[$many]}" ] && [ -n "${t[$few]}" ]; then
        ratios=$(awk -v a="${w[$many]}" -v b="${w[$few]}" -v c="${t[$many]}" -v d="${t[$few]}" 'BEGIN {printf "| %.2fx | %.2fx |", a / b, c / d}')
      fi
      if [ -n "${w[$c]}" ] && [ -n "${t[$c]}" ]; then
        echo "| $side | $(echo "$n" | group) | ${w[$c]} | $(printf %.4f "${t[$c]}") | $(awk -v x="${t[$c]}" 'BEGIN {printf "%.1f", x * 1e9 / 1e6}') $ratios"
      else
        echo "| $side | $(echo "$n" | group) | - | - | - | | |"
      fi
    done
  done
}

# --- instruction counts --------------------------------------------------------------------
instr_table() {
  local n=100000
  echo "| program | instructions | per token | / tlm |"
  echo "|---|---:|---:|---:|"
  local name prog irefs base="" args
  # tlm in its default delta order, tlm in the reference implementation's order, SystemC;
  # then both with the processes as methods (the ratio column stays against tlm's threads).
  for name in tlm tlm-reference SystemC tlm-methods SystemC-methods; do
    prog="$tlm_bin/pipeline"
    args="$n"
    [ $name = tlm-reference ] && args="$n reference"
    [ "${name%-methods}" = SystemC ] && prog="$work/systemc_pipeline"
    [ "${name#*-}" = methods ] && args="$n methods"
    # shellcheck disable=SC2086
    irefs=$(valgrind --tool=cachegrind --cache-sim=no --cachegrind-out-file="$work/cg.out" \
      "$prog" $args 2>&1 >/dev/null | sed -n 's/.*I *refs: *\([0-9,]*\).*/\1/p' | tr -d ,)
    [ -z "$base" ] && base=$irefs
    echo "| ${name%-*} \`pipeline $args\` | $(echo "$irefs" | group) | $(awk -v i="$irefs" -v n=$n 'BEGIN {printf "%.0f", i / n}' | group) | $(awk -v i="$irefs" -v b="$base" 'BEGIN {printf "%.2f", i / b}') |"
  done
}

# tlm's clocks with 100,000 and with 100 processes, 1,000,000 activations each: whole program
# (elaboration and teardown included) and machine-independent.
clocks_instr_table() {
  echo "| program | instructions | per activation | / 100 processes |"
  echo "|---|---:|---:|---:|"
  local args irefs base=""
  for args in "100 10000" "100000 10"; do
    # shellcheck disable=SC2086
    irefs=$(valgrind --tool=cachegrind --cache-sim=no --cachegrind-out-file="$work/cg.out" \
      "$tlm_bin/clocks" $args 2>&1 >/dev/null | sed -n 's/.*I *refs: *\([0-9,]*\).*/\1/p' | tr -d ,)
    [ -z "$base" ] && base=$irefs
    echo "| tlm \`clocks $args\` | $(echo "$irefs" | group) | $(awk -v i="$irefs" 'BEGIN {printf "%.0f", i / 1e6}') | $(awk -v i="$irefs" -v b="$base" 'BEGIN {printf "%.2f", i / b}') |"
  done
}

# tlm's and SystemC's registers (method processes on a clock edge, signals): whole program.
registers_instr_table() {
  local args="1000 10000" name prog irefs base=""
  echo "| program | instructions | per activation | / tlm |"
  echo "|---|---:|---:|---:|"
  for name in tlm SystemC; do
    prog="$tlm_bin/registers"
    [ $name = SystemC ] && prog="$work/systemc_registers"
    # shellcheck disable=SC2086
    irefs=$(valgrind --tool=cachegrind --cache-sim=no --cachegrind-out-file="$work/cg.out" \
      "$prog" $args 2>&1 >/dev/null | sed -n 's/.*I *refs: *\([0-9,]*\).*/\1/p' | tr -d ,)
    [ -z "$base" ] && base=$irefs
    echo "| $name \`registers $args\` | $(echo "$irefs" | group) | $(awk -v i="$irefs" 'BEGIN {printf "%.0f", i / 1e7}') | $(awk -v i="$irefs" -v b="$base" 'BEGIN {printf "%.2f", i / b}') |"
  done
}

# --- processes in bounded memory: churn ----------------------------------------------------
# Peak resident memory (GNU time's %M) of tlm's churn: N processes spawned over the run, at
# most 64 alive at once; the goal: 10,000,000 within 1.2x of 100,000.
churn_table() {
  local n peak wall out base=""
  echo "| command | stdout | peak KB | wall_s | / 100,000 |"
  echo "|---|---|---:|---:|---:|"
  for n in 100000 1000000 10000000; do
    /usr/bin/time -f '%M' -o "$work/churn.time" "$tlm_bin/churn" $n >"$work/o" 2>"$work/e"
    peak=$(tail -1 "$work/churn.time")
    wall=$(wall_of "$work/e")
    out=$(cat "$work/o")
    [ -z "$base" ] && base=$peak
    echo "| \`churn $n\` | \`$out\` | $(echo "$peak" | group) | $wall | $(awk -v a="$peak" -v b="$base" 'BEGIN {printf "%.2f", a / b}') |"
  done
}

# --- the model through rtaccel render -----------------------------------------------------
model_table() {
  local f k j best
  declare -A walls ns
  for k in 1 2 3; do
    for f in at lt untimed; do
      j="$work/$f.json"
      "$rtaccel" render scenes/seed.pov --size 320x240 --fidelity $f --out "$work/$f.png" \
        --error-map "$work/$f-err.png" --stats "$j" >/dev/null
      # The first "sim_wall_s" is the contract key (the "wall" object repeats it).
      walls[$f]+="$(sed -n 's/^ *"sim_wall_s": *\([0-9.e-]*\),*$/\1/p' "$j" | head -1) "
      ns[$f]=$(sed -n 's/^ *"ns_per_test": *\([0-9.a-z]*\),*$/\1/p' "$j" | head -1)
    done
  done
  local base
  base=$(echo "${walls[untimed]}" | tr ' ' '\n' | grep . | least)
  echo "| fidelity | sim_wall_s, least of 3 (each) | / untimed | simulated ns per test |"
  echo "|---|---:|---:|---:|"
  for f in at lt untimed; do
    best=$(echo "${walls[$f]}" | tr ' ' '\n' | grep . | least)
    local each="" w
    for w in ${walls[$f]}; do each+="$(printf '%.4f' "$w") "; done
    local sim="-"
    [ "${ns[$f]}" != null ] && sim=$(printf '%.1f' "${ns[$f]}")
    echo "| $f | $(printf '%.4f' "$best") (${each% }) | $(awk -v a="$best" -v b="$base" 'BEGIN {printf "%.1f", a / b}') | $sim |"
  done
}

# --- where at's time goes: instructions by layer (cachegrind) ------------------------------
# Each function's instructions (cg_annotate, by the source file of the code, inlined code
# included) summed by layer; `at` against `untimed` on the seed workload, the same program.
profile_cmd="target/release/examples/accel_bench 320 240 --preset seed-parallel --fidelity F --rounds 1"
at_profile() {
  local f
  for f in at lt untimed; do
    valgrind --tool=cachegrind --cache-sim=no --cachegrind-out-file="$work/cg.$f" \
      "$tlm_bin"/accel_bench 320 240 --preset seed-parallel --fidelity $f \
      --rounds 1 >"$work/profile.$f" 2>/dev/null
    cg_annotate --threshold=0 --show-percs=no "$work/cg.$f" 2>/dev/null | awk '
      /PROGRAM TOTALS/ { next }
      $1 ~ /^[0-9,]+$/ && $2 ~ /:/ {
        n = $1; gsub(",", "", n); file = $2; sub(/:.*/, "", file)
        fn = $2; sub(/^[^:]*:/, "", fn)
        # Library code inlined into ours (core, alloc) counts where it was inlined.
        if (file ~ /^\/rustc\//) file = fn
        layer = "other: workload generation, std, libc"
        gsub(/::/, "/", file)
        if (file ~ /tlm\/(src\/)?kernel\//) layer = "kernel: scheduler, run loop, time queue, waits"
        else if (file ~ /tlm\/(src\/)?(fifo|event|signal|mutex|semaphore|clock)/) layer = "kernel channels: FIFOs, events"
        else if (file ~ /tlm\/(src\/)?(tlm|trace)/) layer = "TLM transport, trace probes"
        else if (file ~ /modules\/(src\/)?accel\/at\//) layer = "at modules: stages, issue, collector, host, link ends"
        else if (file ~ /modules\/(src\/)?accel\/lt(\.rs|\/)/) layer = "lt: schedule, host"
        else if (file ~ /modules\/(src\/)?accel\/pipe(\.rs|\/)/) layer = "timing rule: unit reservation tables"
        else if (file ~ /modules\/(src\/)?accel\/(link|cache|nearest|counts)/) layer = "link, cache, nearest hit, counts"
        else if (file ~ /modules\/(src\/)?(datapath|arith)\// || file ~ /fixed(-|\/)/) layer = "datapath: bit-true arithmetic"
        else if (file ~ /malloc|alloc::|alloc\//) layer = "allocation"
        sum[layer] += n; total += n
      }
      END { for (l in sum) printf "%s\t%d\t%d\n", l, sum[l], total }' >"$work/layers.$f"
  done
  local tests
  tests=$(sed -n 's/.* tests=\([0-9]*\).*/\1/p' "$work/profile.at" | head -1)
  echo "| layer | at instructions | at per test | lt per test | untimed per test |"
  echo "|---|---:|---:|---:|---:|"
  # Every layer of either profile, at's order first.
  cut -f1 "$work/layers.at" "$work/layers.lt" | sort -u >"$work/layers.all"
  {
    sort -t"$(printf '\t')" -k2,2nr "$work/layers.at" | cut -f1
    grep -vxF -f <(cut -f1 "$work/layers.at") "$work/layers.all" || true
  } | while IFS= read -r layer; do
    local n l u
    n=$(awk -F'\t' -v l="$layer" '$1 == l {print $2}' "$work/layers.at")
    l=$(awk -F'\t' -v l="$layer" '$1 == l {print $2}' "$work/layers.lt")
    u=$(awk -F'\t' -v l="$layer" '$1 == l {print $2}' "$work/layers.untimed")
    echo "| $layer | $(echo "${n:-0}" | group) | $(awk -v a="${n:-0}" -v t="$tests" 'BEGIN {printf "%.0f", a / t}') | $(awk -v a="${l:-0}" -v t="$tests" 'BEGIN {printf "%.0f", a / t}') | $(awk -v a="${u:-0}" -v t="$tests" 'BEGIN {printf "%.0f", a / t}') |"
  done
  local at_total lt_total un_total
  at_total=$(head -1 "$work/layers.at" | cut -f3)
  lt_total=$(head -1 "$work/layers.lt" | cut -f3)
  un_total=$(head -1 "$work/layers.untimed" | cut -f3)
  echo "| **whole program** | $(echo "$at_total" | group) | $(awk -v a="$at_total" -v t="$tests" 'BEGIN {printf "%.0f", a / t}') | $(awk -v a="$lt_total" -v t="$tests" 'BEGIN {printf "%.0f", a / t}') | $(awk -v a="$un_total" -v t="$tests" 'BEGIN {printf "%.0f", a / t}') |"
  echo
  echo "at / untimed by instructions: $(awk -v a="$at_total" -v b="$un_total" 'BEGIN {printf "%.2f", a / b}'), lt / untimed: $(awk -v a="$lt_total" -v b="$un_total" 'BEGIN {printf "%.2f", a / b}') (whole program, the workload's generation included on all sides); $(sed -n 's/.*activations_per_test=\([0-9.]*\).*/\1/p' "$work/profile.at") kernel activations per test at at."
}

# --- the contention workload through rtaccel report --contention ---------------------------
contention_table() {
  local d="$work/contention"
  "$rtaccel" report scenes/seed.pov --size 8x6 --formats q16.16 --presets seed-parallel \
    --fidelities at --contention --out "$d" >/dev/null 2>&1
  cat "$d/contention-wall.md"
  echo
  echo "lt's cycles against at's on the same runs:"
  echo
  cat "$d/contention.md"
}

# --- the word-length search through rtaccel tune -------------------------------------------
# Wall time of the whole search (range analysis, search image, full-image refinement, the
# candidates), timed with date around the command; rounds repeat it.
tune_table() {
  local scene size walls w t0 t1 best each
  echo "| scene | size | wall s, least of $rounds (each) | renders (search + full) | choice | DSP48E | PSNR dB |"
  echo "|---|---|---:|---:|---|---:|---:|"
  for scene in seed; do
    size=320x240
    walls=""
    for _ in $(seq "$rounds"); do
      t0=$(date +%s.%N)
      "$rtaccel" tune "scenes/$scene.pov" --size "$size" --out "$work/tune" --rerun >"$work/tune.out" 2>"$work/tune.err"
      t1=$(date +%s.%N)
      walls+="$(awk -v a="$t0" -v b="$t1" 'BEGIN {printf "%.2f", b - a}') "
    done
    best=$(echo "$walls" | tr ' ' '\n' | grep . | least)
    each="${walls% }"
    local renders choice dsp psnr
    renders=$(sed -n 's/^tune: \([0-9]*\) renders of [0-9x]* searched, \([0-9]*\) of .*/\1 + \2/p' "$work/tune.err")
    choice=$(sed -n 's/^choice: \([^ ]*\) .*/\1/p' "$work/tune.out")
    dsp=$(sed -n 's/^dsp48e = //p' "$work/tune/tuned.toml")
    psnr=$(sed -n 's/^psnr_db = "\(.*\)"/\1/p' "$work/tune/tuned.toml")
    echo "| $scene.pov | $size | $best ($each) | $renders | $choice | $dsp | $psnr |"
  done
}

# --- memory: streamed renders and traces ---------------------------------------------------
# Peak resident memory (GNU time's %M) of whole runs: large untimed renders (row by row: the
# image buffers and a bounded working set) and every ray of a 320x240 `at` render traced to a
# VCD streamed to disk as the simulation runs.
memory_table() {
  local size args peak wall bytes out
  echo "| run | goal | peak MB | wall s | output |"
  echo "|---|---|---:|---:|---|"
  for size in 4096x4096 8192x8192; do
    /usr/bin/time -f '%M %e' -o "$work/mem.time" "$rtaccel" render scenes/seed.pov --size $size \
      --fidelity untimed --out "$work/big.png" --error-map "$work/big-err.png" \
      --stats "$work/big.json" >/dev/null 2>&1
    read -r peak wall <"$work/mem.time"
    bytes=$(stat -c %s "$work/big.png")
    local goal="< 600 MB"
    [ $size = 8192x8192 ] && goal="< 1.2 GB"
    echo "| \`render --size $size --fidelity untimed\` | $goal | $((peak / 1024)) | $wall | PNG $((bytes / 1048576)) MiB |"
    rm -f "$work/big.png" "$work/big-err.png"
  done
  /usr/bin/time -f '%M %e' -o "$work/mem.time" "$rtaccel" render scenes/seed.pov --size 320x240 \
    --vcd "$work/all.vcd" --trace-rays 0..1000000 --out "$work/t.png" --error-map "$work/t-err.png" \
    --stats "$work/t.json" >/dev/null 2>&1
  read -r peak wall <"$work/mem.time"
  bytes=$(stat -c %s "$work/all.vcd")
  echo "| \`render --size 320x240 --vcd FILE --trace-rays 0..1000000\` (at, every ray) | < 300 MB | $((peak / 1024)) | $wall | VCD $((bytes / 1048576)) MiB |"
  rm -f "$work/all.vcd"
}

# --- output ---------------------------------------------------------------------------------
{
  echo "## Kernel against SystemC 2.3"
  echo
  echo "$kernel_head"
  echo
  echo "$rounds rounds, each running every command once on each side (tlm, then SystemC); SystemC runs \`clocks 100000 10\` in the first round only. Wall time of the simulation run alone, from each program's \`wall_s=\`. tlm: Rust $rustc_v, release profile; SystemC: Debian's libsystemc-dev, g++ $gxx_v \`$cxxflags\`."
  echo
  kernel_table
  echo
  echo "Cost per activation with the number of processes (\`clocks 100000 10\` against \`clocks 100 10000\`, 1,000,000 activations each), from the same runs: the simulation alone and with the elaboration (the program creating its processes, \`elab_s=\`) included. The goal for tlm: within 2.5x, elaboration included."
  echo
  scaling_table
  echo
  echo "## Kernel instructions (cachegrind)"
  echo
  if command -v valgrind >/dev/null; then
    header "valgrind --tool=cachegrind --cache-sim=no PROGRAM 100000"
    echo "Whole program, elaboration included; independent of the machine's load."
    echo
    instr_table
    echo
    echo "The cost per activation with the number of processes, by instructions (whole program: the processes' creation, the simulation and the teardown):"
    echo
    clocks_instr_table
    echo
    echo "Method processes: \`registers 1000 10000\` (1,000 methods on one clock's rising edge, 10,000 edges: 10,000,000 activations, each reading a signal and writing one), whole program:"
    echo
    registers_instr_table
  else
    echo "Not measured: valgrind is not installed."
  fi
  echo
  echo "## Kernel: processes in bounded memory"
  echo
  header "/usr/bin/time -f %M target/release/examples/churn N"
  echo "Peak resident memory of the whole process (GNU time's %M) as the number of processes spawned over the run grows, at most 64 alive at once (a finished thread's slot is reused); one run each."
  echo
  churn_table
  echo
  echo "## Model: the seed scene through \`rtaccel render\`"
  echo
  header "rtaccel render scenes/seed.pov --size 320x240 --fidelity F --stats FILE"
  echo "Defaults otherwise (seed-parallel, q16.16, textbook, Sce-Mi link, one ray in flight). \`sim_wall_s\` from the stats JSON: wall time inside the accelerator model; rounds alternate the fidelities."
  echo
  model_table
  echo
  echo "## Model: where at's (and lt's) time goes"
  echo
  if command -v valgrind >/dev/null; then
    header "$profile_cmd"
    echo "Instructions of each function (valgrind --tool=cachegrind, cg_annotate) summed by the layer of its source file, inlined code counted where it was written; independent of the machine's load. The seed workload (280,112 tests) through \`seed-parallel\`."
    echo
    at_profile
  else
    echo "Not measured: valgrind is not installed."
  fi
  echo
  echo "## Model: the contention workload"
  echo
  header "rtaccel report scenes/seed.pov --size 8x6 --formats q16.16 --presets seed-parallel --fidelities at --contention --out DIR"
  echo "scenes/many.pov (251 objects) at 64x48, textbook q16.16, each workload once at each fidelity in turn; \`sim_wall_s\` of each run."
  echo
  contention_table
  echo
  echo "## Model: the word-length search (\`rtaccel tune\`)"
  echo
  header "rtaccel tune scenes/seed.pov --size 320x240 --out DIR"
  echo "seed-parallel, robust, 50 dB target; the whole command (f64 pass and range analysis, the search on 160x120, the refinement on 320x240, the uniform formats measured). It must stay under 30 s."
  echo
  tune_table
  echo
  echo "## Model: memory of streamed renders and traces"
  echo
  header "/usr/bin/time -f %M rtaccel render scenes/seed.pov ..."
  echo "Peak resident memory of the whole process (GNU time's %M) and its wall time; one run each. Renders go row by row (memory is the image buffers and a bounded working set) and the VCD is written as the simulation runs."
  echo
  memory_table
} >"$work/tables.md"

cat "$work/tables.md"
if [ "$write" = 1 ]; then
  . benches/block.sh
  write_block benches/run.sh "$work/tables.md"
fi
