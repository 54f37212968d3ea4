// The live SAPIENT node's session (engine/c2/sapient_session.h), its
// messages parsed back with the generated code of our sapient_v2.proto (the
// live test decodes them with the official protos).
#include "engine/c2/sapient_session.h"

#include <gtest/gtest.h>

#include "engine/c2/sapient_v2.pb.h"

namespace skywatch::c2 {
namespace {

namespace pb = sapient_msg::bsi_flex_335_v2_0;

const GeodeticPoint kSite{51.1789, -1.8262, 100.0};
const UtcNs kNoon = *ParseUtcIso8601("2026-01-01T12:00:00Z");
constexpr UtcNs kSecond = 1000000000;

C2Options Options() {
  C2Options o;
  o.sapient.node_id = "3f2c6a1e-8b7d-4c2a-9e10-5b6f7a8c9d01";
  o.sapient.heartbeat_s = 2;
  o.sapient.cameras = {"cam0", "cam1"};
  return o;
}

pb::SapientMessage Unframe(const std::string& framed) {
  SapientDeframer d;
  d.Append(framed);
  const auto body = d.Next();
  EXPECT_TRUE(body.has_value());
  pb::SapientMessage m;
  EXPECT_TRUE(m.ParseFromString(body.value_or("")));
  EXPECT_FALSE(d.Next().has_value()) << "one message a frame";
  return m;
}

std::string Framed(const pb::SapientMessage& m) {
  return FrameSapientMessage(m.SerializeAsString());
}

std::string Ack(bool accepted) {
  pb::SapientMessage m;
  m.mutable_registration_ack()->set_acceptance(accepted);
  if (!accepted) m.mutable_registration_ack()->add_ack_response_reason("unknown node");
  return Framed(m);
}

std::string Task(const std::string& id, const std::string& request) {
  pb::SapientMessage m;
  m.mutable_task()->set_task_id(id);
  if (request.empty()) {
    m.mutable_task()->mutable_command()->set_detection_threshold(pb::Task::DISCRETE_THRESHOLD_LOW);
  } else {
    m.mutable_task()->mutable_command()->set_request(request);
  }
  return Framed(m);
}

C2Frame Frame(FrameIndex index, double t, std::vector<TrackId> ids) {
  C2Frame f{index, t, {}};
  for (TrackId id : ids) {
    C2Track track;
    track.id = id;
    track.position = {10.0 * static_cast<double>(id), 5, 40};
    f.tracks.push_back(track);
  }
  return f;
}

TEST(SapientSession, RegistersFirstAndReportsOnlyAfterTheAck) {
  SapientSession s(Options(), kSite, kNoon);
  EXPECT_EQ(s.session(), "not connected");
  const auto opening = s.OnConnected(kNoon);
  ASSERT_EQ(opening.size(), 1u);
  const pb::SapientMessage reg = Unframe(opening[0]);
  ASSERT_TRUE(reg.has_registration());
  EXPECT_EQ(reg.registration().node_definition(0).node_type(), pb::Registration::NODE_TYPE_CAMERA);
  EXPECT_EQ(reg.registration().status_definition().status_report_size(), 2);
  EXPECT_FLOAT_EQ(reg.registration().status_definition().status_interval().value(), 2.0f);
  EXPECT_FALSE(s.ready());
  EXPECT_TRUE(s.OnFrame(Frame(1, 0.1, {1, 2})).empty());
  EXPECT_TRUE(s.OnTick(kNoon + 10 * kSecond, {}).empty()) << "no heartbeat before the ack";

  // The ack arrives in two pieces: the first StatusReport follows it.
  const std::string ack = Ack(true);
  EXPECT_TRUE(s.OnReceived(ack.substr(0, 3), kNoon + kSecond).empty());
  const auto first = s.OnReceived(ack.substr(3), kNoon + kSecond);
  ASSERT_EQ(first.size(), 1u);
  EXPECT_EQ(Unframe(first[0]).status_report().info(), pb::StatusReport::INFO_NEW);
  EXPECT_EQ(s.session(), "registered");
  const auto reports = s.OnFrame(Frame(2, 0.2, {1, 2}));
  ASSERT_EQ(reports.size(), 2u);
  EXPECT_EQ(Unframe(reports[1]).detection_report().track_info(0).value(), "2");

  // A new connection starts over.
  s.OnConnected(kNoon + 5 * kSecond);
  EXPECT_FALSE(s.ready());
  EXPECT_TRUE(s.OnFrame(Frame(3, 0.3, {1})).empty());
}

TEST(SapientSession, HeartbeatAtThePeriodNewOnlyWhenACameraChanges) {
  SapientSession s(Options(), kSite, kNoon);
  s.OnConnected(kNoon);
  s.OnReceived(Ack(true), kNoon);
  ASSERT_TRUE(s.next_tick().has_value());
  EXPECT_EQ(*s.next_tick(), kNoon + 2 * kSecond);
  const std::vector<C2CameraHealth> ok = {{"cam0", "ok"}, {"cam1", "ok"}};
  EXPECT_TRUE(s.OnTick(kNoon + kSecond, ok).empty()) << "not due yet";
  auto beat = s.OnTick(kNoon + 2 * kSecond, ok);
  ASSERT_EQ(beat.size(), 1u);
  pb::StatusReport r = Unframe(beat[0]).status_report();
  EXPECT_EQ(r.info(), pb::StatusReport::INFO_NEW) << "unknown -> ok is a change";
  EXPECT_EQ(r.system(), pb::StatusReport::SYSTEM_OK);
  beat = s.OnTick(kNoon + 4 * kSecond, ok);
  ASSERT_EQ(beat.size(), 1u);
  EXPECT_EQ(Unframe(beat[0]).status_report().info(), pb::StatusReport::INFO_UNCHANGED);
  beat = s.OnTick(kNoon + 6 * kSecond, {{"cam0", "ok"}, {"cam1", "offline"}});
  r = Unframe(beat.at(0)).status_report();
  EXPECT_EQ(r.info(), pb::StatusReport::INFO_NEW);
  EXPECT_EQ(r.system(), pb::StatusReport::SYSTEM_WARNING);
  ASSERT_EQ(r.status_size(), 2);
  EXPECT_EQ(r.status(1).status_value(), "camera cam1: lost (offline)");
  EXPECT_EQ(r.status(1).status_level(), pb::StatusReport::STATUS_LEVEL_WARNING_STATUS);
  beat = s.OnTick(kNoon + 8 * kSecond, {{"cam0", "stale"}, {"cam1", "offline"}});
  EXPECT_EQ(Unframe(beat.at(0)).status_report().system(), pb::StatusReport::SYSTEM_ERROR);
}

TEST(SapientSession, AcceptsRegistrationAndStatusRequestsRejectsTheRest) {
  SapientSession s(Options(), kSite, kNoon);
  s.OnConnected(kNoon);
  s.OnReceived(Ack(true), kNoon);
  const auto status = s.OnReceived(Task("T1", "status"), kNoon + kSecond);
  ASSERT_EQ(status.size(), 2u);
  EXPECT_EQ(Unframe(status[0]).task_ack().task_id(), "T1");
  EXPECT_EQ(Unframe(status[0]).task_ack().task_status(), pb::TaskAck::TASK_STATUS_ACCEPTED);
  EXPECT_TRUE(Unframe(status[1]).has_status_report());
  const auto reg = s.OnReceived(Task("T2", "Registration"), kNoon + kSecond);
  ASSERT_EQ(reg.size(), 2u);
  EXPECT_TRUE(Unframe(reg[1]).has_registration());
  for (const auto& [id, request] : {std::pair{"T3", "Reset"}, std::pair{"T4", ""}}) {
    const auto no = s.OnReceived(Task(id, request), kNoon + kSecond);
    ASSERT_EQ(no.size(), 1u);
    const pb::TaskAck a = Unframe(no[0]).task_ack();
    EXPECT_EQ(a.task_id(), id);
    EXPECT_EQ(a.task_status(), pb::TaskAck::TASK_STATUS_REJECTED);
    ASSERT_EQ(a.reason_size(), 1);
    EXPECT_NE(a.reason(0).find("Registration, Status"), std::string::npos) << a.reason(0);
  }
}

TEST(SapientSession, RejectedRegistrationSendsNothingAndSaysWhy) {
  SapientSession s(Options(), kSite, kNoon);
  s.OnConnected(kNoon);
  EXPECT_TRUE(s.OnReceived(Ack(false), kNoon).empty());
  EXPECT_EQ(s.session(), "registration rejected");
  EXPECT_EQ(s.protocol_error(), "registration rejected: unknown node");
  EXPECT_TRUE(s.OnFrame(Frame(1, 0.1, {1})).empty());
}

TEST(SapientSession, AlertForATrackTheFrameStartsWaitsForItsLocation) {
  SapientSession s(Options(), kSite, kNoon);
  s.OnConnected(kNoon);
  s.OnReceived(Ack(true), kNoon);
  const C2Alert alert{7, 1.0, "zone_entry", 3, "tower", "track 3 entered tower"};
  EXPECT_TRUE(s.OnAlert(alert, kNoon + kSecond).empty());
  const auto out = s.OnFrame(Frame(10, 1.0, {3}));
  ASSERT_EQ(out.size(), 2u);
  const pb::SapientMessage detection = Unframe(out[0]);
  const pb::SapientMessage m = Unframe(out[1]);
  ASSERT_TRUE(m.has_alert());
  EXPECT_EQ(m.alert().priority(), pb::Alert::DISCRETE_PRIORITY_HIGH);
  ASSERT_TRUE(m.alert().has_location());
  EXPECT_DOUBLE_EQ(m.alert().location().x(), detection.detection_report().location().x());
  EXPECT_EQ(m.alert().associated_detection(0).object_id(),
            detection.detection_report().object_id());
  // A track already known: at once.
  EXPECT_EQ(s.OnAlert({8, 1.1, "loiter", 3, "tower", ""}, kNoon + kSecond).size(), 1u);
}

TEST(SapientDeframer, SplitsAStreamAndRefusesAnOversizedLength) {
  SapientDeframer d;
  d.Append(FrameSapientMessage("ab") + FrameSapientMessage("") +
           FrameSapientMessage("xyz").substr(0, 5));
  EXPECT_EQ(d.Next().value_or("?"), "ab");
  EXPECT_EQ(d.Next().value_or("?"), "");
  EXPECT_FALSE(d.Next().has_value());
  d.Append("yz");
  EXPECT_EQ(d.Next().value_or("?"), "xyz");
  d.Append(std::string("\xff\xff\xff\x7f", 4));
  EXPECT_FALSE(d.Next().has_value());
  EXPECT_NE(d.error().find("more than 1 MiB"), std::string::npos);
}

}  // namespace
}  // namespace skywatch::c2
