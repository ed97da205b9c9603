#include "gainsched/optimizer.hpp"

#include <bit>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <utility>

#include <fmt/format.h>

#include "gainsched/error.hpp"
#include "gainsched/random.hpp"

namespace gs {

Optimizer::~Optimizer() = default;

void check_search_box(const SearchBox& box, std::string_view optimizer) {
  if (box.lower.size() != box.upper.size() || box.lower.empty()) {
    throw Error(
        fmt::format("{}: the box needs as many lower as upper bounds, at least one", optimizer));
  }
  for (std::size_t i = 0; i < box.lower.size(); ++i) {
    if (!(box.lower[i] <= box.upper[i]) || !std::isfinite(box.lower[i]) ||
        !std::isfinite(box.upper[i])) {
      throw Error(fmt::format("{}: bound {} is [{}, {}], expected finite lower <= upper", optimizer,
                              i, box.lower[i], box.upper[i]));
    }
  }
}

std::vector<double> SearchBox::centre() const {
  std::vector<double> middle(dimension(), 0.0);
  for (std::size_t i = 0; i < middle.size(); ++i)
    middle[i] = 0.5 * (lower[i] + upper[i]);
  return middle;
}

void SearchRun::begin(const SearchBox& search_box, std::uint64_t seed, std::size_t budget) {
  box = search_box;
  random.reseed(seed);
  progress = {
      .budget = budget, .evaluations = 0, .best_cost = std::numeric_limits<double>::infinity()};
  best = search_box.centre();
}

void put_starting_points(const SearchBox& box, std::vector<Candidate>& batch) {
  for (std::size_t k = 0; k < box.starting_points.size() && k < batch.size(); ++k)
    batch[k] = box.starting_points[k];
}

void check_ask(std::string_view optimizer, bool started, std::size_t asked) {
  if (!started)
    throw Error(fmt::format("{}: ask() before start()", optimizer));
  if (asked != 0)
    throw Error(fmt::format("{}: ask() twice without tell() in between", optimizer));
}

void check_tell(std::string_view optimizer, std::size_t candidates, std::size_t costs,
                std::size_t asked) {
  if (candidates != costs || costs != asked) {
    throw Error(fmt::format("{}: told {} costs for {} candidates, the last ask() returned {}",
                            optimizer, costs, candidates, asked));
  }
}

nlohmann::json Optimizer::save_state() const {
  throw Error("this optimizer cannot save its state (it does not implement save_state)");
}

void Optimizer::load_state(const nlohmann::json&) {
  throw Error("this optimizer cannot load a saved state (it does not implement load_state)");
}

nlohmann::json exact_json(double value) {
  if (std::isfinite(value))
    return value;
  if (std::isinf(value))
    return value > 0 ? "inf" : "-inf";
  return fmt::format("nan({:#018x})", std::bit_cast<std::uint64_t>(value));
}

nlohmann::json exact_json(std::span<const double> values) {
  nlohmann::json list = nlohmann::json::array();
  for (double v : values)
    list.push_back(exact_json(v));
  return list;
}

nlohmann::json exact_json(const std::vector<Candidate>& candidates) {
  nlohmann::json list = nlohmann::json::array();
  for (const auto& c : candidates)
    list.push_back(exact_json(std::span<const double>(c)));
  return list;
}

double exact_double(const nlohmann::json& value, const char* what) {
  if (value.is_number())
    return value.get<double>();
  if (value.is_string()) {
    const auto& text = value.get_ref<const std::string&>();
    if (text == "inf")
      return std::numeric_limits<double>::infinity();
    if (text == "-inf")
      return -std::numeric_limits<double>::infinity();
    if (text.size() == 23 && text.starts_with("nan(0x") && text.back() == ')') {
      char* end = nullptr;
      const std::string digits = text.substr(6, 16);
      const std::uint64_t bits = std::strtoull(digits.c_str(), &end, 16);
      const double nan = std::bit_cast<double>(bits);
      if (end == digits.c_str() + digits.size() && std::isnan(nan))
        return nan;
    }
  }
  throw Error(fmt::format("{}: expected a number, \"inf\", \"-inf\" or \"nan(0x...)\", found {}",
                          what, value.dump()));
}

std::vector<double> exact_doubles(const nlohmann::json& values, const char* what) {
  if (!values.is_array()) {
    throw Error(fmt::format("{}: expected a list of numbers, found {}", what, values.type_name()));
  }
  std::vector<double> result;
  result.reserve(values.size());
  for (const auto& v : values)
    result.push_back(exact_double(v, what));
  return result;
}

std::vector<Candidate> exact_candidates(const nlohmann::json& values, const char* what) {
  if (!values.is_array()) {
    throw Error(fmt::format("{}: expected a list of lists, found {}", what, values.type_name()));
  }
  std::vector<Candidate> result;
  result.reserve(values.size());
  for (const auto& v : values)
    result.push_back(exact_doubles(v, what));
  return result;
}

nlohmann::json random_state_json(const Random& random) {
  const RandomState state = random.state();
  return {{"words", state.words},
          {"spare_normal", exact_json(state.spare_normal)},
          {"has_spare", state.has_spare}};
}

void load_random_state(Random& random, const nlohmann::json& state) {
  try {
    RandomState restored;
    restored.words = state.at("words").get<std::array<std::uint64_t, 4>>();
    restored.spare_normal = exact_double(state.at("spare_normal"), "random engine spare_normal");
    restored.has_spare = state.at("has_spare").get<bool>();
    random.set_state(restored);
  } catch (const nlohmann::json::exception& e) {
    throw Error(fmt::format("not a random engine state: {}", e.what()));
  }
}

nlohmann::json saved_state_header(std::string_view optimizer, int version, nlohmann::json settings,
                                  const SearchBox& box) {
  return {{"optimizer", optimizer},
          {"version", version},
          {"settings", std::move(settings)},
          {"lower", exact_json(std::span<const double>(box.lower))},
          {"upper", exact_json(std::span<const double>(box.upper))}};
}

void check_saved_state_header(const nlohmann::json& state, std::string_view optimizer, int version,
                              const nlohmann::json& settings) {
  if (state.at("optimizer") != optimizer || state.at("version") != version) {
    throw Error(fmt::format("{0}: not a {0} state of version {1} (optimizer {2}, version {3})",
                            optimizer, version, state.at("optimizer").dump(),
                            state.at("version").dump()));
  }
  if (state.at("settings") != settings) {
    throw Error(fmt::format("{}: the state was saved with settings {}, this optimizer has {}",
                            optimizer, state.at("settings").dump(), settings.dump()));
  }
}

SearchBox saved_search_box(const nlohmann::json& state, std::string_view optimizer) {
  const std::string lower = fmt::format("{} lower", optimizer);
  const std::string upper = fmt::format("{} upper", optimizer);
  SearchBox box{exact_doubles(state.at("lower"), lower.c_str()),
                exact_doubles(state.at("upper"), upper.c_str())};
  check_search_box(box, fmt::format("{}: the saved state", optimizer));
  return box;
}

nlohmann::json saved_progress_json(const SavedProgress& progress) {
  return {{"budget", progress.budget},
          {"evaluations", progress.evaluations},
          {"best_cost", exact_json(progress.best_cost)}};
}

SavedProgress saved_progress(const nlohmann::json& state, std::string_view optimizer) {
  const std::string best_cost = fmt::format("{} best_cost", optimizer);
  return {state.at("budget").get<std::size_t>(), state.at("evaluations").get<std::size_t>(),
          exact_double(state.at("best_cost"), best_cost.c_str())};
}

Random saved_random(const nlohmann::json& state) {
  Random random(0);
  load_random_state(random, state.at("random"));
  return random;
}

void throw_invalid_saved_state(std::string_view optimizer, const char* reason) {
  throw Error(fmt::format("{}: not a valid saved state: {}", optimizer, reason));
}

}  // namespace gs
