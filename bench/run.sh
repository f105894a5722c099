#!/usr/bin/env bash
# Run the demfem benchmarks and write bench/RESULTS.md (see bench/README.md).
#
#   bench/run.sh [BUILD_DIR]        BUILD_DIR defaults to build/ (configured if it is not)
#
# Environment (all optional):
#   REPS=3             repetitions of each (case, thread count); the table shows the median
#   THREADS="1 2"      thread counts; the speed-up column is last / first
#   STEPS=2000         timed cycles per run
#   CASES="..."        a subset of the case names below (default: all)
#   ENGINES="demfem"   codes to run (each is a set of engine_* functions below)
#   SETTLE_THREADS=1   threads for the one-off settling runs that fill the cache
#   CACHE_DIR=...      settled packings [BUILD_DIR/bench-cache, git-ignored]
#   RESULTS=...        the Markdown file to write [bench/RESULTS.md]
#   GOMP_SPINCOUNT     2000 unless it or OMP_WAIT_POLICY is set: idle OpenMP threads
#                      spin briefly, then sleep. libgomp's default (long spinning) makes
#                      many-thread runs up to 10 times slower when other jobs take a core;
#                      OMP_WAIT_POLICY=passive costs 20-25 % on an idle machine at 10k
#                      particles (see bench/README.md).
#
# Raw key=value lines of every run go to BUILD_DIR/bench-results/raw.txt.
set -euo pipefail

here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
root=$(cd "$here/.." && pwd)
build_dir=${1:-$root/build}
mkdir -p "$build_dir"
build_dir=$(cd "$build_dir" && pwd)

if [[ -z ${OMP_WAIT_POLICY:-} && -z ${GOMP_SPINCOUNT:-} ]]; then
  export GOMP_SPINCOUNT=2000
fi
REPS=${REPS:-3}
THREADS=${THREADS:-"1 2"}
STEPS=${STEPS:-2000}
ENGINES=${ENGINES:-demfem}
SETTLE_THREADS=${SETTLE_THREADS:-1}
CACHE_DIR=${CACHE_DIR:-$build_dir/bench-cache}
RESULTS=${RESULTS:-$here/RESULTS.md}
raw_dir=$build_dir/bench-results
mkdir -p "$CACHE_DIR" "$raw_dir"
raw=$raw_dir/raw.txt
: >"$raw"

# ---------------------------------------------------------------------------
# The cases: name, then the case's options of bench_settled_bed (anything but the
# thread count, the step count and the cache). Another engine reads the same name
# and builds the same model in its own input language.
# ---------------------------------------------------------------------------
all_cases=(
  "3d-linear-10k   --dim 3 --n 10000  --law linear"
  "3d-linear-100k  --dim 3 --n 100000 --law linear"
  "2d-linear-10k   --dim 2 --n 10000  --law linear"
  "3d-hertz-10k    --dim 3 --n 10000  --law hertz"
)
CASES=${CASES:-$(for c in "${all_cases[@]}"; do echo "${c%% *}"; done)}

case_args() { # name -> options
  local c
  for c in "${all_cases[@]}"; do
    if [[ ${c%% *} == "$1" ]]; then
      echo "${c#* }"
      return
    fi
  done
  echo "run.sh: unknown case '$1'" >&2
  exit 2
}

# ---------------------------------------------------------------------------
# Engines. Each engine NAME provides
#   engine_NAME_setup               build or find the code (once); non-zero: skip it
#   engine_NAME_describe            one line for the results header (version etc.)
#   engine_NAME_prepare CASE        make the settled packing of CASE (not timed)
#   engine_NAME_run CASE THREADS    one timed run; prints ONE line of key=value pairs
#                                   with at least particle_steps_per_second, and where
#                                   it can: bytes_per_particle, peak_rss_bytes_per_particle,
#                                   contacts_per_particle, rebuilds, time_step, checksum
# ---------------------------------------------------------------------------

# demfem ---------------------------------------------------------------------
demfem_bin=$build_dir/bench/bench_settled_bed

engine_demfem_setup() {
  if [[ ! -f $build_dir/CMakeCache.txt ]]; then
    cmake -S "$root" -B "$build_dir" -DCMAKE_BUILD_TYPE=Release -DDEMFEM_BUILD_BENCH=ON >/dev/null
  fi
  cmake --build "$build_dir" -j"$(nproc)" --target bench_settled_bed >/dev/null
}

engine_demfem_describe() {
  local cxx flags
  cxx=$(sed -n 's/^CMAKE_CXX_COMPILER:[A-Z]*=//p' "$build_dir/CMakeCache.txt")
  flags=$(sed -n 's/^CMAKE_BUILD_TYPE:[A-Z]*=//p' "$build_dir/CMakeCache.txt")
  native=$(sed -n 's/^DEMFEM_NATIVE:[A-Z]*=//p' "$build_dir/CMakeCache.txt")
  echo "demfem: $("${cxx:-c++}" --version | head -n1), CMAKE_BUILD_TYPE=$flags (-O3), DEMFEM_NATIVE=$native (-march=native), OpenMP"
}

engine_demfem_cache() { echo "$CACHE_DIR/$1.csv"; }

engine_demfem_prepare() {
  local cache
  cache=$(engine_demfem_cache "$1")
  if [[ ! -f $cache ]]; then
    echo "  demfem $1: settling (once; cached in $cache)" >&2
    # shellcheck disable=SC2046
    "$demfem_bin" $(case_args "$1") --threads "$SETTLE_THREADS" --steps 0 --cache "$cache" \
      2>"$raw_dir/settle-$1.log" >/dev/null
  fi
}

engine_demfem_run() {
  # shellcheck disable=SC2046
  "$demfem_bin" $(case_args "$1") --threads "$2" --steps "$STEPS" \
    --cache "$(engine_demfem_cache "$1")" 2>>"$raw_dir/run-$1.log"
}

# LAMMPS, LIGGGHTS, YADE -----------------------------------------------------
# Later work adds them here: engine_lammps_setup (find lmp, or return 1 to skip),
# engine_lammps_prepare (write an input deck for the case from case_args, settle
# with fix viscous/damping, write a restart or data file into $CACHE_DIR), and
# engine_lammps_run (read it, run $STEPS steps with "-sf omp -pk omp $2", and turn
# the loop time and memory lines of the log into the key=value line). Then
# ENGINES="demfem lammps" bench/run.sh. Same for liggghts and yade.

# ---------------------------------------------------------------------------
# Run
# ---------------------------------------------------------------------------
engines=()
for e in $ENGINES; do
  if ! declare -F "engine_${e}_run" >/dev/null; then
    echo "run.sh: no engine '$e' (define engine_${e}_* in bench/run.sh)" >&2
    exit 2
  fi
  echo "setting up $e" >&2
  if "engine_${e}_setup"; then
    engines+=("$e")
  else
    echo "run.sh: $e is not available; skipped" >&2
  fi
done

for e in "${engines[@]}"; do
  for c in $CASES; do
    "engine_${e}_prepare" "$c"
  done
done

# Repetitions outermost, so that slow phases of a shared machine spread over all cases.
for rep in $(seq 1 "$REPS"); do
  for e in "${engines[@]}"; do
    for c in $CASES; do
      for t in $THREADS; do
        line=$("engine_${e}_run" "$c" "$t")
        echo "engine=$e case=$c rep=$rep threads_requested=$t $line" | tee -a "$raw" >&2
      done
    done
  done
done

# ---------------------------------------------------------------------------
# RESULTS.md
# ---------------------------------------------------------------------------
value() { # key, then lines on stdin -> the values
  sed -n "s/.* $1=\([^ ]*\).*/\1/p"
}
select_runs() { # engine case threads -> matching raw lines
  grep " engine=$1 case=$2 rep=[0-9]* threads_requested=$3 " <(sed 's/^/ /' "$raw") || true
}
median() { # numbers on stdin -> median
  sort -g | awk '{ v[NR] = $1 } END { if (NR == 0) print "nan"; else if (NR % 2) print v[(NR + 1) / 2]; else print (v[NR / 2] + v[NR / 2 + 1]) / 2 }'
}
range() { # numbers on stdin -> "min-max" in millions
  sort -g | awk 'NR == 1 { lo = $1 } { hi = $1 } END { if (NR) printf "%.2f-%.2f", lo / 1e6, hi / 1e6 }'
}
fmt() { awk -v x="$1" -v f="$2" 'BEGIN { if (x == "nan" || x == "") print "-"; else printf f, x }'; }

first_t=${THREADS%% *}
last_t=${THREADS##* }
cpu=$(sed -n 's/^model name[[:space:]]*: //p' /proc/cpuinfo | head -n1)
cores=$(nproc)
mem=$(awk '/^MemTotal/ { printf "%.1f GiB", $2 / 1048576 }' /proc/meminfo)
commit=$(git -C "$root" rev-parse --short HEAD 2>/dev/null || echo unknown)
if [[ -n $(git -C "$root" status --porcelain 2>/dev/null) ]]; then
  commit="$commit (with uncommitted changes)"
fi

{
  echo "# Benchmark results"
  echo
  echo "Written by \`bench/run.sh\`; see \`bench/README.md\` for the cases and how to read this."
  echo
  echo "- date: $(date -u '+%Y-%m-%d %H:%M UTC')"
  echo "- machine: $cpu, $cores cores (nproc), $mem; $(uname -sr)"
  echo "- load average at the end: $(cut -d' ' -f1-3 /proc/loadavg)"
  for e in "${engines[@]}"; do
    echo "- $("engine_${e}_describe")"
  done
  echo "- git commit: $commit"
  echo "- OpenMP waiting: OMP_WAIT_POLICY=${OMP_WAIT_POLICY:-(not set)}, GOMP_SPINCOUNT=${GOMP_SPINCOUNT:-(not set)}"
  echo "- $STEPS timed steps per run, $REPS repetitions of each (case, threads); the median is shown, with the range of the repetitions"
  echo
  echo "| engine | case | N | law | dt [s] | particle-steps/s, $first_t thread(s) | particle-steps/s, $last_t threads | speed-up $last_t/$first_t | range [M/s], $first_t / $last_t | bytes/particle (model) | peak RSS bytes/particle | contacts/particle | rebuilds | same result for all thread counts |"
  echo "|---|---|---:|---|---:|---:|---:|---:|---|---:|---:|---:|---:|---|"
  for e in "${engines[@]}"; do
    for c in $CASES; do
      runs_first=$(select_runs "$e" "$c" "$first_t")
      runs_last=$(select_runs "$e" "$c" "$last_t")
      all_runs=$(grep " engine=$e case=$c " <(sed 's/^/ /' "$raw") || true)
      [[ -z $all_runs ]] && continue
      n=$(value n <<<"$all_runs" | head -n1)
      law=$(value law <<<"$all_runs" | head -n1)
      dt=$(value time_step <<<"$all_runs" | median)
      p1=$(value particle_steps_per_second <<<"$runs_first" | median)
      p2=$(value particle_steps_per_second <<<"$runs_last" | median)
      r1=$(value particle_steps_per_second <<<"$runs_first" | range)
      r2=$(value particle_steps_per_second <<<"$runs_last" | range)
      speedup=$(awk -v a="$p1" -v b="$p2" 'BEGIN { if (a > 0) printf "%.2f", b / a; else print "-" }')
      bpp=$(value bytes_per_particle <<<"$all_runs" | median)
      rss=$(value peak_rss_bytes_per_particle <<<"$all_runs" | median)
      cn=$(value contacts_per_particle <<<"$all_runs" | median)
      reb=$(value rebuilds <<<"$all_runs" | median)
      sums=$(value checksum <<<"$all_runs" | sort -u | wc -l)
      same=$([[ $sums == 1 ]] && echo yes || echo "NO ($sums different)")
      echo "| $e | $c | $n | $law | $(fmt "$dt" %.3g) | $(fmt "$p1" %.3g) | $(fmt "$p2" %.3g) | $speedup | $r1 / $r2 | $(fmt "$bpp" %.0f) | $(fmt "$rss" %.0f) | $(fmt "$cn" %.2f) | $(fmt "$reb" %.0f) | $same |"
    done
  done
  echo
  if [[ -n ${RESULTS_NOTE:-} ]]; then
    echo "$RESULTS_NOTE"
    echo
  fi
  echo "Raw lines (one per run) are in \`$raw\` when the script ran; the settled packings in \`$CACHE_DIR\`."
} >"$RESULTS"

echo "wrote $RESULTS" >&2
