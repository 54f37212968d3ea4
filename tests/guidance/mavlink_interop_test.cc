// MAVLink 2 interop against an independent implementation: npm node-mavlink
// 2.3.0 (mavlink_interop/peer.mjs, its own generated messages and CRC_EXTRA
// table). Our frames are decoded by it field by field, its frames by ours,
// and `skywatch recover --sim --mavlink udp:...` is decoded live on loopback.
// The npm package is installed by mavlink_interop/install.sh on first use.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "engine/guidance/mavlink.h"
#include "tests/testing/run_command.h"

namespace skywatch::mavlink {
namespace {

using nlohmann::json;

std::string Quote(const std::string& s) { return "'" + s + "'"; }

// Runs a shell command; its stdout, and its exit status in *status.
std::string Shell(const std::string& command, int* status) {
  std::string out;
  FILE* p = ::popen(command.c_str(), "r");
  if (!p) {
    *status = -1;
    return out;
  }
  char buf[4096];
  std::size_t n;
  while ((n = std::fread(buf, 1, sizeof(buf), p)) > 0) out.append(buf, n);
  const int rc = ::pclose(p);
  *status = WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
  return out;
}

struct PeerOutput {
  std::vector<json> packets;
  json summary;
};

class MavlinkInterop : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    int status = 0;
    Shell(Quote(MAVLINK_INTEROP_SRC "/install.sh") + " " + Quote(MAVLINK_INTEROP_DIR), &status);
    installed_ = status == 0;
  }
  void SetUp() override {
    ASSERT_TRUE(installed_) << "mavlink_interop/install.sh failed (npm ci of node-mavlink)";
  }

  // Runs peer.mjs with the arguments; its JSON lines.
  static PeerOutput Peer(const std::string& args) {
    int status = 0;
    const std::string out =
        Shell("node " + Quote(MAVLINK_INTEROP_DIR "/peer.mjs") + " " + args, &status);
    EXPECT_EQ(status, 0) << out;
    PeerOutput r;
    std::size_t start = 0;
    while (start < out.size()) {
      const auto end = out.find('\n', start);
      const std::string line = out.substr(start, end - start);
      start = end == std::string::npos ? out.size() : end + 1;
      if (line.empty()) continue;
      json j = json::parse(line);
      if (j.contains("summary"))
        r.summary = j["summary"];
      else
        r.packets.push_back(std::move(j));
    }
    return r;
  }

  static inline bool installed_ = false;
};

float F(const json& j) { return static_cast<float>(j.get<double>()); }

TEST_F(MavlinkInterop, OurFramesDecodeFieldByFieldInNodeMavlink) {
  Heartbeat hb;  // GCS defaults
  hb.custom_mode = 0x01020304;

  SetPositionTargetLocalNed sp;  // every field distinct, to catch any misordering
  sp.time_boot_ms = 123456;
  sp.x = 1.25f, sp.y = -2.5f, sp.z = 3.75f;
  sp.vx = 0.5f, sp.vy = -0.25f, sp.vz = 0.125f;
  sp.afx = 0.0625f, sp.afy = -0.75f, sp.afz = 9.5f;
  sp.yaw = 1.5f, sp.yaw_rate = -0.375f;
  sp.type_mask = kVelocityAndYawRateMask;
  sp.target_system = 1, sp.target_component = 1;

  CommandLong land;
  land.command = kMavCmdNavLand;
  for (int i = 0; i < 7; ++i) land.param[i] = 0.5f * static_cast<float>(i + 1);
  land.confirmation = 2;

  LandingTarget lt;
  lt.time_usec = 5000000123ULL;  // > 2^32: all 8 bytes matter
  lt.angle_x = 0.25f, lt.angle_y = -0.125f, lt.distance = 4.5f, lt.size_x = 0.3125f,
  lt.size_y = 0.625f;
  lt.target_num = 3;
  lt.x = -1.5f, lt.y = 2.25f, lt.z = 4.0f;
  lt.q[0] = 0.5f, lt.q[1] = -0.5f, lt.q[2] = 0.5f, lt.q[3] = -0.5f;

  CommandAck ack;  // trailing zeros truncated: only command and result on the wire
  ack.command = kMavCmdNavLand;
  ack.result = 4;

  std::vector<std::uint8_t> stream;
  auto add = [&](const std::vector<std::uint8_t>& f) {
    stream.insert(stream.end(), f.begin(), f.end());
  };
  add(Encode(hb, kHeartbeat, 10));
  add(Encode(sp, kSetPositionTargetLocalNed, 11));
  auto corrupt = Encode(sp, kSetPositionTargetLocalNed, 12);
  corrupt[10 + 16] ^= 0x01;  // one bit of vx: the CRC no longer checks
  add(corrupt);
  add(Encode(land, kCommandLong, 13));
  add(Encode(lt, kLandingTarget, 14));
  add(Encode(ack, kCommandAck, 15));

  const std::string dir = testing::MakeTempDir("skywatch_mavlink_interop");
  const std::string file = dir + "/frames.bin";
  std::ofstream(file, std::ios::binary)
      .write(reinterpret_cast<const char*>(stream.data()),
             static_cast<std::streamsize>(stream.size()));
  const PeerOutput r = Peer("decode " + Quote(file));
  std::filesystem::remove_all(dir);

  // node-mavlink rejects the corrupted frame: its acceptance of ours is a
  // real check of our CRC_EXTRA and CRC.
  EXPECT_EQ(r.summary["invalid"], 1) << r.summary;
  ASSERT_EQ(r.packets.size(), 5u) << r.summary;
  const std::vector<std::string> names = {"HEARTBEAT", "SET_POSITION_TARGET_LOCAL_NED",
                                          "COMMAND_LONG", "LANDING_TARGET", "COMMAND_ACK"};
  const std::vector<int> seqs = {10, 11, 13, 14, 15};
  for (std::size_t i = 0; i < names.size(); ++i) {
    EXPECT_EQ(r.packets[i]["name"], names[i]);
    EXPECT_EQ(r.packets[i]["magic"], 0xFD);
    EXPECT_EQ(r.packets[i]["seq"], seqs[i]);
    EXPECT_EQ(r.packets[i]["sysid"], 255);
    EXPECT_EQ(r.packets[i]["compid"], 190);
  }
  const json& h = r.packets[0]["fields"];
  EXPECT_EQ(h["customMode"], 0x01020304);
  EXPECT_EQ(h["type"], 6);       // MAV_TYPE_GCS
  EXPECT_EQ(h["autopilot"], 8);  // MAV_AUTOPILOT_INVALID
  EXPECT_EQ(h["systemStatus"], 4);
  EXPECT_EQ(h["mavlinkVersion"], 3);

  const json& s = r.packets[1]["fields"];
  EXPECT_EQ(s["timeBootMs"], 123456);
  EXPECT_EQ(s["typeMask"], 0x0DC7);
  EXPECT_EQ(s["coordinateFrame"], 8);  // MAV_FRAME_BODY_NED
  EXPECT_EQ(s["targetSystem"], 1);
  EXPECT_EQ(s["targetComponent"], 1);
  const std::map<std::string, float> sp_fields = {{"x", sp.x},
                                                  {"y", sp.y},
                                                  {"z", sp.z},
                                                  {"vx", sp.vx},
                                                  {"vy", sp.vy},
                                                  {"vz", sp.vz},
                                                  {"afx", sp.afx},
                                                  {"afy", sp.afy},
                                                  {"afz", sp.afz},
                                                  {"yaw", sp.yaw},
                                                  {"yawRate", sp.yaw_rate}};
  for (const auto& [name, value] : sp_fields) EXPECT_EQ(F(s[name]), value) << name;

  const json& c = r.packets[2]["fields"];
  EXPECT_EQ(c["command"], 21);  // MAV_CMD_NAV_LAND
  EXPECT_EQ(c["confirmation"], 2);
  EXPECT_EQ(c["targetSystem"], 1);
  for (int i = 0; i < 7; ++i)
    EXPECT_EQ(F(c["_param" + std::to_string(i + 1)]), land.param[i]) << "param" << i + 1;

  const json& l = r.packets[3]["fields"];
  EXPECT_EQ(l["timeUsec"], "5000000123");
  EXPECT_EQ(F(l["angleX"]), lt.angle_x);
  EXPECT_EQ(F(l["angleY"]), lt.angle_y);
  EXPECT_EQ(F(l["distance"]), lt.distance);
  EXPECT_EQ(F(l["sizeX"]), lt.size_x);
  EXPECT_EQ(F(l["sizeY"]), lt.size_y);
  EXPECT_EQ(l["targetNum"], 3);
  EXPECT_EQ(l["frame"], 12);  // MAV_FRAME_BODY_FRD
  EXPECT_EQ(F(l["x"]), lt.x);
  EXPECT_EQ(F(l["y"]), lt.y);
  EXPECT_EQ(F(l["z"]), lt.z);
  ASSERT_EQ(l["q"].size(), 4u);
  for (int i = 0; i < 4; ++i) EXPECT_EQ(F(l["q"][i]), lt.q[i]);
  EXPECT_EQ(l["type"], 2);
  EXPECT_EQ(l["positionValid"], 1);

  EXPECT_EQ(r.packets[4]["payload_length"], 3);  // truncated on the wire, zero-extended back
  const json& a = r.packets[4]["fields"];
  EXPECT_EQ(a["command"], 21);
  EXPECT_EQ(a["result"], 4);
  EXPECT_EQ(a["progress"], 0);
  EXPECT_EQ(a["resultParam2"], 0);
}

std::vector<std::uint8_t> FromHex(const std::string& hex) {
  std::vector<std::uint8_t> b;
  for (std::size_t i = 0; i + 1 < hex.size(); i += 2)
    b.push_back(static_cast<std::uint8_t>(std::stoi(hex.substr(i, 2), nullptr, 16)));
  return b;
}

TEST_F(MavlinkInterop, NodeMavlinkFramesDecodeInOurs) {
  const PeerOutput r = Peer("encode");
  ASSERT_EQ(r.packets.size(), 2u);
  const auto hb_bytes = FromHex(r.packets[0]["hex"].get<std::string>());
  const auto ack_bytes = FromHex(r.packets[1]["hex"].get<std::string>());

  Decoder d;
  auto frames = d.Feed(hb_bytes.data(), hb_bytes.size());
  auto more = d.Feed(ack_bytes.data(), ack_bytes.size());
  frames.insert(frames.end(), more.begin(), more.end());
  ASSERT_EQ(frames.size(), 2u);
  EXPECT_EQ(d.crc_errors(), 0u);
  EXPECT_EQ(frames[0].header.sysid, 1);
  EXPECT_EQ(frames[0].header.compid, 1);
  EXPECT_EQ(frames[0].header.seq, 17);
  const auto hb = DecodeHeartbeat(frames[0]);
  ASSERT_TRUE(hb);
  EXPECT_EQ(hb->type, 2);        // MAV_TYPE_QUADROTOR
  EXPECT_EQ(hb->autopilot, 12);  // MAV_AUTOPILOT_PX4
  EXPECT_EQ(hb->base_mode, 0x89);
  EXPECT_EQ(hb->custom_mode, 6u << 16);
  EXPECT_EQ(hb->system_status, 4);
  EXPECT_EQ(hb->mavlink_version, 3);
  EXPECT_EQ(frames[1].header.seq, 18);
  const auto ack = DecodeCommandAck(frames[1]);
  ASSERT_TRUE(ack);
  EXPECT_EQ(ack->command, kMavCmdNavLand);
  EXPECT_EQ(ack->result, 0);  // MAV_RESULT_ACCEPTED
  EXPECT_EQ(ack->progress, 100);
  EXPECT_EQ(ack->result_param2, -123456);
  EXPECT_EQ(ack->target_system, 255);
  EXPECT_EQ(ack->target_component, 190);

  // The same frames with one payload bit flipped: rejected by our CRC check.
  Decoder bad;
  for (auto bytes : {hb_bytes, ack_bytes}) {
    bytes[10] ^= 0x10;
    EXPECT_TRUE(bad.Feed(bytes.data(), bytes.size()).empty());
  }
  EXPECT_EQ(bad.crc_errors(), 2u);
}

TEST_F(MavlinkInterop, RecoverStreamDecodesLiveInNodeMavlink) {
  const std::string dir = testing::MakeTempDir("skywatch_mavlink_live");
  const std::string report_path = dir + "/report.json";
  const PeerOutput r =
      Peer("listen " + Quote(SKYWATCH_BINARY) +
           " recover --sim --trials 1 --seed 3 --mavlink udp:127.0.0.1:{PORT} --out " +
           Quote(report_path));
  ASSERT_EQ(r.summary["exit_code"], 0) << r.summary;
  const json report = json::parse(std::ifstream(report_path));
  std::filesystem::remove_all(dir);
  ASSERT_EQ(report["landed"], 1);

  // Every datagram one valid frame, none lost on loopback.
  EXPECT_EQ(r.summary["invalid"], 0);
  EXPECT_EQ(r.summary["datagrams"], report["mavlink_frames_sent"]);
  EXPECT_EQ(r.packets.size(), report["mavlink_frames_sent"].get<std::size_t>());

  std::map<std::string, int> count;
  int expected_seq = r.packets.empty() ? 0 : r.packets[0]["seq"].get<int>();
  double max_setpoint_speed = 0.0, max_down = 0.0;
  const json* first_target = nullptr;
  const json* last_target = nullptr;
  for (const json& p : r.packets) {
    const std::string name = p["name"].get<std::string>();
    ++count[name];
    EXPECT_EQ(p["seq"], expected_seq % 256);
    expected_seq = p["seq"].get<int>() + 1;
    const json& f = p["fields"];
    if (name == "HEARTBEAT") {
      EXPECT_EQ(f["type"], 6);
    } else if (name == "SET_POSITION_TARGET_LOCAL_NED") {
      EXPECT_EQ(f["typeMask"], 0x0DC7);
      EXPECT_EQ(f["coordinateFrame"], 8);
      const double vx = f["vx"], vy = f["vy"], vz = f["vz"];
      max_setpoint_speed = std::max(max_setpoint_speed, std::sqrt(vx * vx + vy * vy + vz * vz));
      max_down = std::max(max_down, vz);  // FRD: z down
    } else if (name == "COMMAND_LONG") {
      EXPECT_EQ(f["command"], 21);
    } else if (name == "LANDING_TARGET") {
      EXPECT_EQ(f["frame"], 12);
      EXPECT_EQ(f["positionValid"], 1);
      if (!first_target) first_target = &f;
      last_target = &f;
    } else {
      ADD_FAILURE() << "unexpected message " << p;
    }
  }
  const double duration = report["details"][0]["duration_s"];
  EXPECT_GE(count["HEARTBEAT"], static_cast<int>(duration) - 1);                      // 1 Hz
  EXPECT_GE(count["SET_POSITION_TARGET_LOCAL_NED"], static_cast<int>(duration * 2));  // > 2 Hz
  EXPECT_EQ(count["COMMAND_LONG"], 1);  // one land command per landing
  EXPECT_LE(max_setpoint_speed, report["speed_limit_mps"].get<double>() + 1e-6);
  EXPECT_GT(max_down, 0.1);  // stage 2 descended
  ASSERT_TRUE(first_target && last_target);
  // The first target is the pad (origin) seen from the start, as tracked.
  const json& start = report["details"][0]["start"];
  const double start_range =
      std::hypot(start[0].get<double>(), start[1].get<double>(), start[2].get<double>());
  EXPECT_NEAR((*first_target)["distance"].get<double>(), start_range, 0.3);
  EXPECT_GT((*first_target)["z"].get<double>(), 1.5);        // the pad is below: FRD z > 0
  EXPECT_LT((*last_target)["distance"].get<double>(), 2.0);  // near the land height
}

}  // namespace
}  // namespace skywatch::mavlink
