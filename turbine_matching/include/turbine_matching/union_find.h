// Disjoint sets over 0..n-1 (path halving; the smaller index becomes the root, so a set's root is
// its smallest member). The one union-find of the package: Euclidean clustering and the matcher's
// candidate groups.
#pragma once

#include <algorithm>
#include <numeric>
#include <vector>

namespace turbine_matching {

struct UnionFind {
  std::vector<int> parent;
  explicit UnionFind(std::size_t n) : parent(n) { std::iota(parent.begin(), parent.end(), 0); }
  int find(int x) {
    while (parent[x] != x) {
      parent[x] = parent[parent[x]];
      x = parent[x];
    }
    return x;
  }
  void unite(int a, int b) {
    a = find(a);
    b = find(b);
    if (a != b) parent[std::max(a, b)] = std::min(a, b);
  }
};

}  // namespace turbine_matching
