#include "gainsched/optimizer.hpp"

namespace gs {

Optimizer::~Optimizer() = default;

}  // namespace gs
