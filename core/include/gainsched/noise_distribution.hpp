#pragma once
// The distributions of the loop's noise (`loop.noise`) and of the sensors' (`measurements:`).

namespace gs {

enum class NoiseDistribution { none, uniform, gaussian };

}  // namespace gs
