#!/usr/bin/env bash
# The robustness benchmark of issue 27 (docs/performance.md#robustness): a 100-draw evaluation of
# the static PID and the reference's CIRL policy on the paper's normal test, each rollout on a
# plant of its own (bench/robustness.yaml), on 1 and 2 threads and over 2 MPI ranks; it checks
# that the three runs report the same draws, rewards and robustness table. Then the micro-benchmark
# of one rollout on the nominal plant against one on a drawn plant (gainsched_rollout_drawing).
#
#   scripts/bench-robustness.sh [build-dir]        (default: build)
#   GAINSCHED_BENCH_REPEATS=5 scripts/bench-robustness.sh   median of 5 runs per figure
#
# "evaluation s" is the time gainsched reports for the study (summary.json's wall_seconds: the
# evaluation, no start-up); "wall s" and "user CPU s" are the whole command's (/usr/bin/time).
set -euo pipefail

root=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-build}
[[ "${build}" = /* ]] || build="${root}/${build}"
cli="${build}/bin/gainsched"
repeats=${GAINSCHED_BENCH_REPEATS:-3}

for tool in "${cli}" /usr/bin/time; do
  if [[ ! -x "${tool}" ]]; then
    echo "bench-robustness.sh: ${tool} not found (build first; /usr/bin/time is Debian's time)" >&2
    exit 2
  fi
done

work=$(mktemp -d)
trap 'rm -rf "${work}"' EXIT

# shellcheck source=bench-lib.sh
source "${root}/scripts/bench-lib.sh"

# run_once <out-dir> <command...>: prints "wall user evaluation_s" of one run
run_once() {
  local out=$1
  shift
  /usr/bin/time -f '%e %U' -o "${out}.time" "$@" --out "${out}" --force >"${out}.log" 2>&1 || {
    echo "bench-robustness.sh: $* failed:" >&2
    cat "${out}.log" >&2
    exit 1
  }
  local evaluation_s
  evaluation_s=$(python3 -c "import json, sys; print(json.load(open(sys.argv[1]))['wall_seconds'])" \
    "${out}/summary.json")
  echo "$(cat "${out}.time") ${evaluation_s}"
}

# measure <name> <command...>: the median of each column of run_once's over the repeats
measure() { measure_median run_once 3 "$@"; }

experiment="${root}/bench/robustness.yaml"
echo "100-draw robustness evaluation (bench/robustness.yaml: 2 controllers x 100 rollouts x 119 steps), median of ${repeats} run(s)"
echo
printf '| run | evaluation s | wall s | user CPU s |\n|---|---|---|---|\n'
for threads in 1 2; do
  read -r w u e < <(measure "threads-${threads}" "${cli}" run "${experiment}" --threads "${threads}")
  printf '| %s thread(s) | %s | %s | %s |\n' "${threads}" "${e}" "${w}" "${u}"
done
runs=(threads-1 threads-2)
# An MPI build links libmpi (-DGAINSCHED_MPI=ON).
if command -v mpirun >/dev/null && ldd "${cli}" | grep -q libmpi; then
  read -r w u e < <(OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 \
    measure mpi-2 mpirun -n 2 "${cli}" run "${experiment}" --threads 1)
  printf '| 2 MPI ranks x 1 thread | %s | %s | %s |\n' "${e}" "${w}" "${u}"
  runs+=(mpi-2)
else
  echo "(no MPI build or no mpirun: the MPI row is skipped)"
fi

# The same draws, rewards and robustness table, whatever the threads and ranks.
python3 - "${work}" "${runs[@]}" <<'EOF'
import json, sys
work, runs = sys.argv[1], sys.argv[2:]
keys = ("drawn_parameters", "test_reward", "robustness")
first = json.load(open(f"{work}/{runs[0]}/summary.json"))
for run in runs[1:]:
    other = json.load(open(f"{work}/{run}/summary.json"))
    for key in keys:
        if first[key] != other[key]:
            sys.exit(f"bench-robustness.sh: {key} differs between {runs[0]} and {run}")
print(f"\nThe {len(runs)} runs report identical {', '.join(keys)}.")
EOF

echo
echo "One rollout of the reference's CIRL policy on the normal test, nominal against drawn plant:"
"${build}/bin/gainsched_rollout_drawing" --benchmark_repetitions=$((repeats < 3 ? 3 : repeats)) \
  --benchmark_report_aggregates_only=true 2>&1 | grep -E 'median|Benchmark'
