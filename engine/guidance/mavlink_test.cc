#include "engine/guidance/mavlink.h"

#include <gtest/gtest.h>

#include <cstring>

namespace skywatch::mavlink {
namespace {

TEST(Mavlink, CrcCheckValue) {
  // CRC-16/MCRF4XX check value of "123456789".
  const char* s = "123456789";
  EXPECT_EQ(Crc16(reinterpret_cast<const std::uint8_t*>(s), 9), 0x6F91);
}

TEST(Mavlink, HeartbeatFrameLayout) {
  Heartbeat hb;
  const auto f = Encode(hb, kHeartbeat, 7, 255, 190);
  ASSERT_GE(f.size(), 12u);
  EXPECT_EQ(f[0], 0xFD);
  EXPECT_EQ(f[1], 9);  // type 6, autopilot 8, status 4, version 3: no trailing zeros
  EXPECT_EQ(f[4], 7);
  EXPECT_EQ(f[5], 255);
  EXPECT_EQ(f[6], 190);
  EXPECT_EQ(f[7] | f[8] | f[9], 0);
  EXPECT_EQ(f[10 + 4], 6);  // type after custom_mode
}

TEST(Mavlink, TruncatesTrailingZerosAndDecodesBack) {
  CommandAck ack;
  ack.command = kMavCmdNavLand;
  ack.result = 0;
  const auto f = Encode(ack, kCommandAck, 1, 1, 1);
  EXPECT_EQ(f[1], 1);  // only the low byte of command = 21 is non-zero
  Decoder d;
  const auto frames = d.Feed(f.data(), f.size());
  ASSERT_EQ(frames.size(), 1u);
  const auto back = DecodeCommandAck(frames[0]);
  ASSERT_TRUE(back);
  EXPECT_EQ(back->command, kMavCmdNavLand);
  EXPECT_EQ(back->result, 0);
}

TEST(Mavlink, SetpointPayloadFields) {
  SetPositionTargetLocalNed sp;
  sp.vx = 0.5f;
  sp.vy = -0.25f;
  sp.vz = 0.1f;
  sp.type_mask = kVelocityAndYawRateMask;
  const auto p = EncodePayload(sp);
  ASSERT_EQ(p.size(), 53u);
  float vx;
  std::memcpy(&vx, p.data() + 16, 4);  // time_boot_ms, x, y, z, then vx
  EXPECT_EQ(vx, 0.5f);
  EXPECT_EQ(p[52], 8);  // MAV_FRAME_BODY_NED
}

TEST(Mavlink, RejectsBadCrcAndResynchronises) {
  Heartbeat hb;
  auto good = Encode(hb, kHeartbeat, 1);
  auto bad = good;
  bad[bad.size() - 1] ^= 0x5A;
  std::vector<std::uint8_t> stream = {0x00, 0x13};
  stream.insert(stream.end(), bad.begin(), bad.end());
  stream.insert(stream.end(), good.begin(), good.end());
  Decoder d;
  // Fed in two arbitrary pieces.
  auto frames = d.Feed(stream.data(), 5);
  auto more = d.Feed(stream.data() + 5, stream.size() - 5);
  frames.insert(frames.end(), more.begin(), more.end());
  ASSERT_EQ(frames.size(), 1u);
  EXPECT_EQ(frames[0].header.seq, 1);
  EXPECT_GE(d.crc_errors(), 1u);
  EXPECT_TRUE(DecodeHeartbeat(frames[0]).has_value());
}

TEST(Mavlink, LandingTargetHasExtensions) {
  LandingTarget lt;
  lt.x = 1.5f;
  EXPECT_EQ(EncodePayload(lt).size(), 60u);
  ASSERT_NE(FindMessage(kLandingTarget), nullptr);
  EXPECT_EQ(FindMessage(kLandingTarget)->crc_extra, 200);
}

TEST(Mavlink, OneTableForCrcExtraAndLengths) {
  // CRC_EXTRA as ../shared/toolchain.md lists them, and every encoder's
  // payload at the table's full length.
  const std::pair<std::uint32_t, int> extras[] = {{kHeartbeat, 50},
                                                  {kSetPositionTargetLocalNed, 143},
                                                  {kCommandLong, 152},
                                                  {kCommandAck, 143},
                                                  {kLandingTarget, 200}};
  for (const auto& [id, extra] : extras) {
    ASSERT_NE(FindMessage(id), nullptr) << id;
    EXPECT_EQ(FindMessage(id)->crc_extra, extra) << id;
  }
  EXPECT_EQ(FindMessage(999), nullptr);
  EXPECT_EQ(EncodePayload(Heartbeat{}).size(), FindMessage(kHeartbeat)->full_length);
  EXPECT_EQ(EncodePayload(CommandLong{}).size(), FindMessage(kCommandLong)->full_length);
  EXPECT_EQ(EncodePayload(CommandAck{}).size(), FindMessage(kCommandAck)->full_length);
  EXPECT_EQ(EncodePayload(SetPositionTargetLocalNed{}).size(),
            FindMessage(kSetPositionTargetLocalNed)->full_length);
  EXPECT_EQ(EncodePayload(LandingTarget{}).size(), FindMessage(kLandingTarget)->full_length);
  EXPECT_THROW(EncodeFrame({0, 1, 1, 999}, {1, 2}), std::logic_error);
}

TEST(Mavlink, RejectsAFrameLongerThanTheMessage) {
  // A HEARTBEAT claiming 10 payload bytes (full length 9) with a valid CRC.
  std::vector<std::uint8_t> f = {0xFD, 10, 0, 0, 0, 1, 1, 0, 0, 0};
  for (int i = 0; i < 10; ++i) f.push_back(static_cast<std::uint8_t>(i + 1));
  std::uint16_t crc = Crc16(f.data() + 1, f.size() - 1);
  crc = Crc16(&FindMessage(kHeartbeat)->crc_extra, 1, crc);
  f.push_back(static_cast<std::uint8_t>(crc & 0xFF));
  f.push_back(static_cast<std::uint8_t>(crc >> 8));
  Decoder d;
  EXPECT_TRUE(d.Feed(f.data(), f.size()).empty());
}

}  // namespace
}  // namespace skywatch::mavlink
