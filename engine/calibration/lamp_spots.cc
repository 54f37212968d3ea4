#include "engine/calibration/lamp_spots.h"

#include <algorithm>
#include <stdexcept>

#include "engine/core/error.h"

namespace skywatch {

void SpotExtractionOptions::Check() const {
  extractor.Check();
  if (progress_every < 1)
    throw std::invalid_argument("SpotExtractionOptions.progress_every must be >= 1");
  if (grab_timeout.count() <= 0)
    throw std::invalid_argument("SpotExtractionOptions.grab_timeout must be > 0");
  if (max_timeouts < 1)
    throw std::invalid_argument("SpotExtractionOptions.max_timeouts must be >= 1");
}

namespace {

std::string Name(const LampSpotSource& s) { return s.camera + " (" + s.source->Describe() + ")"; }

}  // namespace

SpotExtractionResult ExtractLampSpots(std::vector<LampSpotSource>& sources,
                                      const SpotExtractionOptions& options) {
  options.Check();
  const std::size_t n = sources.size();
  std::vector<SpotExtractor> extractors(n, SpotExtractor(options.extractor));
  std::vector<int> timeouts(n, 0);
  SpotExtractionResult result;
  result.cameras.resize(n);
  std::int64_t expected = 0;
  for (std::size_t c = 0; c < n; ++c) {
    if (!sources[c].source) throw InputError(sources[c].camera + ": no frame source");
    result.cameras[c].camera = sources[c].camera;
    expected = std::max(expected, sources[c].expected_frames);
    try {
      sources[c].source->Open();
    } catch (const InputError&) {
      throw;
    } catch (const std::exception& e) {
      throw InputError(Name(sources[c]) + ": cannot be opened: " + e.what());
    }
  }
  std::size_t reported = 0;  // spots handed to the progress callback so far
  auto report = [&](double fraction) {
    if (!options.progress) return;
    SpotExtractionProgress p{
        result.cameras, fraction, {result.spots.begin() + reported, result.spots.end()}};
    reported = result.spots.size();
    options.progress(p);
  };
  std::int64_t sets = 0;
  for (;;) {
    if (options.cancel != nullptr && options.cancel->load()) {
      result.cancelled = true;
      break;
    }
    bool any = false;
    for (std::size_t c = 0; c < n; ++c) {
      CameraSpotProgress& cam = result.cameras[c];
      if (cam.ended) continue;
      any = true;
      GrabResult g = sources[c].source->Grab(options.grab_timeout);
      if (g.status == GrabStatus::kEnd) {
        cam.ended = true;
        continue;
      }
      if (g.status == GrabStatus::kTimeout) {
        cam.ended = ++timeouts[c] >= options.max_timeouts;
        continue;
      }
      timeouts[c] = 0;
      ++cam.frames;
      if (g.frame.image.empty()) continue;
      const auto spot = extractors[c].Process(g.frame.image);
      if (!spot) continue;
      Observation2d o;
      o.frame = g.frame.frame_id;
      o.t = NsToSeconds(g.frame.time);
      o.camera = cam.camera;
      o.x = spot->centre.x();
      o.y = spot->centre.y();
      o.w = spot->width_px;
      o.h = spot->height_px;
      o.score = spot->score;
      result.spots.push_back(o);
      ++cam.spots;
      cam.last_spot = o;
    }
    if (!any) break;
    if (++sets % options.progress_every == 0 && expected > 0)
      report(std::min(0.99, static_cast<double>(sets) / expected));
  }
  for (std::size_t c = 0; c < n; ++c) sources[c].source->Close();
  if (!result.cancelled) {
    for (std::size_t c = 0; c < n; ++c) {
      if (result.cameras[c].frames == 0)
        throw InputError(Name(sources[c]) + ": no frame could be decoded");
    }
  }
  report(result.cancelled
             ? (expected > 0 ? std::min(0.99, static_cast<double>(sets) / expected) : 0.0)
             : 1.0);
  std::stable_sort(
      result.spots.begin(), result.spots.end(),
      [](const Observation2d& a, const Observation2d& b) { return a.frame < b.frame; });
  return result;
}

}  // namespace skywatch
