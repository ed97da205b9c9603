#pragma once
// A fixed-capacity ring of equally sized vectors: the last `depth` measurements or setpoints.
// Storage is allocated once; push() and age() never allocate.

#include <cstddef>
#include <span>
#include <vector>

namespace gs {

class History {
 public:
  History() = default;
  History(std::size_t depth, std::size_t width);

  /// Sets every slot to `value` (the state after a reset fills the whole history).
  void fill(std::span<const double> value);
  /// Makes `value` the newest entry, dropping the oldest.
  void push(std::span<const double> value);
  /// The entry pushed `age` pushes ago (0 = newest). age < depth().
  std::span<const double> age(std::size_t age) const;
  /// Writable view of the entry `age` pushes ago.
  std::span<double> entry(std::size_t age);

  std::size_t depth() const { return depth_; }
  std::size_t width() const { return width_; }

 private:
  std::size_t depth_ = 0;
  std::size_t width_ = 0;
  std::size_t newest_ = 0;
  std::vector<double> slots_;
};

}  // namespace gs
