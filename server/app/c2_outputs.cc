#include "server/app/c2_outputs.h"

#include <chrono>
#include <iostream>

namespace skywatch::server {

struct C2Outputs::Output {
  C2OutputSettings settings;
  std::unique_ptr<c2::C2Encoder> encoder;  // made with the epoch, on the thread
  std::unique_ptr<C2Link> link;
  mutable std::mutex mutex;
  std::condition_variable wake;
  std::deque<c2::C2Frame> queue;
  bool stop = false;
  double last_t = -1e300;  // of the last frame set taken (rate_hz)
  std::atomic<std::int64_t> frames{0}, sent{0}, lost{0}, dropped{0};
  std::atomic<bool> connected{false};
  std::string last_error;  // under mutex
  std::thread thread;
};

nlohmann::json C2StateJson(const std::vector<C2OutputState>& states) {
  nlohmann::json out = nlohmann::json::array();
  for (const C2OutputState& s : states) {
    out.push_back({{"kind", s.kind},
                   {"transport", s.transport},
                   {"address", s.address},
                   {"connected", s.connected},
                   {"frames", s.frames},
                   {"sent", s.sent},
                   {"lost", s.lost},
                   {"dropped_frames", s.dropped_frames},
                   {"last_error", s.last_error}});
  }
  return out;
}

namespace {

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
    o->thread = std::thread([this, out] {
      for (;;) {
        c2::C2Frame frame;
        {
          std::unique_lock<std::mutex> lock(out->mutex);
          out->wake.wait(lock, [&] { return out->stop || !out->queue.empty(); });
          if (out->stop) return;
          frame = std::move(out->queue.front());
          out->queue.pop_front();
        }
        if (!out->encoder) {
          std::lock_guard<std::mutex> lock(epoch_mutex_);
          out->encoder = std::make_unique<c2::C2Encoder>(out->settings.format,
                                                         out->settings.options, site_, *epoch_);
        }
        ++out->frames;
        for (const std::string& m : out->encoder->Encode(frame)) {
          if (out->link->Send(m)) {
            ++out->sent;
          } else {
            ++out->lost;
            std::lock_guard<std::mutex> lock(out->mutex);
            out->last_error = out->link->last_error();
          }
        }
        out->connected = out->link->connected();
      }
    });
    outputs_.push_back(std::move(o));
  }
  subscription_ = std::make_unique<events::ScopedSubscription>(bus, [this](const events::Event& e) {
    if (const auto* u = std::get_if<events::TrackUpdate>(&e)) OnTracks(*u);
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

void C2Outputs::OnTracks(const events::TrackUpdate& update) {
  {
    std::lock_guard<std::mutex> lock(epoch_mutex_);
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
      o->queue.push_back(*frame);
    }
    o->wake.notify_one();
  }
}

std::vector<C2OutputState> C2Outputs::State() const {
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
    {
      std::lock_guard<std::mutex> lock(o->mutex);
      s.last_error = o->last_error;
    }
    out.push_back(std::move(s));
  }
  return out;
}

}  // namespace skywatch::server
