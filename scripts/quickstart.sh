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
experiment=examples/cstr_paper/static_pid.yaml
out=results/quickstart

simulate_args=(simulate "${experiment}" --noise off --out "${out}" --force)

echo "+ ${cli} ${simulate_args[*]}"
"${cli}" "${simulate_args[@]}"

for file in trajectory.csv summary.json; do
  if [[ ! -s "${out}/${file}" ]]; then
    echo "quickstart.sh: ${out}/${file} was not written" >&2
    exit 1
  fi
done

echo
echo "Results:"
echo "  ${root}/${out}/trajectory.csv   the closed-loop trajectory, one row per control step"
echo "  ${root}/${out}/summary.json     the run in brief, with its total cost"
