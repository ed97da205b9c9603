#!/usr/bin/env bash
# From a fresh clone to a first closed-loop simulation: installs the dependencies, builds
# gainsched (Release, in build/), then simulates the static PID of the CSTR paper example.
# Re-running it replaces the previous results.
set -euo pipefail

root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cd "${root}"

"${root}/scripts/install-deps.sh"

build_dir=${BUILD_DIR:-${root}/build}
jobs=$(nproc 2>/dev/null || echo 2)
cmake -S "${root}" -B "${build_dir}" -G Ninja -DCMAKE_BUILD_TYPE=Release
cmake --build "${build_dir}" --parallel "${jobs}"

cli="${build_dir}/bin/gainsched"

# 1. The reference's static PID on its test scenario: the framework reproduces the authors' code.
echo "+ ${cli} simulate examples/cstr_paper/static_pid.yaml --noise off --out results/quickstart/simulate --force"
"${cli}" simulate examples/cstr_paper/static_pid.yaml --noise off --out results/quickstart/simulate --force

# 2. The paper's comparison (CIRL, static PID tuned by differential evolution, pure RL) with the
#    quick training budget: every controller trained for 10 seeds, tested on the normal test.
echo
echo "+ ${cli} run examples/cstr_paper/setpoint_tracking.yaml --budget quick --out results/quickstart/comparison --force"
"${cli}" run examples/cstr_paper/setpoint_tracking.yaml --budget quick \
  --out results/quickstart/comparison --force

for file in simulate/trajectory.csv simulate/summary.json comparison/summary.md comparison/summary.json; do
  if [[ ! -s "results/quickstart/${file}" ]]; then
    echo "quickstart.sh: results/quickstart/${file} was not written" >&2
    exit 1
  fi
done

echo
echo "Results:"
echo "  ${root}/results/quickstart/simulate/     the static PID's trajectory.csv and summary.json"
echo "  ${root}/results/quickstart/comparison/   summary.md (the table above), summary.json,"
echo "                                           plots/*.png|svg, trajectories/, policies/"
