#!/usr/bin/env bash
# The macro benchmark of issue 5: `gainsched train` of CIRL on
# examples/cstr_paper/setpoint_tracking.yaml with the paper's budget (4530 evaluations x 3 returns
# x 360 steps) on 1 and 2 threads, checking that both write the same policy.json; then the scaling
# run (bench/scaling.yaml), one factor of the cost at a time, on 1 thread.
#
#   scripts/bench-train.sh [build-dir]        (default: build)
#   GAINSCHED_BENCH_REPEATS=3 scripts/bench-train.sh build-perf   median of 3 runs per figure
#   GAINSCHED_BENCH_SCALING=0 ...                                  skip the scaling run
#
# Wall time and peak memory come from /usr/bin/time (Debian package `time`); "train s" is the
# training time gainsched itself reports (summary.json), without start-up. Timings on a shared
# machine vary: the user CPU time column is the steadier figure when other jobs compete.
set -euo pipefail

root=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-build}
[[ "${build}" = /* ]] || build="${root}/${build}"
cli="${build}/bin/gainsched"
repeats=${GAINSCHED_BENCH_REPEATS:-1}
scaling=${GAINSCHED_BENCH_SCALING:-1}

if [[ ! -x "${cli}" ]]; then
  echo "bench-train.sh: ${cli} not found; build first (cmake --build ${build})" >&2
  exit 2
fi
if [[ ! -x /usr/bin/time ]]; then
  echo "bench-train.sh: /usr/bin/time not found (apt-get install time)" >&2
  exit 2
fi

work=$(mktemp -d)
trap 'rm -rf "${work}"' EXIT

# shellcheck source=bench-lib.sh
source "${root}/scripts/bench-lib.sh"

# train <out-dir> <args...>: prints "wall user peak_kB train_s" of one run
train() {
  local out=$1
  shift
  /usr/bin/time -f '%e %U %M' -o "${out}.time" "${cli}" train "$@" --out "${out}" --force \
    >"${out}.log" 2>&1 || {
    echo "bench-train.sh: gainsched train $* failed:" >&2
    cat "${out}.log" >&2
    exit 1
  }
  local train_s
  train_s=$(sed -n 's/.*"wall_seconds": \([0-9.eE+-]*\).*/\1/p' "${out}/summary.json")
  echo "$(cat "${out}.time") ${train_s}"
}

# measure <name> <args...>: median over the repeats of each column of train's
measure() { measure_median train 4 "$@"; }

example="${root}/examples/cstr_paper/setpoint_tracking.yaml"
steps=$((4530 * 3 * 360))
echo "Paper-budget CIRL training (${steps} closed-loop steps), median of ${repeats} run(s)"
echo
printf '| threads | wall s | train s | user CPU s | us per step per core | peak RSS MB |\n'
printf '|---|---|---|---|---|---|\n'
declare -A wall
for threads in 1 2; do
  read -r w u m t < <(measure "paper-${threads}" "${example}" --controller cirl --threads "${threads}")
  wall[${threads}]=${w}
  printf '| %s | %s | %s | %s | %.2f | %.1f |\n' "${threads}" "${w}" "${t}" "${u}" \
    "$(echo "${u} * 1000000 / ${steps}" | bc -l)" "$(echo "${m} / 1024" | bc -l)"
done
echo
printf 'speedup 2 threads over 1 (wall): %.2f\n' "$(echo "${wall[1]} / ${wall[2]}" | bc -l)"
if cmp -s "${work}/paper-1/policy.json" "${work}/paper-2/policy.json"; then
  echo "policy.json: identical for 1 and 2 threads"
else
  echo "policy.json: DIFFERENT for 1 and 2 threads" >&2
  exit 1
fi

[[ "${scaling}" == 1 ]] || exit 0

echo
echo "Scaling (bench/scaling.yaml, 1 thread): one factor at a time from 20 particles, 1 return,"
echo "120 steps; evaluations = 51 x particles"
echo
printf '| point | evaluations | returns | steps | closed-loop steps | train s | us per step |\n'
printf '|---|---|---|---|---|---|---|\n'
scaling_file="${root}/bench/scaling.yaml"
# point, controller, budget, particles (for the reader), returns, horizon
points=(
  "pop10 cirl pop10 10 1 120"
  "pop20 cirl pop20 20 1 120"
  "pop40 cirl pop40 40 1 120"
  "pop80 cirl pop80 80 1 120"
  "episodes2 cirl episodes2 20 2 120"
  "episodes4 cirl episodes4 20 4 120"
  "episodes8 cirl episodes8 20 8 120"
  "horizon60 cirl_h60 - 20 1 60"
  "horizon240 cirl_h240 - 20 1 240"
)
for point in "${points[@]}"; do
  read -r name controller budget _ returns horizon <<<"${point}"
  args=("${scaling_file}" --controller "${controller}" --threads 1)
  [[ "${budget}" == - ]] || args+=(--budget "${budget}")
  read -r _ _ _ t < <(measure "scaling-${name}" "${args[@]}")
  evaluations=$(sed -n 's/.*"evaluations": \([0-9]*\).*/\1/p' "${work}/scaling-${name}/summary.json")
  total=$((evaluations * returns * horizon))
  printf '| %s | %d | %d | %d | %d | %s | %.2f |\n' "${name}" "${evaluations}" "${returns}" \
    "${horizon}" "${total}" "${t}" "$(echo "${t} * 1000000 / ${total}" | bc -l)"
done
