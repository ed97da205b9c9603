#include "gainsched/history.hpp"

#include <algorithm>
#include <cassert>

namespace gs {

History::History(std::size_t depth, std::size_t width)
    : depth_(depth), width_(width), slots_(depth * width, 0.0) {}

void History::fill(std::span<const double> value) {
  assert(value.size() == width_);
  for (std::size_t slot = 0; slot < depth_; ++slot) {
    std::copy(value.begin(), value.end(),
              slots_.begin() + static_cast<std::ptrdiff_t>(slot * width_));
  }
  newest_ = 0;
}

void History::push(std::span<const double> value) {
  assert(value.size() == width_);
  newest_ = (newest_ + depth_ - 1) % depth_;
  std::copy(value.begin(), value.end(),
            slots_.begin() + static_cast<std::ptrdiff_t>(newest_ * width_));
}

std::span<const double> History::age(std::size_t age) const {
  assert(age < depth_);
  const std::size_t slot = (newest_ + age) % depth_;
  return {slots_.data() + slot * width_, width_};
}

std::span<double> History::entry(std::size_t age) {
  assert(age < depth_);
  const std::size_t slot = (newest_ + age) % depth_;
  return {slots_.data() + slot * width_, width_};
}

}  // namespace gs
