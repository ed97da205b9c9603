# Shared by the scripts/bench-*.sh benchmarks: sourced, not run. Needs ${work} (a scratch
# folder) and ${repeats} (runs per figure).

# median of the numbers on stdin
median() { sort -g | awk '{v[NR] = $1} END {print v[int((NR + 1) / 2)]}'; }

# measure_median <runner> <columns> <name> <args...>: runs `<runner> ${work}/<name> <args...>`
# ${repeats} times, each printing <columns> numbers on one line, and prints the median of each
# column; the last run's output stays in ${work}/<name>.
measure_median() {
  local runner=$1 columns=$2 name=$3
  shift 3
  local runs="${work}/${name}.runs"
  : >"${runs}"
  for ((r = 0; r < repeats; ++r)); do
    "${runner}" "${work}/${name}" "$@" >>"${runs}"
  done
  local medians=()
  for ((c = 1; c <= columns; ++c)); do
    medians+=("$(awk -v c="${c}" '{print $c}' "${runs}" | median)")
  done
  echo "${medians[*]}"
}
