#!/usr/bin/env bash
# The paper's three CSTR case studies with the reference's training protocol (the `paper` budget:
# every controller's training section as written) and 10 training seeds each, as in
# docs/results.md. About 25 minutes on a 2-core machine (measured: 1,545 s wall, 1,982 s CPU).
#
#   scripts/reproduce-paper.sh                 builds gainsched in build/ first
#   GAINSCHED_CLI=path/to/gainsched scripts/reproduce-paper.sh   uses that binary, no build
#
# Results go to results/paper/<case study>/ (summary.md, summary.json, plots/, ...); an existing
# folder is replaced.
set -euo pipefail

root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cd "${root}"

cli=${GAINSCHED_CLI:-}
if [[ -z "${cli}" ]]; then
  "${root}/scripts/install-deps.sh"
  build_dir=${BUILD_DIR:-${root}/build}
  cmake -S "${root}" -B "${build_dir}" -G Ninja -DCMAKE_BUILD_TYPE=Release
  cmake --build "${build_dir}" --parallel "$(nproc 2>/dev/null || echo 2)"
  cli="${build_dir}/bin/gainsched"
fi
out=${RESULTS_DIR:-${root}/results/paper}

for study in setpoint_tracking high_operating_point disturbance_rejection; do
  echo "+ ${cli} run examples/cstr_paper/${study}.yaml --seeds 10 --out ${out}/${study} --force"
  /usr/bin/time -f "${study}: %e s wall, %U s user, %M kB peak" \
    "${cli}" run "examples/cstr_paper/${study}.yaml" --seeds 10 --out "${out}/${study}" --force
  echo
done
echo "Results in ${out}/<case study>/summary.md"
