#pragma once
// A small MAVLink 2 codec for the messages recovery needs (written by us: no
// Debian package). Frame: 0xFD, len, incompat, compat, seq, sysid, compid,
// msgid (3 bytes LE), payload (fields sorted by size, trailing zero bytes
// truncated), CRC-16/MCRF4XX over everything after the magic plus the
// message's CRC_EXTRA. No signing (incompat flags must be 0).
#include <array>
#include <cstdint>
#include <optional>
#include <vector>

namespace skywatch::mavlink {

inline constexpr std::uint8_t kMagicV2 = 0xFD;

enum MessageId : std::uint32_t {
  kHeartbeat = 0,
  kCommandLong = 76,
  kCommandAck = 77,
  kSetPositionTargetLocalNed = 84,
  kLandingTarget = 149,
};

// What the codec knows of a message: its CRC_EXTRA and its payload length
// with the MAVLink 2 extension fields. One table (mavlink.cc) serves the
// encoder (payload size), the CRC and the decoder (zero-extension, longest
// frame accepted). (MAVLink 2 truncation makes a minimum length meaningless
// on decode, so the table has none.)
struct MessageInfo {
  std::uint32_t id;
  std::uint8_t crc_extra;
  std::uint8_t full_length;
};
// The entry of a message id we know; nullptr for others.
const MessageInfo* FindMessage(std::uint32_t msgid);

// CRC-16/MCRF4XX (X.25), as MAVLink uses it.
std::uint16_t Crc16(const std::uint8_t* data, std::size_t n, std::uint16_t crc = 0xFFFF);

struct Heartbeat {
  std::uint32_t custom_mode = 0;
  std::uint8_t type = 6;       // MAV_TYPE_GCS
  std::uint8_t autopilot = 8;  // MAV_AUTOPILOT_INVALID
  std::uint8_t base_mode = 0;
  std::uint8_t system_status = 4;  // MAV_STATE_ACTIVE
  std::uint8_t mavlink_version = 3;
};

// Velocity-only set-point; type_mask ignores position, acceleration and yaw.
struct SetPositionTargetLocalNed {
  std::uint32_t time_boot_ms = 0;
  float x = 0, y = 0, z = 0, vx = 0, vy = 0, vz = 0, afx = 0, afy = 0, afz = 0, yaw = 0,
        yaw_rate = 0;
  std::uint16_t type_mask = 0;
  std::uint8_t target_system = 1, target_component = 1;
  std::uint8_t coordinate_frame = 8;  // MAV_FRAME_BODY_NED
};
// Ignore position (1|2|4), acceleration (64|128|256), yaw (1024); use
// velocity and yaw rate.
inline constexpr std::uint16_t kVelocityAndYawRateMask = 0x0DC7;

struct CommandLong {
  float param[7] = {0, 0, 0, 0, 0, 0, 0};
  std::uint16_t command = 0;
  std::uint8_t target_system = 1, target_component = 1, confirmation = 0;
};
inline constexpr std::uint16_t kMavCmdNavLand = 21;

struct CommandAck {
  std::uint16_t command = 0;
  std::uint8_t result = 0;
  std::uint8_t progress = 0;
  std::int32_t result_param2 = 0;
  std::uint8_t target_system = 0, target_component = 0;
};

struct LandingTarget {
  std::uint64_t time_usec = 0;
  float angle_x = 0, angle_y = 0, distance = 0, size_x = 0, size_y = 0;
  std::uint8_t target_num = 0;
  std::uint8_t frame = 12;  // MAV_FRAME_BODY_FRD
  // MAVLink 2 extension fields:
  float x = 0, y = 0, z = 0;
  float q[4] = {1, 0, 0, 0};
  std::uint8_t type = 2;  // LANDING_TARGET_TYPE_VISION_OTHER
  std::uint8_t position_valid = 1;
};

// Header fields of a frame.
struct FrameHeader {
  std::uint8_t seq = 0, sysid = 255, compid = 190;  // a GCS by default
  std::uint32_t msgid = 0;
};

// Payload (un-truncated, full_length bytes) encoders.
std::vector<std::uint8_t> EncodePayload(const Heartbeat& m);
std::vector<std::uint8_t> EncodePayload(const SetPositionTargetLocalNed& m);
std::vector<std::uint8_t> EncodePayload(const CommandLong& m);
std::vector<std::uint8_t> EncodePayload(const CommandAck& m);
std::vector<std::uint8_t> EncodePayload(const LandingTarget& m);

// A complete MAVLink 2 frame (payload truncated, CRC appended).
std::vector<std::uint8_t> EncodeFrame(FrameHeader header, std::vector<std::uint8_t> payload);
template <typename Message>
std::vector<std::uint8_t> Encode(const Message& m, std::uint32_t msgid, std::uint8_t seq,
                                 std::uint8_t sysid = 255, std::uint8_t compid = 190) {
  return EncodeFrame({seq, sysid, compid, msgid}, EncodePayload(m));
}

// A decoded frame: header and the payload zero-extended to its full length.
struct DecodedFrame {
  FrameHeader header;
  std::vector<std::uint8_t> payload;
};

// Incremental decoder: feed bytes, get frames whose CRC checks. Bytes that do
// not form a valid frame are skipped and counted.
class Decoder {
 public:
  std::vector<DecodedFrame> Feed(const std::uint8_t* data, std::size_t n);
  std::uint64_t crc_errors() const { return crc_errors_; }
  std::uint64_t skipped_bytes() const { return skipped_bytes_; }

 private:
  std::vector<std::uint8_t> buffer_;
  std::uint64_t crc_errors_ = 0;
  std::uint64_t skipped_bytes_ = 0;
};

std::optional<Heartbeat> DecodeHeartbeat(const DecodedFrame& f);
std::optional<CommandAck> DecodeCommandAck(const DecodedFrame& f);

}  // namespace skywatch::mavlink
