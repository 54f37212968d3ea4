#include "server/app/c2_outputs.h"

#include <algorithm>
#include <chrono>

#include "server/http/prometheus.h"

namespace skywatch::server {

using Item = std::variant<c2::C2Frame, c2::C2Alert>;

struct C2Outputs::Output {
  C2OutputSettings settings;
  std::unique_ptr<c2::C2Stream> stream;  // made with the epoch, on the thread
  std::unique_ptr<C2Link> link;
  std::uint64_t connection = 0;  // the link's connection the stream was opened on
  mutable std::mutex mutex;
  std::condition_variable wake;
  std::deque<Item> queue;
  bool stop = false;
  double last_t = -1e300;  // of the last frame set taken (rate_hz)
  std::atomic<std::int64_t> frames{0}, sent{0}, lost{0}, dropped{0};
  std::atomic<bool> connected{false};
  std::string last_error, session;  // under mutex
  std::thread thread;
};

nlohmann::json C2StateJson(const std::vector<C2OutputState>& states) {
  nlohmann::json out = nlohmann::json::array();
  for (const C2OutputState& s : states) {
    nlohmann::json o = {{"kind", s.kind},
                        {"transport", s.transport},
                        {"address", s.address},
                        {"connected", s.connected},
                        {"frames", s.frames},
                        {"sent", s.sent},
                        {"lost", s.lost},
                        {"dropped_frames", s.dropped_frames},
                        {"last_error", s.last_error},
                        {"epoch", s.epoch ? nlohmann::json(c2::FormatUtcIso8601Ms(*s.epoch))
                                          : nlohmann::json(nullptr)}};
    if (!s.session.empty()) o["session"] = s.session;
    out.push_back(std::move(o));
  }
  return out;
}

std::string C2StateMetrics(const std::vector<C2OutputState>& states) {
  const auto family = [&states](PrometheusText& out, const char* name, const char* type,
                                const char* help, auto value) {
    std::vector<PrometheusText::Sample> samples;
    for (std::size_t i = 0; i < states.size(); ++i) {
      const C2OutputState& s = states[i];
      samples.push_back({{{"output", std::to_string(i)},
                          {"kind", s.kind},
                          {"transport", s.transport},
                          {"address", s.address}},
                         static_cast<double>(value(s))});
    }
    out.Family(name, type, help, samples);
  };
  PrometheusText out;
  family(out, "skywatch_c2_connected", "gauge", "C2 output connected (1) or not (0)",
         [](const C2OutputState& s) { return s.connected ? 1 : 0; });
  family(out, "skywatch_c2_frames_total", "counter", "frame sets a C2 output encoded",
         [](const C2OutputState& s) { return s.frames; });
  family(out, "skywatch_c2_sent_total", "counter", "messages a C2 output sent",
         [](const C2OutputState& s) { return s.sent; });
  family(out, "skywatch_c2_lost_total", "counter", "messages a C2 output could not send",
         [](const C2OutputState& s) { return s.lost; });
  family(out, "skywatch_c2_dropped_frames_total", "counter",
         "frame sets dropped from a C2 output's full queue",
         [](const C2OutputState& s) { return s.dropped_frames; });
  return out.str();
}

namespace {

// How often a TCP output looks for what its peer sent (SAPIENT's acks and
// tasks) and for a peer that went away, when no frame set comes.
constexpr auto kPollInterval = std::chrono::milliseconds(100);

c2::C2Frame ToC2Frame(const events::TrackUpdate& u) {
  c2::C2Frame f{u.frame, u.t, {}};
  f.tracks.reserve(u.tracks.size());
  for (const events::TrackState& s : u.tracks) {
    c2::C2Track t;
    t.id = s.id;
    t.position = {s.position[0], s.position[1], s.position[2]};
    t.velocity = {s.velocity[0], s.velocity[1], s.velocity[2]};
    Eigen::Matrix3d c;
    for (int i = 0; i < 9; ++i) c(i / 3, i % 3) = s.covariance[i];
    t.covariance = c;
    t.target_class = s.target_class;
    t.class_score = s.class_score;
    f.tracks.push_back(std::move(t));
  }
  return f;
}

c2::UtcNs SystemNow() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

}  // namespace

C2Outputs::C2Outputs(events::EventBus& bus, const GeodeticPoint& site, const C2Settings& settings)
    : site_(site), queue_frames_(std::max<std::size_t>(1, settings.queue_frames)) {
  for (const C2OutputSettings& s : settings.outputs) {
    auto o = std::make_unique<Output>();
    o->settings = s;
    o->link = MakeC2Link(s.transport, s.endpoint, settings.link);
    o->connected = s.transport == C2Transport::kUdp && o->link->connected();
    Output* out = o.get();
    o->thread = std::thread([this, out] { Run(out); });
    outputs_.push_back(std::move(o));
  }
  subscription_ = std::make_unique<events::ScopedSubscription>(bus, [this](const events::Event& e) {
    if (const auto* u = std::get_if<events::TrackUpdate>(&e)) {
      Enqueue(*u);
    } else if (const auto* a = std::get_if<events::Alert>(&e)) {
      Enqueue(*a);
    } else if (const auto* h = std::get_if<events::HealthUpdate>(&e)) {
      std::vector<c2::C2CameraHealth> cameras;
      for (const events::CameraHealth& c : h->cameras) cameras.push_back({c.id, c.state});
      std::lock_guard<std::mutex> lock(mutex_);
      cameras_ = std::move(cameras);
    }
  });
}

C2Outputs::~C2Outputs() {
  subscription_.reset();
  for (auto& o : outputs_) {
    {
      std::lock_guard<std::mutex> lock(o->mutex);
      o->stop = true;
    }
    o->wake.notify_one();
    o->thread.join();
  }
}

void C2Outputs::Run(Output* out) {
  for (;;) {
    std::optional<Item> item;
    {
      // A TCP output wakes to read its peer; a stream with a heartbeat when
      // the next one is due; otherwise an output waits for the bus.
      auto wait = std::chrono::milliseconds::max();
      if (out->settings.transport == C2Transport::kTcp) wait = kPollInterval;
      if (out->stream && out->stream->next_tick()) {
        const auto due = std::chrono::milliseconds(
            std::max<c2::UtcNs>(0, (*out->stream->next_tick() - SystemNow()) / 1000000 + 1));
        wait = std::min(wait, due);
      }
      std::unique_lock<std::mutex> lock(out->mutex);
      const auto ready = [&] { return out->stop || !out->queue.empty(); };
      if (wait == std::chrono::milliseconds::max()) {
        out->wake.wait(lock, ready);
      } else {
        out->wake.wait_for(lock, wait, ready);
      }
      if (out->stop) return;
      if (!out->queue.empty()) {
        item = std::move(out->queue.front());
        out->queue.pop_front();
      }
    }
    Service(out, std::move(item));
  }
}

void C2Outputs::Service(Output* out, std::optional<Item> item) {
  if (!out->stream) {
    const auto epoch = Epoch();
    if (!epoch) return;  // nothing to say before the first frame set
    out->stream = c2::MakeC2Stream(out->settings.format, out->settings.options, site_, *epoch);
  }
  c2::C2Stream& stream = *out->stream;
  const auto send = [&](const std::vector<std::string>& messages) {
    for (const std::string& m : messages) {
      if (out->link->Send(m)) {
        ++out->sent;
      } else {
        ++out->lost;
        std::lock_guard<std::mutex> lock(out->mutex);
        out->last_error = out->link->last_error();
      }
    }
  };
  const c2::UtcNs now = SystemNow();
  if (out->link->Open() && out->link->connections() != out->connection) {
    out->connection = out->link->connections();
    send(stream.OnConnected(now));
  }
  if (out->link->connected()) send(stream.OnReceived(out->link->Receive(), now));
  send(stream.OnTick(now, Cameras()));
  if (item) {
    if (const auto* frame = std::get_if<c2::C2Frame>(&*item)) {
      ++out->frames;
      if (stream.ready()) {
        send(stream.OnFrame(*frame));
      } else {
        stream.OnFrame(*frame);  // keeps the tracks (alerts' locations); says nothing yet
        out->lost += static_cast<std::int64_t>(frame->tracks.size());  // one report a track
      }
    } else if (stream.ready()) {
      send(stream.OnAlert(std::get<c2::C2Alert>(*item), now));
    } else {
      ++out->lost;
    }
  }
  out->connected = out->link->connected();
  std::lock_guard<std::mutex> lock(out->mutex);
  out->session = stream.session();
  if (!stream.protocol_error().empty()) out->last_error = stream.protocol_error();
}

std::optional<c2::UtcNs> C2Outputs::Epoch() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return epoch_;
}

std::vector<c2::C2CameraHealth> C2Outputs::Cameras() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return cameras_;
}

void C2Outputs::Enqueue(const events::TrackUpdate& update) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (!epoch_) epoch_ = c2::UtcAt(SystemNow(), -update.t);
  }
  std::optional<c2::C2Frame> frame;
  for (auto& o : outputs_) {
    {
      std::lock_guard<std::mutex> lock(o->mutex);
      const double rate = o->settings.rate_hz;
      if (rate > 0 && update.t - o->last_t < 1.0 / rate - 1e-6) continue;
      o->last_t = update.t;
      if (!frame) frame = ToC2Frame(update);
      if (o->queue.size() >= queue_frames_) {
        o->queue.pop_front();  // the receiver is behind: the oldest goes
        ++o->dropped;
      }
      o->queue.emplace_back(*frame);
    }
    o->wake.notify_one();
  }
}

void C2Outputs::Enqueue(const events::Alert& a) {
  const c2::C2Alert alert{a.id, a.t, a.kind, a.track_id, a.zone, a.message};
  for (auto& o : outputs_) {
    {
      std::lock_guard<std::mutex> lock(o->mutex);
      if (o->queue.size() >= queue_frames_) {
        o->queue.pop_front();
        ++o->dropped;
      }
      o->queue.emplace_back(alert);
    }
    o->wake.notify_one();
  }
}

std::vector<C2OutputState> C2Outputs::State() const {
  const auto epoch = Epoch();
  std::vector<C2OutputState> out;
  for (const auto& o : outputs_) {
    C2OutputState s;
    s.kind = c2::C2FormatName(o->settings.format);
    s.transport = C2TransportName(o->settings.transport);
    s.address = o->settings.address;
    s.connected = o->connected;
    s.frames = o->frames;
    s.sent = o->sent;
    s.lost = o->lost;
    s.dropped_frames = o->dropped;
    s.epoch = epoch;
    {
      std::lock_guard<std::mutex> lock(o->mutex);
      s.last_error = o->last_error;
      s.session = o->session;
    }
    out.push_back(std::move(s));
  }
  return out;
}

}  // namespace skywatch::server
