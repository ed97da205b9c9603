#!/usr/bin/env bash
# install_and_build_custom_plant.sh <gainsched build dir> <gainsched source dir> <scratch dir>
#
# 1. cmake --install the build into <scratch>/prefix;
# 2. copies examples/custom_plant to <scratch>/custom_plant and builds it there (in build/, as its
#    README says) against the installed package, with -DCMAKE_PREFIX_PATH=<scratch>/prefix and
#    no build type, as docs/plugins.md shows: the plugin must still compile with the SDK's
#    optimisation flags (gainsched_add_plugin's default). The engine's headers
#    (include/gainsched/engine/) are installed but moved aside first: a plugin and its conformance
#    test build on the SDK alone;
# 3. with the installed CLI: `gainsched plugins` lists heated_tank when GAINSCHED_PLUGIN_PATH names
#    the plugin's folder, and `gainsched simulate experiment.yaml` runs and prints a finite total
#    cost when the plugin is found (a) through GAINSCHED_PLUGIN_PATH, (b) through the
#    experiment's plugin_paths, and (c) by the absolute path of the .so;
# 4. configures tests/install/conformance_consumer (find_package(gainsched COMPONENTS conformance)
#    and one gainsched_add_plant_conformance_test() over that .so) against the prefix, builds it
#    and runs its ctest: the installed conformance kit passes the custom plant;
# 5. neither the plugin nor the conformance test was compiled with the project's warning flags
#    (-Wall, -Wextra, -Wpedantic...): a consumer gets only the flags it asks for, and the installed
#    gainsched::warnings still offers them to one that links it.
set -euo pipefail
shopt -s inherit_errexit

if (($# != 3)); then
  echo "usage: $0 <gainsched build dir> <gainsched source dir> <scratch dir>" >&2
  exit 2
fi
build_dir=$(cd "$1" && pwd)
source_dir=$(cd "$2" && pwd)
work=$3
cmake=${GAINSCHED_CMAKE:-cmake}

fail() {
  echo "FAIL: $*" >&2
  exit 1
}
step() { echo "--- $*"; }

rm -rf "${work}"
mkdir -p "${work}"
work=$(cd "${work}" && pwd)
prefix="${work}/prefix"
plant_dir="${work}/custom_plant"
plant_build="${plant_dir}/build"

step "installing ${build_dir} into ${prefix}"
"${cmake}" --install "${build_dir}" --prefix "${prefix}" >"${work}/install.log" 2>&1 ||
  { cat "${work}/install.log" >&2; fail "cmake --install failed"; }
cli="${prefix}/bin/gainsched"
[[ -x "${cli}" ]] || fail "the install has no ${cli}"
[[ -f "${prefix}/lib/cmake/gainsched/gainschedConfig.cmake" ||
  -n "$(find "${prefix}" -name gainschedConfig.cmake -print -quit)" ]] ||
  fail "the install has no gainschedConfig.cmake"

engine_headers="${prefix}/include/gainsched/engine"
[[ -f "${engine_headers}/experiment/experiment.hpp" ]] ||
  fail "the install has no engine API (${engine_headers}/experiment/experiment.hpp)"
mv "${engine_headers}" "${work}/engine-headers-aside"

step "building examples/custom_plant against the installed package, without the engine's headers"
mkdir -p "${plant_dir}"
for file in CMakeLists.txt heated_tank.cpp experiment.yaml README.md; do
  cp "${source_dir}/examples/custom_plant/${file}" "${plant_dir}/"
done
# No CMAKE_BUILD_TYPE: what a user who follows the docs gets.
configure_args=(-S "${plant_dir}" -B "${plant_build}" -G Ninja "-DCMAKE_PREFIX_PATH=${prefix}"
  -DCMAKE_EXPORT_COMPILE_COMMANDS=ON)
if [[ -n "${GAINSCHED_CXX:-}" ]]; then
  configure_args+=("-DCMAKE_CXX_COMPILER=${GAINSCHED_CXX}")
fi
"${cmake}" "${configure_args[@]}" >"${work}/configure.log" 2>&1 ||
  { cat "${work}/configure.log" >&2; fail "configuring examples/custom_plant failed"; }
"${cmake}" --build "${plant_build}" >"${work}/build.log" 2>&1 ||
  { cat "${work}/build.log" >&2; fail "building examples/custom_plant failed"; }
plugin="${plant_build}/gainsched-plant-heated_tank.so"
# The compile line of heated_tank.cpp carries an optimisation level (-O2 or -O3, from the SDK's
# build type) although the project set no build type.
compile_line=$(cd "${plant_build}" && ninja -t commands | grep -F 'heated_tank.cpp' | head -n 1)
grep -qE -- ' -O[23]( |$)' <<<"${compile_line}" ||
  fail "heated_tank.cpp, built with no build type, is not optimised: ${compile_line}"
[[ -f "${plugin}" ]] || fail "the build did not produce ${plugin}"

# Never pick up plugins from the environment of whoever runs the test.
unset GAINSCHED_PLUGIN_PATH

step "gainsched plugins (GAINSCHED_PLUGIN_PATH=${plant_build})"
listing=$(GAINSCHED_PLUGIN_PATH="${plant_build}" "${cli}" plugins 2>&1) ||
  { echo "${listing}" >&2; fail "gainsched plugins failed"; }
echo "${listing}"
grep -q 'heated_tank' <<<"${listing}" || fail "gainsched plugins does not list heated_tank"

number='[-+]?([0-9]+\.?[0-9]*|\.[0-9]+)([eE][-+]?[0-9]+)?'

# simulate <label> <experiment> [VAR=value...]: runs the installed CLI, checks its outputs and
# prints the total cost it reported.
simulate() {
  local label=$1 experiment=$2
  shift 2
  local out="${work}/out-${label}" output line cost
  step "gainsched simulate ${experiment} (${label})" >&2
  output=$(env "$@" "${cli}" simulate "${experiment}" --out "${out}" --noise off 2>&1) ||
    { echo "${output}" >&2; fail "gainsched simulate (${label}) failed"; }
  echo "${output}" >&2
  for file in trajectory.csv summary.json; do
    [[ -s "${out}/${file}" ]] || fail "simulate (${label}) did not write ${out}/${file}"
  done
  # The number right after "cost" on the first line that mentions the total cost (else any cost).
  line=$(grep -iE 'total.?cost' <<<"${output}" | head -n 1 || true)
  [[ -n "${line}" ]] || line=$(grep -i 'cost' <<<"${output}" | head -n 1 || true)
  cost=$(sed -nE "s/.*[Cc][Oo][Ss][Tt][^-+.0-9a-zA-Z]*(${number}).*/\1/p" <<<"${line}")
  [[ -n "${cost}" ]] || fail "simulate (${label}) printed no finite total cost"
  [[ "${cost}" =~ ^${number}$ ]] || fail "simulate (${label}): cost '${cost}' is not a number"
  echo "${cost}"
}

experiment="${plant_dir}/experiment.yaml"
# (a) by name, found through GAINSCHED_PLUGIN_PATH.
cost_env=$(simulate env "${experiment}" "GAINSCHED_PLUGIN_PATH=${plant_build}")
# (b) by name, found through `plugin_paths: [build]` of the experiment file.
cost_paths=$(simulate plugin_paths "${experiment}")
# (c) by path: a copy of the experiment, elsewhere, without plugin_paths.
mkdir -p "${work}/by_path"
by_path="${work}/by_path/experiment.yaml"
sed -E -e "s|^([[:space:]]*plugin:[[:space:]]*)heated_tank[[:space:]]*(#.*)?$|\1${plugin}|" \
  -e '/^plugin_paths:/d' "${experiment}" >"${by_path}"
grep -qF "plugin: ${plugin}" "${by_path}" || fail "could not rewrite plant.plugin in ${by_path}"
cost_path=$(simulate by_path "${by_path}")

echo "total cost: ${cost_env} (GAINSCHED_PLUGIN_PATH), ${cost_paths} (plugin_paths)," \
  "${cost_path} (by path)"
[[ "${cost_env}" == "${cost_paths}" && "${cost_env}" == "${cost_path}" ]] ||
  fail "the same experiment gave different costs depending on how the plugin was found"
step "the installed conformance kit over ${plugin}"
consumer_build="${work}/conformance_consumer"
consumer_args=(-S "${source_dir}/tests/install/conformance_consumer" -B "${consumer_build}" -G Ninja
  -DCMAKE_BUILD_TYPE=Release "-DCMAKE_PREFIX_PATH=${prefix}" "-DPLANT_PLUGIN=${plugin}"
  -DCMAKE_EXPORT_COMPILE_COMMANDS=ON)
if [[ -n "${GAINSCHED_CXX:-}" ]]; then
  consumer_args+=("-DCMAKE_CXX_COMPILER=${GAINSCHED_CXX}")
fi
# A sanitized libgainsched needs a sanitized executable (the runtime must come first).
if [[ -n "${GAINSCHED_CXX_FLAGS:-}" ]]; then
  consumer_args+=("-DCMAKE_CXX_FLAGS=${GAINSCHED_CXX_FLAGS}")
fi
if [[ -n "${GAINSCHED_EXE_LINKER_FLAGS:-}" ]]; then
  consumer_args+=("-DCMAKE_EXE_LINKER_FLAGS=${GAINSCHED_EXE_LINKER_FLAGS}")
fi
if [[ -n "${GAINSCHED_CXX_LAUNCHER:-}" ]]; then
  consumer_args+=("-DCMAKE_CXX_COMPILER_LAUNCHER=${GAINSCHED_CXX_LAUNCHER}")
fi
"${cmake}" "${consumer_args[@]}" >"${work}/consumer-configure.log" 2>&1 ||
  { cat "${work}/consumer-configure.log" >&2; fail "configuring the conformance consumer failed"; }
"${cmake}" --build "${consumer_build}" >"${work}/consumer-build.log" 2>&1 ||
  { cat "${work}/consumer-build.log" >&2; fail "building the conformance consumer failed"; }
ctest=${GAINSCHED_CTEST:-$(dirname "${cmake}")/ctest}
[[ -x "${ctest}" ]] || ctest=ctest
kit_output=$("${ctest}" --test-dir "${consumer_build}" --output-on-failure --no-tests=error 2>&1) ||
  { echo "${kit_output}" >&2; fail "the conformance kit failed on ${plugin}"; }
echo "${kit_output}" | tail -n 3
# Every check ran: the suite has 11, and heated_tank has both Jacobians, so none is skipped.
grep -qE '^100% tests passed, 0 tests failed out of 11$' <<<"${kit_output}" ||
  fail "expected the 11 conformance checks to pass"
! grep -q 'Skipped' <<<"${kit_output}" || fail "a conformance check was skipped"

# no_project_warnings <compile_commands.json> <text>: the compile lines naming <text> carry none
# of the flags of cmake/GainschedWarnings.cmake (the consumer asked for none).
no_project_warnings() {
  local commands=$1 source=$2 line
  line=$(grep '"command"' "${commands}" | grep -F -- "${source}" || true)
  [[ -n "${line}" ]] || fail "${commands} has no compile line for ${source}"
  for flag in -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor -Werror; do
    if grep -qE -- "${flag}( |\"|$)" <<<"${line}"; then
      fail "${source} was compiled with ${flag}, which the consumer did not ask for: ${line}"
    fi
  done
  echo "${source}: no project warning flag on its compile line"
}
step "a consumer gets only the compile flags it asks for"
no_project_warnings "${plant_build}/compile_commands.json" heated_tank.cpp
no_project_warnings "${consumer_build}/compile_commands.json" .cpp
targets_file=$(find "${prefix}" -name gainschedTargets.cmake -print -quit)
grep -q 'add_library(gainsched::warnings INTERFACE IMPORTED)' "${targets_file}" ||
  fail "the install no longer offers gainsched::warnings to a consumer that asks for it"
grep -A3 'set_target_properties(gainsched::warnings' "${targets_file}" | grep -q -- '-Wall' ||
  fail "the installed gainsched::warnings carries no -Wall"

echo "PASS"
