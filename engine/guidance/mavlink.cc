#include "engine/guidance/mavlink.h"

#include <cstring>
#include <stdexcept>
#include <string>

namespace skywatch::mavlink {
namespace {

// Little-endian field writer.
class Writer {
 public:
  template <typename T>
  Writer& Put(T v) {
    std::uint8_t b[sizeof(T)];
    std::memcpy(b, &v, sizeof(T));  // x86-64 and ARM are little-endian
    bytes_.insert(bytes_.end(), b, b + sizeof(T));
    return *this;
  }
  std::vector<std::uint8_t> Take() { return std::move(bytes_); }

 private:
  std::vector<std::uint8_t> bytes_;
};

template <typename T>
T Get(const std::vector<std::uint8_t>& p, std::size_t offset) {
  T v{};
  if (offset + sizeof(T) <= p.size()) std::memcpy(&v, p.data() + offset, sizeof(T));
  return v;
}

constexpr MessageInfo kMessages[] = {
    {kHeartbeat, 50, 9},       {kCommandLong, 152, 33},
    {kCommandAck, 143, 10},    {kSetPositionTargetLocalNed, 143, 53},
    {kLandingTarget, 200, 60},
};

// The writer's bytes, checked against the table's full length.
std::vector<std::uint8_t> Finish(Writer& w, std::uint32_t msgid) {
  std::vector<std::uint8_t> p = w.Take();
  const MessageInfo* info = FindMessage(msgid);
  if (!info || p.size() != info->full_length)
    throw std::logic_error("mavlink: payload size of message " + std::to_string(msgid) +
                           " disagrees with the message table");
  return p;
}

}  // namespace

const MessageInfo* FindMessage(std::uint32_t msgid) {
  for (const MessageInfo& m : kMessages)
    if (m.id == msgid) return &m;
  return nullptr;
}

std::uint16_t Crc16(const std::uint8_t* data, std::size_t n, std::uint16_t crc) {
  for (std::size_t i = 0; i < n; ++i) {
    std::uint8_t tmp = data[i] ^ static_cast<std::uint8_t>(crc & 0xFF);
    tmp ^= static_cast<std::uint8_t>(tmp << 4);
    crc = static_cast<std::uint16_t>((crc >> 8) ^ (tmp << 8) ^ (tmp << 3) ^ (tmp >> 4));
  }
  return crc;
}

std::vector<std::uint8_t> EncodePayload(const Heartbeat& m) {
  Writer w;
  w.Put(m.custom_mode).Put(m.type).Put(m.autopilot).Put(m.base_mode).Put(m.system_status);
  w.Put(m.mavlink_version);
  return Finish(w, kHeartbeat);
}

std::vector<std::uint8_t> EncodePayload(const SetPositionTargetLocalNed& m) {
  Writer w;
  w.Put(m.time_boot_ms);
  for (float f : {m.x, m.y, m.z, m.vx, m.vy, m.vz, m.afx, m.afy, m.afz, m.yaw, m.yaw_rate})
    w.Put(f);
  w.Put(m.type_mask).Put(m.target_system).Put(m.target_component).Put(m.coordinate_frame);
  return Finish(w, kSetPositionTargetLocalNed);
}

std::vector<std::uint8_t> EncodePayload(const CommandLong& m) {
  Writer w;
  for (float f : m.param) w.Put(f);
  w.Put(m.command).Put(m.target_system).Put(m.target_component).Put(m.confirmation);
  return Finish(w, kCommandLong);
}

std::vector<std::uint8_t> EncodePayload(const CommandAck& m) {
  Writer w;
  w.Put(m.command).Put(m.result).Put(m.progress).Put(m.result_param2).Put(m.target_system);
  w.Put(m.target_component);
  return Finish(w, kCommandAck);
}

std::vector<std::uint8_t> EncodePayload(const LandingTarget& m) {
  Writer w;
  w.Put(m.time_usec);
  for (float f : {m.angle_x, m.angle_y, m.distance, m.size_x, m.size_y}) w.Put(f);
  w.Put(m.target_num).Put(m.frame);
  for (float f : {m.x, m.y, m.z, m.q[0], m.q[1], m.q[2], m.q[3]}) w.Put(f);
  w.Put(m.type).Put(m.position_valid);
  return Finish(w, kLandingTarget);
}

std::vector<std::uint8_t> EncodeFrame(FrameHeader h, std::vector<std::uint8_t> payload) {
  while (payload.size() > 1 && payload.back() == 0) payload.pop_back();  // MAVLink 2 truncation
  std::vector<std::uint8_t> f;
  f.reserve(12 + payload.size());
  f.push_back(kMagicV2);
  f.push_back(static_cast<std::uint8_t>(payload.size()));
  f.push_back(0);  // incompat flags
  f.push_back(0);  // compat flags
  f.push_back(h.seq);
  f.push_back(h.sysid);
  f.push_back(h.compid);
  f.push_back(static_cast<std::uint8_t>(h.msgid & 0xFF));
  f.push_back(static_cast<std::uint8_t>((h.msgid >> 8) & 0xFF));
  f.push_back(static_cast<std::uint8_t>((h.msgid >> 16) & 0xFF));
  f.insert(f.end(), payload.begin(), payload.end());
  std::uint16_t crc = Crc16(f.data() + 1, f.size() - 1);
  const MessageInfo* info = FindMessage(h.msgid);
  if (!info)
    throw std::logic_error("mavlink: cannot encode unknown message " + std::to_string(h.msgid));
  crc = Crc16(&info->crc_extra, 1, crc);
  f.push_back(static_cast<std::uint8_t>(crc & 0xFF));
  f.push_back(static_cast<std::uint8_t>(crc >> 8));
  return f;
}

std::vector<DecodedFrame> Decoder::Feed(const std::uint8_t* data, std::size_t n) {
  buffer_.insert(buffer_.end(), data, data + n);
  std::vector<DecodedFrame> out;
  std::size_t i = 0;
  while (true) {
    while (i < buffer_.size() && buffer_[i] != kMagicV2) {
      ++i;
      ++skipped_bytes_;
    }
    if (buffer_.size() - i < 12) break;
    const std::size_t len = buffer_[i + 1];
    const std::size_t total = 12 + len;
    if (buffer_.size() - i < total) break;
    const std::uint8_t* f = buffer_.data() + i;
    const std::uint32_t msgid = f[7] | (f[8] << 8) | (f[9] << 16);
    const MessageInfo* info = FindMessage(msgid);
    std::uint16_t crc = Crc16(f + 1, 9 + len);
    if (info) crc = Crc16(&info->crc_extra, 1, crc);
    const std::uint16_t got = static_cast<std::uint16_t>(f[10 + len] | (f[11 + len] << 8));
    if (!info || f[2] != 0 || crc != got || len > info->full_length) {
      // Unknown message, signed frame, corrupt or too long: resynchronise one byte on.
      if (info && crc != got) ++crc_errors_;
      ++i;
      ++skipped_bytes_;
      continue;
    }
    DecodedFrame d;
    d.header = {f[4], f[5], f[6], msgid};
    d.payload.assign(f + 10, f + 10 + len);
    d.payload.resize(info->full_length, 0);  // MAVLink 2 zero-extension
    out.push_back(std::move(d));
    i += total;
  }
  buffer_.erase(buffer_.begin(), buffer_.begin() + static_cast<std::ptrdiff_t>(i));
  return out;
}

std::optional<Heartbeat> DecodeHeartbeat(const DecodedFrame& f) {
  if (f.header.msgid != kHeartbeat) return std::nullopt;
  Heartbeat m;
  m.custom_mode = Get<std::uint32_t>(f.payload, 0);
  m.type = Get<std::uint8_t>(f.payload, 4);
  m.autopilot = Get<std::uint8_t>(f.payload, 5);
  m.base_mode = Get<std::uint8_t>(f.payload, 6);
  m.system_status = Get<std::uint8_t>(f.payload, 7);
  m.mavlink_version = Get<std::uint8_t>(f.payload, 8);
  return m;
}

std::optional<CommandAck> DecodeCommandAck(const DecodedFrame& f) {
  if (f.header.msgid != kCommandAck) return std::nullopt;
  CommandAck m;
  m.command = Get<std::uint16_t>(f.payload, 0);
  m.result = Get<std::uint8_t>(f.payload, 2);
  m.progress = Get<std::uint8_t>(f.payload, 3);
  m.result_param2 = Get<std::int32_t>(f.payload, 4);
  m.target_system = Get<std::uint8_t>(f.payload, 8);
  m.target_component = Get<std::uint8_t>(f.payload, 9);
  return m;
}

}  // namespace skywatch::mavlink
