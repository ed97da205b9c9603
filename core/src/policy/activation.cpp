#include "gainsched/activation.hpp"

#include <array>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "gainsched/error.hpp"

namespace gs {

namespace {

constexpr std::array<Activation, 4> kActivations{Activation::identity, Activation::relu,
                                                 Activation::tanh, Activation::sigmoid};

}  // namespace

const char* activation_name(Activation activation) {
  switch (activation) {
    case Activation::identity:
      return "identity";
    case Activation::relu:
      return "relu";
    case Activation::tanh:
      return "tanh";
    case Activation::sigmoid:
      return "sigmoid";
  }
  return "?";
}

Activation parse_activation(std::string_view name) {
  std::vector<std::string> names;
  for (Activation a : kActivations) {
    if (name == activation_name(a))
      return a;
    names.emplace_back(activation_name(a));
  }
  throw ConfigError(
      fmt::format("unknown activation '{}' (expected one of {})", name, fmt::join(names, ", ")));
}

}  // namespace gs
