// The cached direction grids of numpy_like.hpp.
#include <unordered_map>

#include "numpy_like.hpp"

namespace fpm {

const double* cached_grid(long n) {
  // Node-based: a grid once made never moves, so its pointer stays valid.
  thread_local std::unordered_map<long, std::vector<double>> grids;
  auto found = grids.find(n);
  if (found == grids.end()) {
    found = grids.emplace(n, std::vector<double>(static_cast<size_t>(n))).first;
    direction_grid(n, found->second.data());
  }
  return found->second.data();
}

}  // namespace fpm
