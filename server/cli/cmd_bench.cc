// skywatch bench: the whole surveillance pipeline (detection per camera,
// association + localisation, tracking, a sink) on frames rendered by the
// simulator ahead of time (each camera with its modality, the committed
// classifier and the model's detector for it, as `serve` runs), in two runs:
//   throughput - unpaced, every frame processed (offline policies): frame
//                sets per second and the per-stage table;
//   realtime   - paced at --rate with the live policies (drop oldest):
//                whether it keeps up, drops, frame -> track event latency.
// Prints one JSON object (docs/pipeline.md, "Measured").
#include <stdlib.h>
#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <set>
#include <string>

#include "engine/core/clock.h"
#include "engine/core/error.h"
#include "engine/io/json_text.h"
#include "engine/pipeline/camera_detect_stage.h"
#include "engine/pipeline/simulated_cameras.h"
#include "engine/pipeline/surveillance_pipeline.h"
#include "engine/sim/presets.h"
#include "server/cli/commands.h"

namespace skywatch::cli {
namespace {

using nlohmann::json;

struct BenchOptions {
  int cameras = 4, frames = 300;
  std::string size = "1024";  // N (N x N) or WxH
  int width = 1024, height = 1024;
  int rendered = 48;  // frame sets rendered ahead and replayed back and forth
  double rate_hz = 30;
  std::uint64_t seed = 1;
  // --modality values over the rig's (the simulator's: mono-visible).
  std::vector<std::string> modalities;
  // CPU priority of every bench thread (nice 0..19): below a live `serve`
  // on the same machine, which then keeps its rates (issue 24).
  int nice = 10;
};

// Lowers the calling thread's CPU priority to `nice` before the bench makes
// any thread: on Linux the nice value is a thread's and new threads inherit
// it (setpriority(2), "BUGS"), so every worker, capture and OpenCV/TBB
// thread runs at it. Never raises it: a bench started at a lower priority
// keeps that. Returns the nice value the bench runs at.
int LowerPriority(int nice) {
  errno = 0;
  const int current = getpriority(PRIO_PROCESS, 0);
  if (errno == 0 && current >= nice) return current;
  if (setpriority(PRIO_PROCESS, 0, nice) != 0)
    throw InputError("--nice " + std::to_string(nice) + ": cannot set the priority");
  return nice;
}

// The lowest and highest nice value among this process's threads now (each
// thread id in /proc/self/task, its nice from getpriority: a thread's own
// on Linux) and how many there are: what a run's threads actually had.
struct NiceRange {
  int lo = 40, hi = -40, threads = 0;
};

NiceRange ThreadNiceRange() {
  NiceRange r;
  std::error_code ec;
  for (const auto& task : std::filesystem::directory_iterator("/proc/self/task", ec)) {
    errno = 0;
    const int nice =
        getpriority(PRIO_PROCESS, static_cast<id_t>(std::stoul(task.path().filename())));
    if (errno != 0) continue;  // the thread ended meanwhile
    r.lo = std::min(r.lo, nice);
    r.hi = std::max(r.hi, nice);
    ++r.threads;
  }
  return r;
}

// The swarm preset with `cameras` cameras (the preset's four, repeated 40 m
// further east for more) of width x height pixels (focal lengths scaled with
// the height, so the fisheye's circle fits the shorter side as on a 5 MP
// 2448x2048 sensor; principal point scaled with each side).
sim::Scenario BenchScenario(const BenchOptions& o) {
  json preset = json::parse(sim::PresetJson("swarm"));
  const json base = preset["rig"]["cameras"];
  json cameras = json::array();
  const double sx = o.width / base[0]["width"].get<double>();
  const double sy = o.height / base[0]["height"].get<double>();
  for (int i = 0; i < o.cameras; ++i) {
    json cam = base[i % base.size()];
    cam["id"] = "cam" + std::to_string(i + 1);
    cam["width"] = o.width;
    cam["height"] = o.height;
    for (const char* key : {"fx", "fy", "cy"})
      cam["intrinsics"][key] = cam["intrinsics"][key].get<double>() * sy;
    cam["intrinsics"]["cx"] = cam["intrinsics"]["cx"].get<double>() * sx;
    cam["mount"]["position"][0] =
        cam["mount"]["position"][0].get<double>() + 40.0 * static_cast<double>(i / base.size());
    cameras.push_back(cam);
  }
  preset["rig"]["cameras"] = cameras;
  return sim::ScenarioFromJson(DumpJson(preset), "bench scenario");
}

// CPU seconds of the whole process so far (every thread): the load-independent
// cost, next to wall-clock rates that depend on what else the machine runs.
double ProcessCpuSeconds() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_utime.tv_sec + u.ru_stime.tv_sec) +
         1e-6 * static_cast<double>(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

// Resident set of the process now, bytes (Linux /proc/self/statm; 0
// elsewhere).
double ResidentBytes() {
  std::ifstream statm("/proc/self/statm");
  double pages_total = 0, pages_resident = 0;
  if (!(statm >> pages_total >> pages_resident)) return 0;
  return pages_resident * static_cast<double>(sysconf(_SC_PAGESIZE));
}

// Peak resident set of the process so far, bytes.
double PeakResidentBytes() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return 1024.0 * static_cast<double>(u.ru_maxrss);
}

// "1024" -> 1024 x 1024, "2448x2048" -> 2448 x 2048; InputError otherwise.
void ParseSize(BenchOptions* o) {
  const std::string& s = o->size;
  const auto x = s.find('x');
  std::size_t used_w = 0, used_h = 0;
  try {
    o->width = std::stoi(s.substr(0, x), &used_w);
    o->height = x == std::string::npos ? o->width : std::stoi(s.substr(x + 1), &used_h);
  } catch (const std::exception&) {
    throw InputError("--size: expected N or WxH, got '" + s + "'");
  }
  if (used_w != (x == std::string::npos ? s.size() : x) ||
      (x != std::string::npos && used_h != s.size() - x - 1))
    throw InputError("--size: expected N or WxH, got '" + s + "'");
}

// Mean, p99, max and the slowest samples (each: the set's number in the
// run, 0-based, and when it ended, seconds after `t0`): whether the tail is
// the start or the steady state.
json Ms(const TimingSummary& t, TimeNs t0) {
  json slowest = json::array();
  for (const TimedSample& sample : t.slowest)
    slowest.push_back({{"set", sample.index},
                       {"at_s", static_cast<double>(sample.end - t0) * 1e-9},
                       {"ms", sample.ms}});
  return {{"mean_ms", t.mean_ms}, {"p99_ms", t.p99_ms}, {"max_ms", t.max_ms}, {"slowest", slowest}};
}

json RunJson(const PipelineStats& s, double wall_s, TimeNs t0, std::int64_t tracks) {
  json stages = json::array();
  for (const StageStats& st : s.stages) {
    json row = {{"stage", st.name},
                {"items", st.timing.count},
                {"mean_ms", st.timing.mean_ms},
                {"p99_ms", st.timing.p99_ms},
                {"cpu_mean_ms", st.timing.cpu_mean_ms}};
    if (st.queue_capacity > 0) row["drops"] = st.drops;
    stages.push_back(row);
  }
  std::int64_t frame_drops = 0;
  for (const CameraHealthStats& c : s.cameras) frame_drops += c.drops + c.late;
  return {{"frame_sets", s.frame_sets},
          {"frame_sets_per_s", wall_s > 0 ? s.frame_sets / wall_s : 0.0},
          {"complete_sets", s.complete_sets},
          {"partial_sets", s.partial_sets},
          {"dropped_sets", s.dropped_sets},
          {"dropped_frames", frame_drops},
          {"latency_ms", Ms(s.latency, t0)},
          {"track_rows", tracks},
          {"stages", stages}};
}

json Run(const Rig& rig, const RenderedCameras& frames, const BenchOptions& o, bool realtime,
         const std::shared_ptr<const ClassifierModel>& classifier,
         const ModalityChoices& modalities) {
  SurveillanceOptions options;
  // The per-camera detect stage as `track --video` and `serve` run it: the
  // committed classifier, each camera's modality the model's detector for it.
  options.classifier = classifier;
  options.modalities = modalities;
  options.pipeline =
      realtime ? PipelineOptions::Live(SyncMode::kFrameId) : PipelineOptions::Offline();
  options.background_start = realtime;
  std::int64_t tracks = 0;
  // Resident memory while the pipeline runs (sampled every 8 sets in the
  // sink), against the process before it was built: the cameras' detection
  // state, the frames in flight and the queues, not the rendered input.
  const double rss_before = ResidentBytes();
  double rss_max = rss_before;
  std::int64_t sets = 0;
  NiceRange nice;  // of every thread, while the first set is delivered
  SurveillancePipeline pipeline(rig, frames.Sources(o.frames, realtime ? o.rate_hz : 0), options,
                                [&](SurveillanceResult& r) {
                                  tracks += static_cast<std::int64_t>(r.update.tracks.size());
                                  if (sets == 0) nice = ThreadNiceRange();
                                  if (sets++ % 8 == 0) rss_max = std::max(rss_max, ResidentBytes());
                                });
  const TimeNs t0 = SteadyNowNs();
  const double cpu0 = ProcessCpuSeconds();
  pipeline.Start();
  pipeline.Wait();
  const double wall_s = static_cast<double>(SteadyNowNs() - t0) * 1e-9;
  const double cpu_s = ProcessCpuSeconds() - cpu0;
  if (const std::string error = pipeline.FirstStageError(); !error.empty())
    throw std::runtime_error("bench: " + error);
  json out = RunJson(pipeline.Stats(), wall_s, t0, tracks);
  out["wall_s"] = wall_s;
  out["cpu_s"] = cpu_s;
  out["cpu_ms_per_set"] = 1e3 * cpu_s / std::max<std::int64_t>(1, pipeline.Stats().frame_sets);
  if (realtime) out["rate_hz"] = o.rate_hz;
  out["threads"] = {{"count", nice.threads}, {"nice_min", nice.lo}, {"nice_max", nice.hi}};
  rss_max = std::max(rss_max, ResidentBytes());
  const double mb = 1.0 / (1024.0 * 1024.0);
  out["memory"] = {{"resident_before_mb", rss_before * mb},
                   {"resident_max_mb", rss_max * mb},
                   {"per_camera_mb", (rss_max - rss_before) * mb / o.cameras}};
  return out;
}

int RunBench(BenchOptions o) {
  if (o.cameras < 1 || o.cameras > 16) throw InputError("--cameras: must be 1..16");
  ParseSize(&o);
  if (o.width < 64 || o.width > 8192 || o.height < 64 || o.height > 8192)
    throw InputError("--size: each side must be 64..8192 pixels");
  if (o.frames < 1) throw InputError("--frames: must be >= 1");
  if (o.rendered < 1) throw InputError("--rendered: must be >= 1");
  if (!(o.rate_hz >= 0)) throw InputError("--rate: must be >= 0");
  if (o.nice < 0 || o.nice > 19) throw InputError("--nice: must be 0..19");
  o.nice = LowerPriority(o.nice);
  const sim::Scenario scenario = BenchScenario(o);
  std::set<std::string> ids;
  for (const RigCamera& camera : scenario.rig.cameras) ids.insert(camera.id);
  const ModalityChoices modalities = ParseModalities(o.modalities, ids, "--modality");
  const auto classifier = LoadClassifierModel();
  const TimeNs r0 = SteadyNowNs();
  const RenderedCameras frames(scenario, o.seed, std::min(o.rendered, o.frames));
  const double render_s = static_cast<double>(SteadyNowNs() - r0) * 1e-9;

  double load[3] = {0, 0, 0};
  json result = {{"cameras", o.cameras},
                 // N for N x N (as before --size took WxH), else "WxH"
                 {"size", o.width == o.height ? json(o.width) : json(o.size)},
                 {"width", o.width},
                 {"height", o.height},
                 {"frames", o.frames},
                 {"rendered_sets", frames.num_sets()},
                 {"render_s", render_s}};
  getloadavg(load, 3);
  result["load_average_before"] = {load[0], load[1], load[2]};
  json modality = json::object();
  const std::vector<ModalityChoice> run_with = CameraModalities(scenario.rig, modalities);
  for (std::size_t c = 0; c < run_with.size(); ++c)
    modality[scenario.rig.cameras[c].id] = ModalityChoiceName(run_with[c]);
  result["modality"] = modality;
  const json throughput = Run(scenario.rig, frames, o, false, classifier, modalities);
  result["throughput"] = throughput;
  result["frame_sets_per_s"] = throughput["frame_sets_per_s"];
  result["stages"] = throughput["stages"];
  if (o.rate_hz > 0) {
    const json realtime = Run(scenario.rig, frames, o, true, classifier, modalities);
    result["realtime"] = realtime;
    result["latency_p99_ms"] = realtime["latency_ms"]["p99_ms"];
    result["drops"] = realtime["dropped_sets"].get<std::int64_t>() +
                      realtime["dropped_frames"].get<std::int64_t>();
  }
  getloadavg(load, 3);
  result["load_average_after"] = {load[0], load[1], load[2]};
  result["nice"] = o.nice;
  const double mb = 1.0 / (1024.0 * 1024.0);
  // The rendered input (replayed by the sources) is the bench's, not a
  // camera's: a real camera's frames are its driver's buffers.
  double rendered = 0;
  for (int s = 0; s < frames.num_sets(); ++s)
    for (int c = 0; c < o.cameras; ++c) rendered += static_cast<double>(frames.FrameBytes(s, c));
  // The kernel's high-water mark and /proc/self/statm count pages on
  // separate, lazily synchronised per-thread counters: the peak reported is
  // at least every resident size the runs sampled.
  double peak = PeakResidentBytes() * mb;
  for (const char* run : {"throughput", "realtime"})
    if (result.contains(run))
      peak = std::max(peak, result[run]["memory"]["resident_max_mb"].get<double>());
  result["memory"] = {{"peak_resident_mb", peak},
                      {"resident_mb", ResidentBytes() * mb},
                      {"rendered_input_mb", rendered * mb}};
  std::cout << DumpJson(result, 2) << "\n";
  return kExitOk;
}

}  // namespace

void AddBenchCommand(CLI::App& app, Action* run) {
  auto* cmd = app.add_subcommand(
      "bench", "Measure the pipeline on synthetic frames (prints one JSON object)");
  auto o = std::make_shared<BenchOptions>();
  cmd->add_option("--cameras", o->cameras, "Number of cameras")->capture_default_str();
  cmd->add_option("--size", o->size, "Frame size in pixels: N (N x N) or WxH, e.g. 2448x2048")
      ->capture_default_str();
  cmd->add_option("--frames", o->frames, "Frame sets to process per run")->capture_default_str();
  cmd->add_option("--rate", o->rate_hz,
                  "Frame rate of the real-time run, Hz (0: throughput run only)")
      ->capture_default_str();
  cmd->add_option("--rendered", o->rendered,
                  "Frame sets rendered ahead of time (replayed back and forth)")
      ->capture_default_str();
  cmd->add_option("--seed", o->seed, "Simulator seed")->capture_default_str();
  cmd->add_option("--nice", o->nice,
                  "CPU priority of the bench's threads, 0..19 (below a live serve on the "
                  "same machine; 0 to measure with the machine to itself)")
      ->capture_default_str();
  cmd->add_option("--modality", o->modalities,
                  "MODALITY or ID=MODALITY over the rig's (the simulator's grey renders: "
                  "mono-visible, the adaptive radius); e.g. thermal for the fixed radius "
                  "(docs/classification.md \"Modalities\")");
  cmd->callback([run, o] { *run = [o] { return RunBench(*o); }; });
}

}  // namespace skywatch::cli
