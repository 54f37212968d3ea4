#include "server/scaleout/candidate_message.h"

#include <gtest/gtest.h>

#include <cmath>

#include "engine/core/error.h"

namespace skywatch::scaleout {
namespace {

CandidateMessage Sample() {
  CandidateMessage m;
  m.node = "edge-1";
  m.camera = "cam3";
  m.frame_id = 123456;
  m.time = 1'766'000'000'123'456'789;
  m.sent = 1'766'000'000'130'000'001;
  Observation2d a;
  a.x = 1023.123456789012;
  a.y = 0.1 + 0.2;  // not representable exactly: the round trip must keep every bit
  a.w = 3;
  a.h = 5;
  a.score = 17.25;
  a.tracklet = 9;
  a.target_class = TargetClass::kBird;
  a.class_score = 0.625;
  a.class_probabilities = {0.25, 0.625, 0.0625, 0.0625};
  Observation2d b;  // no box, no score, no class
  b.x = -2.5;
  b.y = 4e-9;
  m.candidates = {a, b};
  return m;
}

TEST(CandidateMessage, RoundTripKeepsEveryField) {
  const CandidateMessage m = Sample();
  const CandidateMessage d = DecodeCandidates(EncodeCandidates(m), "t");
  EXPECT_EQ(d.node, m.node);
  EXPECT_EQ(d.camera, m.camera);
  EXPECT_EQ(d.frame_id, m.frame_id);
  EXPECT_EQ(d.time, m.time);
  EXPECT_EQ(d.sent, m.sent);
  EXPECT_EQ(d.health, "ok");
  ASSERT_EQ(d.candidates.size(), 2u);
  const Observation2d& a = d.candidates[0];
  EXPECT_EQ(a.x, m.candidates[0].x);
  EXPECT_EQ(a.y, m.candidates[0].y);
  EXPECT_EQ(a.w, 3);
  EXPECT_EQ(a.h, 5);
  EXPECT_EQ(a.score, 17.25);
  EXPECT_EQ(a.tracklet, 9);
  EXPECT_EQ(a.target_class, TargetClass::kBird);
  EXPECT_EQ(a.class_score, 0.625);
  EXPECT_EQ(a.class_probabilities[1], 0.625);
  const Observation2d& b = d.candidates[1];
  EXPECT_EQ(b.x, -2.5);
  EXPECT_EQ(b.y, 4e-9);
  EXPECT_FALSE(b.HasBox());
  EXPECT_TRUE(std::isnan(b.score));
  EXPECT_FALSE(b.HasClass());
  EXPECT_EQ(b.tracklet, -1);
}

TEST(CandidateMessage, StrictDecoderRejectsWithInputError) {
  const std::string good = EncodeCandidates(Sample());
  EXPECT_NO_THROW(DecodeCandidates(good, "t"));
  const auto replaced = [&](const std::string& from, const std::string& to) {
    std::string s = good;
    const auto at = s.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    return s.replace(at, from.size(), to);
  };
  for (const std::string& bad : {
           std::string(""),
           std::string("null"),
           std::string("[1,2]"),
           good.substr(0, good.size() / 2),                // truncated
           replaced("\"v\":1", "\"v\":2"),                 // another version
           replaced("\"frame\":123456", "\"frame\":-1"),   // negative id
           replaced("\"frame\":123456", "\"frame\":1.5"),  // not an integer
           replaced("\"frame\":123456", "\"frame\":18446744073709551615"),
           replaced("\"node\":\"edge-1\"", "\"node\":\"a/b\""),  // a topic separator
           // beyond 2^62 ns: a difference of two times could overflow
           replaced("\"sent_ns\":1766000000130000001", "\"sent_ns\":4611686018427387905"),
           replaced("\"x\":-2.5", "\"x\":1e999"),  // not finite
           replaced("\"class\":\"bird\"", "\"class\":\"plane\""),
           replaced("\"class_score\":0.625", "\"class_score\":1.5"),
           replaced("\"health\":\"ok\"", "\"health\":\"ok\",\"extra\":1"),  // unknown key
           replaced("\"candidates\":[", "\"candidates\":[7,"),
       }) {
    EXPECT_THROW(DecodeCandidates(bad, "topic"), InputError) << bad;
  }
  try {
    DecodeCandidates(replaced("\"v\":1", "\"v\":2"), "skywatch/v1/s/n/candidates");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("skywatch/v1/s/n/candidates: v: expected version 1"),
              std::string::npos)
        << e.what();
  }
  EXPECT_THROW(DecodeCandidates(std::string(kMaxPayloadBytes + 1, ' '), "t"), InputError);
}

TEST(CandidateMessage, StatusRoundTripAndTopics) {
  NodeStatus s{"n2", "online", {"cam0", "cam1"}, 42};
  const NodeStatus d = DecodeStatus(EncodeStatus(s), "t");
  EXPECT_EQ(d.node, "n2");
  EXPECT_EQ(d.state, "online");
  EXPECT_EQ(d.cameras, s.cameras);
  EXPECT_EQ(d.time, 42);
  EXPECT_THROW(DecodeStatus(EncodeStatus({"n2", "sleeping", {}, 0}), "t"), InputError);

  EXPECT_EQ(CandidatesTopic("site1", "n2"), "skywatch/v1/site1/n2/candidates");
  EXPECT_EQ(StatusTopic("site1", "n2"), "skywatch/v1/site1/n2/status");
  EXPECT_EQ(CandidatesFilter("site1"), "skywatch/v1/site1/+/candidates");
  std::string node;
  TopicKind kind;
  ASSERT_TRUE(ParseTopic("skywatch/v1/site1/n2/status", "site1", &node, &kind));
  EXPECT_EQ(node, "n2");
  EXPECT_EQ(kind, TopicKind::kStatus);
  EXPECT_FALSE(ParseTopic("skywatch/v1/site2/n2/status", "site1", &node, &kind));
  EXPECT_FALSE(ParseTopic("skywatch/v1/site1/n2/images", "site1", &node, &kind));
  EXPECT_FALSE(ParseTopic("skywatch/v1/site1//status", "site1", &node, &kind));
  EXPECT_THROW(CheckName("a+b", "node"), InputError);
  EXPECT_THROW(CheckName("", "node"), InputError);
}

}  // namespace
}  // namespace skywatch::scaleout
