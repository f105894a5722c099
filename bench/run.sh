#!/usr/bin/env bash
# Run the demfem benchmarks and write bench/RESULTS.md (see bench/README.md).
#
#   bench/run.sh [BUILD_DIR]        BUILD_DIR defaults to build/ (configured if it is not)
#
# Environment (all optional):
#   REPS=3             repetitions of each (case, thread count); the table shows the median
#   THREADS="1 2"      thread counts; the speed-up column is last / first
#   STEPS=2000         timed cycles per run
#   INTERLEAVE=100     demfem also runs each case once per repetition with its timed steps
#                      alternating 1 and LAST threads every INTERLEAVE steps (THREADS must
#                      begin with 1): the speed-up of one run, which a machine whose speed
#                      drifts between runs does not skew; 0: no such runs (none either
#                      with one thread count)
#   CASES="..."        case names below [the four 10k/100k cases of the original set]
#   SIZES="..."        keep only the cases of these sizes, e.g. SIZES="10k" or "10k 100k"
#   ENGINES="demfem"   codes to run (each is a set of engine_* functions below), e.g.
#                      ENGINES="demfem demfem_portable lammps lammps_classic liggghts yade";
#                      the peers run MPI ranks (LAMMPS, LIGGGHTS) or OpenMP threads
#                      (YADE -j) for THREADS. demfem_portable: demfem built without
#                      -march=native in PORTABLE_BUILD_DIR [BUILD_DIR-portable];
#                      lammps_classic: LAMMPS with gran/hooke/history, gran/hertz/history
#   PEER_GRID=floor    the peers' MPI grid cuts the box across the floor, so that each rank
#                      gets its share of the bed; default: the codes' own grid
#   PEER_BIND=core     each MPI rank bound to a core; none: not bound
#   PEER_MPI_YIELD=1   peers' idle MPI ranks yield the core (mpi_yield_when_idle); 0: not
#   BUILD_JOBS=nproc   parallel jobs of the demfem build
#   SETTLE_THREADS=1   threads for the one-off settling runs that fill the cache
#   CACHE_DIR=...      settled packings [BUILD_DIR/bench-cache, git-ignored]
#   RESULTS=...        the Markdown file to write [bench/RESULTS.md]
#   RESULTS_NOTE=...   Markdown text put under the table
#   REPORT_ONLY=1      run nothing: write RESULTS from the raw lines of the last run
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
INTERLEAVE=${INTERLEAVE:-100}
THREADS=${THREADS:-"1 2"}
STEPS=${STEPS:-2000}
ENGINES=${ENGINES:-demfem}
SETTLE_THREADS=${SETTLE_THREADS:-1}
CACHE_DIR=${CACHE_DIR:-$build_dir/bench-cache}
RESULTS=${RESULTS:-$here/RESULTS.md}
raw_dir=$build_dir/bench-results
mkdir -p "$CACHE_DIR" "$raw_dir"
raw=$raw_dir/raw.txt
[[ ${REPORT_ONLY:-0} == 1 ]] || : >"$raw"

# ---------------------------------------------------------------------------
# The cases: name, then the case's options of bench_settled_bed (anything but the
# thread count, the step count and the cache). Another engine reads the same name
# and builds the same model in its own input language.
# ---------------------------------------------------------------------------
# The 1M beds are the 10k beds mirrored 10 x 10 times side by side, then settled with
# friction (bench/README.md: settling a 1M bed from a lattice takes hours here); the 2D
# 100k bed is the 2D 10k bed mirrored 10 times, a bed as deep as the 10k one (bench/README.md).
all_cases=(
  "3d-linear-10k   --dim 3 --n 10000  --law linear"
  "3d-linear-100k  --dim 3 --n 100000 --law linear"
  "2d-linear-10k   --dim 2 --n 10000  --law linear"
  "3d-hertz-10k    --dim 3 --n 10000  --law hertz"
  "3d-linear-1m    --dim 3 --n 1000000 --law linear --tile 10 --tile-from $CACHE_DIR/3d-linear-10k.csv"
  "3d-hertz-100k   --dim 3 --n 100000 --law hertz"
  "3d-hertz-1m     --dim 3 --n 1000000 --law hertz --tile 10 --tile-from $CACHE_DIR/3d-hertz-10k.csv"
  "2d-linear-100k  --dim 2 --n 100000 --law linear --tile 10 --tile-from $CACHE_DIR/2d-linear-10k.csv"
  "3d-wide-100k    --dim 3 --n 100000 --law linear --radius-ratio 10 --settle-mass-floor 0.8 --settle-gravity 20"
)
CASES=${CASES:-"3d-linear-10k 3d-linear-100k 2d-linear-10k 3d-hertz-10k"}
if [[ -n ${SIZES:-} ]]; then
  kept=""
  for c in $CASES; do
    for s in $SIZES; do
      [[ $c == *-"$s" ]] && kept="$kept $c"
    done
  done
  CASES=${kept# }
fi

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
  cmake --build "$build_dir" -j"${BUILD_JOBS:-$(nproc)}" --target bench_settled_bed >/dev/null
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
  if [[ ! -f $cache || ! -f $cache.start ]]; then
    [[ -f $cache ]] || echo "  demfem $1: settling (once; cached in $cache)" >&2
    # --steps 0: settle (if the cache is missing or stale) and report the packing at rest,
    # whose time step the other codes use.
    # shellcheck disable=SC2046
    "$demfem_bin" $(case_args "$1") --threads "$SETTLE_THREADS" --steps 0 --cache "$cache" \
      2>>"$raw_dir/settle-$1.log" >"$cache.start"
  fi
}

engine_demfem_time_step() { # case -> demfem's time step of the packing at rest
  sed -n 's/.* time_step=\([^ ]*\).*/\1/p' "$(engine_demfem_cache "$1").start"
}

demfem_timed_run() { # program case threads [more options]
  # shellcheck disable=SC2046
  "$1" $(case_args "$2") --threads "$3" --steps "$STEPS" \
    --cache "$(engine_demfem_cache "$2")" "${@:4}" 2>>"$raw_dir/run-$2.log"
}
engine_demfem_run() { demfem_timed_run "$demfem_bin" "$@"; } # case threads [more options]

# demfem_portable: demfem built without -march=native (DEMFEM_NATIVE=OFF), as a
# distribution packages it, in PORTABLE_BUILD_DIR [BUILD_DIR-portable]; it runs the same
# cases from the same cache, and its results must be the same bits as the native build's.
portable_dir=${PORTABLE_BUILD_DIR:-$build_dir-portable}
engine_demfem_portable_setup() {
  if [[ ! -f $portable_dir/CMakeCache.txt ]]; then
    cmake -S "$root" -B "$portable_dir" -DCMAKE_BUILD_TYPE=Release -DDEMFEM_NATIVE=OFF \
      -DDEMFEM_BUILD_TESTS=OFF -DDEMFEM_BUILD_BENCH=ON >/dev/null
  fi
  cmake --build "$portable_dir" -j"${BUILD_JOBS:-$(nproc)}" --target bench_settled_bed >/dev/null
}
engine_demfem_portable_describe() {
  echo "demfem_portable: the same sources, DEMFEM_NATIVE=$(sed -n 's/^DEMFEM_NATIVE:[A-Z]*=//p' \
    "$portable_dir/CMakeCache.txt") (the compiler's default x86-64 target; the kernels chosen at run time for the processor where dem/ has variants)"
}
engine_demfem_portable_prepare() { engine_demfem_prepare "$1"; }
engine_demfem_portable_run() { demfem_timed_run "$portable_dir/bench/bench_settled_bed" "$@"; }

# LAMMPS, LIGGGHTS, YADE -----------------------------------------------------
# Debian's packages (apt-get install lammps liggghts yade time python3-scipy); the work
# is in bench/peers.py. Each reads demfem's settled packing of the case (so demfem
# settles it first, even when it is not among ENGINES) and runs with demfem's time step
# and the same contact parameters (bench/README.md, "Parameter mapping"). Their inputs,
# logs and final packings are in $CACHE_DIR/peers/ENGINE/CASE.
peers_py=(/usr/bin/python3 "$here/peers.py")
peer_dir() { echo "$CACHE_DIR/peers/$1/$2"; }
peer_setup() {
  "${peers_py[@]}" available "$1" && { [[ -x $demfem_bin ]] || engine_demfem_setup; }
}
peer_prepare() {
  engine_demfem_prepare "$2"
  # shellcheck disable=SC2046
  "${peers_py[@]}" prepare "$1" "$(peer_dir "$1" "$2")" "$(engine_demfem_cache "$2")" \
    "$(engine_demfem_time_step "$2")" $(case_args "$2")
}
peer_run() {
  # shellcheck disable=SC2046
  "${peers_py[@]}" run "$1" "$(peer_dir "$1" "$2")" "$3" "$STEPS" $(case_args "$2") \
    2>>"$raw_dir/run-$2.log"
}
for peer in lammps lammps_classic liggghts yade; do
  eval "engine_${peer}_setup() { peer_setup $peer; }"
  eval "engine_${peer}_describe() { \"\${peers_py[@]}\" describe $peer; }"
  eval "engine_${peer}_prepare() { peer_prepare $peer \"\$1\"; }"
  eval "engine_${peer}_run() { peer_run $peer \"\$1\" \"\$2\"; }"
done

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

# Repetitions outermost, so that slow phases of a shared machine spread over all cases;
# the codes innermost, so that they alternate on each (case, thread count).
for rep in $(seq 1 "$([[ ${REPORT_ONLY:-0} == 1 ]] && echo 0 || echo "$REPS")"); do
  for c in $CASES; do
    for t in $THREADS; do
      for e in "${engines[@]}"; do
        line=$("engine_${e}_run" "$c" "$t") || true
        echo "engine=$e case=$c rep=$rep threads_requested=$t load=$(cut -d' ' -f1 /proc/loadavg) $line" \
          | tee -a "$raw" >&2
      done
    done
    if (( INTERLEAVE > 0 )) && [[ " ${engines[*]} " == *" demfem "* && ${THREADS%% *} == 1 &&
      ${THREADS##* } != 1 ]]; then
      line=$(engine_demfem_run "$c" "${THREADS##* }" --interleave "$INTERLEAVE") || true
      echo "engine=demfem case=$c rep=$rep threads_requested=interleaved load=$(cut -d' ' -f1 /proc/loadavg) $line" \
        | tee -a "$raw" >&2
    fi
  done
done

# ---------------------------------------------------------------------------
# RESULTS.md
# ---------------------------------------------------------------------------
first_t=${THREADS%% *}
last_t=${THREADS##* }
cpu=$(sed -n 's/^model name[[:space:]]*: //p' /proc/cpuinfo | head -n1)
cores=$(nproc)
mem=$(awk '/^MemTotal/ { printf "%.1f GiB", $2 / 1048576 }' /proc/meminfo)
commit=$(git -C "$root" rev-parse --short HEAD 2>/dev/null || echo unknown)
if [[ -n $(git -C "$root" status --porcelain 2>/dev/null) ]]; then
  commit="$commit (with uncommitted changes)"
fi
# The hand-written sections at the end of RESULTS.md ("Earlier measurements", kept from
# runs with other settings, and the "Optimisation log") outlive the rewrite: everything
# from the first of those headings on.
optimisation_log=
if [[ -f $RESULTS ]]; then
  optimisation_log=$(awk '/^## (Earlier measurements|Optimisation log)/ { keep = 1 } keep' "$RESULTS")
fi
loads=$(sed -n 's/.* load=\([^ ]*\).*/\1/p' "$raw" | sort -g | awk 'NR == 1 { lo = $1 } { hi = $1; s += $1 } END { if (NR) printf "%s-%s (mean %.2f)", lo, hi, s / NR }')

{
  echo "# Benchmark results"
  echo
  echo "Written by \`bench/run.sh\`; see \`bench/README.md\` for the cases, the parameter mapping of the other codes and how to read this."
  echo
  echo "- date: $(date -u '+%Y-%m-%d %H:%M UTC')"
  echo "- machine: $cpu, $cores cores (nproc), $mem; $(uname -sr)"
  echo "- load average (1 min) at the start of the runs: $loads; at the end: $(cut -d' ' -f1-3 /proc/loadavg)"
  for e in "${engines[@]}"; do
    echo "- $("engine_${e}_describe")"
  done
  echo "- git commit: $commit"
  echo "- OpenMP waiting: OMP_WAIT_POLICY=${OMP_WAIT_POLICY:-(not set)}, GOMP_SPINCOUNT=${GOMP_SPINCOUNT:-(not set)}; MPI ranks yield when idle: $([[ ${PEER_MPI_YIELD:-1} == 1 ]] && echo yes || echo no)"
  echo "- $STEPS timed steps per run, $REPS repetitions of each (case, threads, code), the codes alternating; the median is shown, with the range of the repetitions"
  echo
  /usr/bin/python3 "$here/report.py" "$raw" "$first_t" "$last_t"
  echo
  if [[ -n ${RESULTS_NOTE:-} ]]; then
    echo "$RESULTS_NOTE"
    echo
  fi
  echo "Raw lines (one per run) are in \`$raw\` when the script ran; the settled packings in \`$CACHE_DIR\`."
  if [[ -n $optimisation_log ]]; then
    echo
    echo "$optimisation_log"
  fi
} >"$RESULTS"

echo "wrote $RESULTS" >&2
