#include "pagmo_algorithm_settings.hpp"

#include <initializer_list>
#include <limits>
#include <stdexcept>
#include <string_view>
#include <utility>

#include <fmt/format.h>
#include <pagmo/algorithms/cmaes.hpp>
#include <pagmo/algorithms/de1220.hpp>
#include <pagmo/algorithms/pso_gen.hpp>
#include <pagmo/algorithms/sade.hpp>
#include <pagmo/algorithms/xnes.hpp>

#include "gainsched/bounded_settings.hpp"
#include "gainsched/limits.hpp"
#include "gainsched/optimizer.hpp"

namespace gs::optimizers {
namespace {

double non_negative(const ConfigNode& s, std::string_view key, double fallback) {
  return number_setting(s, key, fallback, 0.0, std::numeric_limits<double>::infinity(),
                        "a non-negative tolerance");
}

// cmaes takes [0, 1], xnes (0, 1]; -1 lets pagmo pick from the dimension and population.
double unit_or_automatic(const ConfigNode& s, std::string_view key, double fallback,
                         bool zero_allowed) {
  auto node = s.find(key);
  if (!node)
    return fallback;
  const double value = node->as_double();
  const bool in_range =
      zero_allowed ? (value >= 0.0 && value <= 1.0) : (value > 0.0 && value <= 1.0);
  if (!in_range && value != -1.0) {
    node->fail_expected(zero_allowed ? "a number in [0, 1], or -1 for automatic"
                                     : "a number in (0, 1], or -1 for automatic");
  }
  return value;
}
unsigned integer_in(const ConfigNode& s, std::string_view key, unsigned fallback, unsigned low,
                    unsigned high) {
  auto node = s.find(key);
  if (!node)
    return fallback;
  const std::size_t value = node->as_size();
  if (value < low || value > high) {
    node->fail_expected(high == std::numeric_limits<unsigned>::max()
                            ? fmt::format("an integer >= {}", low)
                            : fmt::format("an integer in {}..{}", low, high));
  }
  return static_cast<unsigned>(value);
}

}  // namespace

AlgorithmSettings::AlgorithmSettings(const ConfigNode& s) {
  auto algorithm = s.find("algorithm");
  if (!algorithm)
    s.fail("missing key 'algorithm' (one of cmaes, xnes, sade, pso_gen, de1220)");
  name_ = algorithm->as_choice({"cmaes", "xnes", "sade", "pso_gen", "de1220"});
  std::vector<std::string> allowed{"algorithm", "population", "gen"};
  const auto add = [&](std::initializer_list<const char*> keys) {
    allowed.insert(allowed.end(), keys.begin(), keys.end());
  };
  std::size_t minimum_population = 2;
  if (name_ == "cmaes") {
    add({"cc", "cs", "c1", "cmu", "sigma0", "ftol", "xtol"});
    minimum_population = 5;
  } else if (name_ == "xnes") {
    add({"eta_mu", "eta_sigma", "eta_b", "sigma0", "ftol", "xtol"});
    minimum_population = 4;
  } else if (name_ == "sade") {
    add({"variant", "variant_adptv", "ftol", "xtol"});
    minimum_population = 7;
  } else if (name_ == "de1220") {
    add({"allowed_variants", "variant_adptv", "ftol", "xtol"});
    minimum_population = 7;
  } else {
    add({"omega", "eta1", "eta2", "max_vel", "variant", "neighb_type", "neighb_param"});
  }
  s.allow_only(allowed);

  if (auto node = s.find("population")) {
    population_ = node->as_count(limits::optimizer_population, "limits::optimizer_population");
    if (population_ < minimum_population) {
      node->fail_expected(fmt::format("at least {} individuals for {}", minimum_population, name_));
    }
  } else if (population_ < minimum_population) {
    population_ = minimum_population;
  }
  if (auto node = s.find("gen")) {
    if (node->as_size() == 0)
      node->fail_expected("a positive number of generations");
    gen_ = node->as_count(limits::optimizer_iterations, "limits::optimizer_iterations");
  }

  ftol_ = non_negative(s, "ftol", ftol_);
  xtol_ = non_negative(s, "xtol", xtol_);
  if (name_ == "cmaes") {
    for (auto [key, value] : {std::pair{"cc", &cc_}, {"cs", &cs_}, {"c1", &c1_}, {"cmu", &cmu_}}) {
      *value = unit_or_automatic(s, key, *value, true);
    }
    sigma0_ = positive_setting(s, "sigma0", 0.5, std::numeric_limits<double>::infinity(),
                               "a positive step size (a fraction of the box width)");
  } else if (name_ == "xnes") {
    for (auto [key, value] : {std::pair{"eta_mu", &eta_mu_},
                              {"eta_sigma", &eta_sigma_},
                              {"eta_b", &eta_b_},
                              {"sigma0", &sigma0_}}) {
      *value = unit_or_automatic(s, key, *value, false);
    }
  } else if (name_ == "sade" || name_ == "de1220") {
    variant_adptv_ = integer_in(s, "variant_adptv", 1, 1, 2);
    if (name_ == "sade")
      variant_ = integer_in(s, "variant", 2, 1, 18);
    if (auto node = s.find("allowed_variants")) {
      if (!node->is_sequence() || node->size() == 0) {
        node->fail_expected("a non-empty list of variants in 1..18");
      }
      allowed_variants_.clear();
      for (std::size_t i = 0; i < node->size(); ++i) {
        const ConfigNode item = node->at(i);
        const std::size_t v = item.as_size();
        if (v < 1 || v > 18)
          item.fail_expected("a variant in 1..18");
        allowed_variants_.push_back(static_cast<unsigned>(v));
      }
    }
  } else {
    omega_ = number_setting(s, "omega", 0.7298, 0.0, 1.0, "a number in [0, 1]");
    eta1_ = number_setting(s, "eta1", 2.05, 0.0, 4.0, "a number in [0, 4]");
    eta2_ = number_setting(s, "eta2", 2.05, 0.0, 4.0, "a number in [0, 4]");
    max_vel_ = positive_setting(s, "max_vel", 0.5, 1.0, "a fraction in (0, 1]");
    variant_ = integer_in(s, "variant", 5, 1, 6);
    neighb_type_ = integer_in(s, "neighb_type", 2, 1, 4);
    neighb_param_ = integer_in(s, "neighb_param", 4, 1, std::numeric_limits<unsigned>::max());
    // pagmo's ring topology reads past the swarm (and crashes) when the radius reaches it.
    if (neighb_type_ == 2 && (neighb_param_ < 2 || neighb_param_ >= 2 * population_)) {
      (s.find("neighb_param") ? *s.find("neighb_param") : s)
          .fail(fmt::format("expected, for the ring topology (neighb_type 2), a neighbourhood "
                            "size in [2, {}) (twice the population), found {}",
                            2 * population_, neighb_param_));
    }
  }
  try {
    (void)make(0);
  } catch (const std::invalid_argument& e) {
    s.fail(fmt::format("pagmo refused the settings of {}: {}", name_, e.what()));
  }
}

pagmo::algorithm AlgorithmSettings::make(unsigned seed, unsigned generations) const {
  if (name_ == "cmaes") {
    return pagmo::algorithm(
        pagmo::cmaes(1u, cc_, cs_, c1_, cmu_, sigma0_, ftol_, xtol_, true, true, seed));
  }
  if (name_ == "xnes") {
    return pagmo::algorithm(
        pagmo::xnes(1u, eta_mu_, eta_sigma_, eta_b_, sigma0_, ftol_, xtol_, true, true, seed));
  }
  if (name_ == "sade") {
    return pagmo::algorithm(pagmo::sade(1u, variant_, variant_adptv_, ftol_, xtol_, true, seed));
  }
  if (name_ == "de1220") {
    return pagmo::algorithm(
        pagmo::de1220(1u, allowed_variants_, variant_adptv_, ftol_, xtol_, true, seed));
  }
  return pagmo::algorithm(pagmo::pso_gen(generations, omega_, eta1_, eta2_, max_vel_, variant_,
                                         neighb_type_, neighb_param_, false, seed));
}

nlohmann::json AlgorithmSettings::to_json() const {
  nlohmann::json json{{"algorithm", name_}, {"population", population_}};
  json["gen"] = gen_ ? nlohmann::json(*gen_) : nlohmann::json(nullptr);
  const auto put = [&](const char* key, double value) { json[key] = exact_json(value); };
  put("ftol", ftol_);
  put("xtol", xtol_);
  if (name_ == "cmaes") {
    put("cc", cc_);
    put("cs", cs_);
    put("c1", c1_);
    put("cmu", cmu_);
    put("sigma0", sigma0_);
  } else if (name_ == "xnes") {
    put("eta_mu", eta_mu_);
    put("eta_sigma", eta_sigma_);
    put("eta_b", eta_b_);
    put("sigma0", sigma0_);
  } else if (name_ == "sade") {
    json["variant"] = variant_;
    json["variant_adptv"] = variant_adptv_;
  } else if (name_ == "de1220") {
    json["allowed_variants"] = allowed_variants_;
    json["variant_adptv"] = variant_adptv_;
  } else {
    put("omega", omega_);
    put("eta1", eta1_);
    put("eta2", eta2_);
    put("max_vel", max_vel_);
    json["variant"] = variant_;
    json["neighb_type"] = neighb_type_;
    json["neighb_param"] = neighb_param_;
  }
  return json;
}

}  // namespace gs::optimizers
