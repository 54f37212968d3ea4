#pragma once
// Frame sets made once for a whole simulated array and handed out camera by
// camera (engine/pipeline/simulated_cameras.h): set k holds one part per
// camera; each camera takes its own part once; a set goes when every camera
// has taken its part, or when it falls `keep` frames behind the newest asked.
// Not thread-safe: the owner holds its lock.
#include <cstdint>
#include <map>
#include <optional>
#include <utility>
#include <vector>

namespace skywatch {

template <typename Part>
class FrameSetCache {
 public:
  FrameSetCache(int cameras, std::int64_t keep) : cameras_(cameras), keep_(keep) {}

  // Every camera's part of set k (rig order).
  void Add(std::int64_t k, std::vector<Part> parts) {
    Pending& p = pending_[k];
    p.parts.assign(static_cast<std::size_t>(cameras_), std::nullopt);
    for (std::size_t c = 0; c < parts.size() && c < p.parts.size(); ++c)
      p.parts[c] = std::move(parts[c]);
    p.remaining = cameras_;
  }
  // Camera c's part of set k, moved out; nothing when set k was never added,
  // was forgotten or c took it already.
  std::optional<Part> Take(std::int64_t k, int c) {
    pending_.erase(pending_.begin(), pending_.lower_bound(k - keep_));
    const auto it = pending_.find(k);
    if (it == pending_.end() || c < 0 || c >= cameras_) return std::nullopt;
    std::optional<Part>& part = it->second.parts[static_cast<std::size_t>(c)];
    if (!part) return std::nullopt;
    std::optional<Part> out = std::move(part);
    part.reset();
    if (--it->second.remaining == 0) pending_.erase(it);
    return out;
  }
  std::size_t size() const { return pending_.size(); }

 private:
  struct Pending {
    std::vector<std::optional<Part>> parts;  // reset once taken
    int remaining = 0;
  };
  int cameras_;
  std::int64_t keep_;
  std::map<std::int64_t, Pending> pending_;
};

}  // namespace skywatch
