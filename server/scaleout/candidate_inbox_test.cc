#include "server/scaleout/candidate_inbox.h"

#include <gtest/gtest.h>

#include <atomic>

namespace skywatch::scaleout {
namespace {

constexpr TimeNs kMs = 1'000'000;
constexpr TimeNs kT0 = 1'766'000'000'000'000'000;

struct Fixture {
  std::atomic<TimeNs> now{kT0};
  std::vector<std::string> log;
  std::unique_ptr<CandidateInbox> inbox;

  Fixture() {
    InboxOptions o;
    o.site = "s";
    o.cameras = {"a0", "a1", "b0"};
    o.nodes = {{"na", {"a0", "a1"}}, {"nb", {"b0"}}};
    o.clock_tolerance = 5 * kMs;
    o.now = [this] { return now.load(); };
    o.log = [this](const std::string& line) { log.push_back(line); };
    inbox = std::make_unique<CandidateInbox>(o);
  }
  // Node `node`'s camera message of frame k, captured at kT0 + 40 ms k on
  // the node's clock `offset` ahead, sent 2 ms later, arriving 1 ms (plus
  // `late`) after that.
  void Send(const std::string& node, const std::string& camera, std::int64_t k, TimeNs offset,
            double x = 10, TimeNs late = 0) {
    CandidateMessage m;
    m.node = node;
    m.camera = camera;
    m.frame_id = k;
    m.time = kT0 + 40 * kMs * k + offset;
    m.sent = m.time + 2 * kMs;
    Observation2d row;
    row.x = x;
    row.y = 20;
    row.target_class = TargetClass::kDrone;
    row.class_score = 0.75;
    row.class_probabilities = {0.75, 0.125, 0.0625, 0.0625};
    m.candidates = {row};
    now = kT0 + 40 * kMs * k + 3 * kMs + late;
    inbox->Receive({CandidatesTopic("s", node), EncodeCandidates(m), false});
  }
  void Status(const std::string& node, const std::string& state) {
    inbox->Receive({StatusTopic("s", node), EncodeStatus({node, state, {}, 0}), true});
  }
};

TEST(CandidateInbox, DeliversMessagesAsFramesWithTheirRows) {
  Fixture f;
  auto source = f.inbox->Source(1);  // a1
  auto observe = f.inbox->Observations()(1);
  source->Open();
  f.Send("na", "a1", 0, 0, 11.5);
  f.Send("na", "a1", 1, 0, 12.5);
  GrabResult g0 = source->Grab(std::chrono::milliseconds(10));
  GrabResult g1 = source->Grab(std::chrono::milliseconds(10));
  ASSERT_EQ(g0.status, GrabStatus::kFrame);
  ASSERT_EQ(g1.status, GrabStatus::kFrame);
  EXPECT_EQ(g0.frame.time, kT0);
  EXPECT_EQ(g1.frame.time, kT0 + 40 * kMs);
  EXPECT_EQ(source->Grab(std::chrono::milliseconds(1)).status, GrabStatus::kTimeout);
  const CameraDetections rows1 = observe(g1.frame);
  ASSERT_EQ(rows1.size(), 1u);
  EXPECT_EQ(rows1[0].x, 12.5);
  EXPECT_EQ(rows1[0].target_class, TargetClass::kDrone);
  EXPECT_EQ(rows1[0].class_probabilities[0], 0.75);
  EXPECT_TRUE(observe(g0.frame).empty());  // older than the last taken: dropped
  EXPECT_EQ(f.inbox->counters().accepted, 2);
}

TEST(CandidateInbox, NodeOneSecondOffIsWarnedAndNotFused) {
  Fixture f;
  auto b0 = f.inbox->Source(2);
  b0->Open();
  f.Send("na", "a0", 0, 0);
  f.Send("nb", "b0", 0, 1000 * kMs);  // its clock a second ahead: held back at once
  EXPECT_EQ(f.inbox->counters().clock, 1);
  EXPECT_EQ(f.inbox->counters().accepted, 1);
  EXPECT_TRUE(f.log.empty());  // judged (and warned) after a few messages
  for (int k = 1; k < 4; ++k) f.Send("nb", "b0", k, 1000 * kMs);
  EXPECT_EQ(f.inbox->counters().clock, 4);
  EXPECT_EQ(f.inbox->counters().accepted, 1);
  ASSERT_FALSE(f.log.empty());
  EXPECT_NE(f.log.back().find("node nb clock +999.0 ms off"), std::string::npos) << f.log.back();
  // Its camera is down (the pipeline closes it) and reported as "clock".
  EXPECT_THROW(b0->Grab(std::chrono::milliseconds(1)), std::runtime_error);
  EXPECT_THROW(b0->Open(), std::runtime_error);
  events::HealthUpdate h;
  h.cameras = {{"a0", "ok", 0, 0, 0}, {"a1", "ok", 0, 0, 0}, {"b0", "ok", 0, 0, 0}};
  f.inbox->Annotate(&h);
  EXPECT_EQ(h.cameras[0].state, "ok");
  EXPECT_EQ(h.cameras[2].state, "clock");
  ASSERT_EQ(h.nodes.size(), 2u);
  EXPECT_EQ(h.nodes[1].state, "clock");
  EXPECT_NEAR(h.nodes[1].clock_offset_ms, 999.0, 1e-6);  // minus the 1 ms transit
  EXPECT_NEAR(h.nodes[0].clock_offset_ms, -1.0, 1e-6);
  // Many more messages: still refused, warned once per 10 s, not per message.
  for (int k = 4; k < 50; ++k) f.Send("nb", "b0", k, 1000 * kMs);
  EXPECT_EQ(f.inbox->counters().clock, 50);
  EXPECT_LE(f.log.size(), 2u);
}

TEST(CandidateInbox, ALostNodeClosesItsCamerasUntilItIsBack) {
  Fixture f;
  auto a0 = f.inbox->Source(0);
  auto b0 = f.inbox->Source(2);
  f.Status("na", "online");
  a0->Open();
  b0->Open();
  f.Send("na", "a0", 0, 0);
  f.Status("na", "lost");  // the broker's last will
  EXPECT_THROW(a0->Grab(std::chrono::milliseconds(1)), std::runtime_error);
  EXPECT_THROW(a0->Open(), std::runtime_error);
  f.Send("nb", "b0", 1, 0);  // the others go on
  EXPECT_EQ(b0->Grab(std::chrono::milliseconds(1)).status, GrabStatus::kFrame);
  events::HealthUpdate h;
  h.cameras = {{"a0", "offline", 0, 0, 0}, {"a1", "offline", 0, 0, 0}, {"b0", "ok", 0, 0, 0}};
  f.inbox->Annotate(&h);
  EXPECT_EQ(h.cameras[0].state, "lost");
  EXPECT_EQ(h.cameras[1].state, "lost");
  EXPECT_EQ(h.cameras[2].state, "ok");
  f.Status("na", "online");  // rejoins by itself
  EXPECT_NO_THROW(a0->Open());
  f.Send("na", "a0", 2, 0);
  const GrabResult g = a0->Grab(std::chrono::milliseconds(1));
  ASSERT_EQ(g.status, GrabStatus::kFrame);
  EXPECT_EQ(g.frame.time, kT0 + 80 * kMs);  // the frame from before the loss is gone
}

TEST(CandidateInbox, GarbageIsCountedAndLoggedAtMostOnceASecond) {
  Fixture f;
  for (int i = 0; i < 100; ++i) {
    f.inbox->Receive({"skywatch/v1/s/na/candidates", "{\"v\":1,", false});
    f.inbox->Receive({"skywatch/v1/s/zz/candidates", "{}", false});  // not a configured node
    f.now = f.now.load() + 10 * kMs;                                 // 100 per second
  }
  f.Send("na", "b0", 0, 0);  // a camera of another node
  const InboxCounters c = f.inbox->counters();
  EXPECT_EQ(c.unparsable, 100);
  EXPECT_EQ(c.unknown, 101);
  EXPECT_EQ(c.accepted, 0);
  EXPECT_GE(f.log.size(), 1u);
  EXPECT_LE(f.log.size(), 3u);  // 1 s of garbage plus the last
  EXPECT_NE(f.log.front().find("rejected"), std::string::npos);
}

// The split's added latency per frame set: its last message's send time,
// moved onto the fusion node's clock by the node's offset estimate (the
// lower envelope of arrival - sent), to its last rows taken.
TEST(CandidateInbox, MeasuresEachFrameSetsSplitLatencyOnTheFusionNodesClock) {
  Fixture f;
  std::vector<std::unique_ptr<FrameSource>> sources;
  std::vector<ObservationFunction> observe;
  for (int c = 0; c < 3; ++c) {
    sources.push_back(f.inbox->Source(c));
    sources.back()->Open();
    observe.push_back(f.inbox->Observations()(c));
  }
  const FrameSetHook handed = f.inbox->SetHandedToFusion();
  // Each present camera's frame grabbed and its rows taken at kT0 + taken_ms.
  const auto take = [&](std::vector<int> cameras, TimeNs taken) {
    FrameSet set;
    set.frames.resize(3);
    for (int c : cameras) {
      GrabResult g = sources[static_cast<std::size_t>(c)]->Grab(std::chrono::milliseconds(10));
      EXPECT_EQ(g.status, GrabStatus::kFrame);
      f.now = kT0 + taken;
      EXPECT_EQ(observe[static_cast<std::size_t>(c)](g.frame).size(), 1u);
      set.frames[static_cast<std::size_t>(c)] = g.frame;
      set.cameras |= CameraBit(c);
    }
    handed(set);
  };
  EXPECT_EQ(f.inbox->SplitLatency().sets, 0);
  // Frame 0: 1 ms in transit each, nb's clock 3 ms ahead (within the
  // tolerance); every message arrives at kT0 + 3 ms, the last rows are
  // taken at kT0 + 9 ms: 6 ms (the fastest trip, 1 ms, is in both nodes'
  // offset estimates, so it is left out; on raw clocks nb's would say 4 ms).
  f.Send("na", "a0", 0, 0);
  f.Send("na", "a1", 0, 0);
  f.Send("nb", "b0", 0, 3 * kMs);
  take({0, 1, 2}, 9 * kMs);
  // Frame 1: b0 3 ms slower than its fastest trip: 3 ms more than the
  // forming (rows taken 1 ms after it arrived): 4 ms.
  f.Send("na", "a0", 1, 0);
  f.Send("na", "a1", 1, 0);
  f.Send("nb", "b0", 1, 3 * kMs, 10, 3 * kMs);
  take({0, 1, 2}, 47 * kMs);
  // Frame 2 without nb: a0 and a1 arrive at kT0 + 83 ms, taken at + 85 ms.
  f.Send("na", "a0", 2, 0);
  f.Send("na", "a1", 2, 0);
  take({0, 1}, 85 * kMs);
  // A set holding a camera-frame the inbox never delivered: not measured.
  FrameSet foreign;
  foreign.frames.resize(3);
  Frame stray;
  stray.frame_id = 99;
  foreign.frames[0] = stray;
  foreign.cameras = CameraBit(0);
  handed(foreign);

  const events::SplitLatency split = f.inbox->SplitLatency();
  EXPECT_EQ(split.sets, 3);
  EXPECT_NEAR(split.p50_ms, 4.0, 1e-9);
  EXPECT_NEAR(split.p99_ms, 6.0, 1e-9);
  EXPECT_NEAR(split.max_ms, 6.0, 1e-9);
  events::HealthUpdate h;
  f.inbox->Annotate(&h);
  ASSERT_TRUE(h.split_latency);
  EXPECT_EQ(h.split_latency->sets, 3);
  EXPECT_NEAR(h.split_latency->p50_ms, 4.0, 1e-9);
}

}  // namespace
}  // namespace skywatch::scaleout
