#pragma once
// Disjoint sets (union-find with path halving), to split gated pairs into
// independent clusters, each solved by its own small assignment (the
// tracker's points and its single-view bearings). Internal to
// engine/tracking.
#include <numeric>
#include <vector>

namespace skywatch {

struct DisjointSets {
  explicit DisjointSets(int n) : parent(n) { std::iota(parent.begin(), parent.end(), 0); }
  int Find(int i) {
    while (parent[i] != i) i = parent[i] = parent[parent[i]];
    return i;
  }
  void Union(int a, int b) { parent[Find(a)] = Find(b); }
  std::vector<int> parent;
};

}  // namespace skywatch
