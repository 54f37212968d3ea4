// skywatch export cot|sapient|asterix, decoded by implementations that are
// not ours (issue 19, docs/c2.md "Tests"): CoT by @tak-ps/node-cot plus an
// XML well-formedness check (Python's expat), SAPIENT by protobufjs with the
// official BSI Flex 335 v2.0 .proto files, ASTERIX CAT062 by tshark's
// dissector. Positions taken back to the site frame are compared with the
// tracks.csv rows: within 0.01 m for CoT and SAPIENT, within the LSBs of the
// items for ASTERIX. Without the decoders the tests skip with one line,
// unless the build requires them (SKYWATCH_WEB_TESTS=ON, as in CI).
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <regex>
#include <set>
#include <sstream>

#include "engine/c2/utc_time.h"
#include "engine/core/observation.h"
#include "engine/core/target_class.h"
#include "engine/geo/site_frame.h"
#include "engine/io/csv_io.h"
#include "tests/testing/run_command.h"

namespace skywatch {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using testing::RunSkywatch;

const GeodeticPoint kSite{51.1789, -1.8262, 100.0};
const char* kEpoch = "2026-06-01T12:00:00Z";

struct Shell {
  int status = -1;
  std::string out;
};

std::string Quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

// Runs a command line through /bin/sh; stdout captured, stderr to `err_file`.
Shell RunShell(const std::string& command, const std::string& err_file) {
  Shell r;
  FILE* p = popen((command + " 2>" + Quote(err_file)).c_str(), "r");
  if (p == nullptr) return r;
  char buf[4096];
  std::size_t n;
  while ((n = fread(buf, 1, sizeof buf, p)) > 0) r.out.append(buf, n);
  const int st = pclose(p);
  r.status = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  return r;
}

std::string ReadText(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

bool OnPath(const std::string& tool) {
  return std::system(("command -v " + tool + " >/dev/null 2>&1").c_str()) == 0;
}

// "" when every decoder is there, else what is missing.
std::string MissingDecoders() {
  std::string missing;
  for (const char* tool : {"node", "python3", "tshark"})
    if (!OnPath(tool)) missing += std::string(missing.empty() ? "" : ", ") + tool;
  for (const char* pkg : {"@tak-ps/node-cot", "protobufjs"}) {
    if (!fs::exists(fs::path(SKYWATCH_WEB_DIR) / "node_modules" / pkg))
      missing += std::string(missing.empty() ? "" : ", ") + "web/node_modules/" + pkg;
  }
  return missing;
}

// The ECEF directions of east, north and up at a geodetic position (the
// formulas of ../shared/reference/c2/README.md, not GeographicLib), as columns.
Eigen::Matrix3d EcefFromEnu(double lat_deg, double lon_deg) {
  const double f = lat_deg * M_PI / 180, l = lon_deg * M_PI / 180;
  Eigen::Matrix3d m;
  m.col(0) << -std::sin(l), std::cos(l), 0;
  m.col(1) << -std::sin(f) * std::cos(l), -std::sin(f) * std::sin(l), std::cos(f);
  m.col(2) << std::cos(f) * std::cos(l), std::cos(f) * std::sin(l), std::sin(f);
  return m;
}

// A row's site-frame velocity in east/north/up at the target (lat, lon).
Eigen::Vector3d VelocityAtTarget(const TrackRow& row, double lat_deg, double lon_deg) {
  return EcefFromEnu(lat_deg, lon_deg).transpose() * EcefFromEnu(kSite.lat_deg, kSite.lon_deg) *
         Eigen::Vector3d(row.vx, row.vy, row.vz);
}

double AngleDifferenceDeg(double a, double b) {
  double d = std::fmod(a - b, 360.0);
  if (d > 180) d -= 360;
  if (d < -180) d += 360;
  return std::abs(d);
}

#define REQUIRE_DECODERS()                                                             \
  do {                                                                                 \
    const std::string missing = MissingDecoders();                                     \
    if (!missing.empty()) {                                                            \
      if (SKYWATCH_C2_DECODERS_REQUIRED) FAIL() << "C2 decoders missing: " << missing; \
      GTEST_SKIP() << "C2 decoders missing (" << missing                               \
                   << "): deploy/install-deps.sh and deploy/install-web-deps.sh";      \
    }                                                                                  \
  } while (0)

class C2Export : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = testing::MakeTempDir("c2-export");
    rig_ = Write("rig.json", RigText(true));
    // Three tracks over six frame sets at 25 Hz: near the origin, 2.6 km
    // south-east, 6.9 km north-west and 950 m up (where north at the target
    // is 0.07 deg off the site's y axis), one that starts late.
    std::vector<TrackRow> rows;
    for (int f = 0; f < 6; ++f) {
      const double t = 3.0 + 0.04 * f;
      auto add = [&](TrackId id, double x, double y, double z, double vx, double vy, double vz,
                     TargetClass c, double score) {
        rows.push_back(
            TrackRow{f, t, id, x + vx * t, y + vy * t, z + vz * t, vx, vy, vz, c, score});
      };
      // Each track with its class: a drone, a bird, one without class evidence.
      add(1, 12.25, -7.5, 35.0, 4.0, 3.0, 0.5, TargetClass::kDrone, 0.82 + 0.01 * f);
      add(2, 1234.567, -2345.678, 87.125, -12.0, 0.0, -1.25, TargetClass::kBird, 0.7);
      if (f >= 2) add(7, -4800.0, 4900.0, 950.0, 0.0, 25.0, 0.0, TargetClass::kUnknown, 1.0);
    }
    tracks_ = dir_ + "/tracks.csv";
    WriteTracks(tracks_, rows);
    rows_ = ReadTracks(tracks_);  // what export reads: the file's rounding
  }
  void TearDown() override { fs::remove_all(dir_); }

  static std::string RigText(bool with_site) {
    std::string site =
        with_site
            ? R"("site": {"name": "range", "lat_deg": 51.1789, "lon_deg": -1.8262, "alt_m": 100.0},)"
            : "";
    return "{\"version\": 1, " + site + R"( "cameras": [
      {"id": "cam1", "model": "pinhole", "width": 640, "height": 480,
       "intrinsics": {"fx": 500, "fy": 500, "cx": 320, "cy": 240},
       "pose": {"R_wc": [1,0,0, 0,1,0, 0,0,1], "t_wc": [0,0,0]}}]})";
  }
  std::string Write(const std::string& name, const std::string& text) {
    const std::string path = dir_ + "/" + name;
    std::ofstream(path) << text;
    return path;
  }
  testing::CommandResult Export(const std::string& format, const std::string& out,
                                std::vector<std::string> extra = {}) {
    std::vector<std::string> args{"export", format,    "--rig", rig_,    "--tracks",
                                  tracks_,  "--epoch", kEpoch,  "--out", out};
    args.insert(args.end(), extra.begin(), extra.end());
    return RunSkywatch(args);
  }
  double Epoch() const { return static_cast<double>(*c2::ParseUtcIso8601(kEpoch)) * 1e-9; }
  const TrackRow& Row(std::size_t i) const { return rows_.at(i); }
  static double Distance(const Eigen::Vector3d& p, const TrackRow& r) {
    return (p - Eigen::Vector3d(r.x, r.y, r.z)).norm();
  }

  std::string dir_, rig_, tracks_;
  std::vector<TrackRow> rows_;
  geo::SiteFrame site_{kSite};
};

TEST_F(C2Export, CotDecodedByNodeCotAgreesWithTheTracks) {
  REQUIRE_DECODERS();
  const std::string out = dir_ + "/tracks.cot";
  const auto r = Export("cot", out, {"--affiliation", "h"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  // Well-formed XML, every line (node-cot accepts a truncated document).
  const std::string wf =
      "python3 -c \"import sys,xml.etree.ElementTree as E; "
      "[E.fromstring(l) for l in open(sys.argv[1],'rb').read().splitlines()]\" ";
  EXPECT_EQ(RunShell(wf + Quote(out), dir_ + "/wf.err").status, 0) << ReadText(dir_ + "/wf.err");
  const Shell d = RunShell("node " + Quote(std::string(SKYWATCH_C2_SCRIPTS) + "/decode_cot.mjs") +
                               " " + Quote(SKYWATCH_WEB_DIR) + " " + Quote(out),
                           dir_ + "/cot.err");
  ASSERT_EQ(d.status, 0) << ReadText(dir_ + "/cot.err");
  std::istringstream lines(d.out);
  std::string line;
  std::size_t i = 0;
  double worst = 0;
  std::set<std::string> uids;
  while (std::getline(lines, line)) {
    const json e = json::parse(line);
    const TrackRow& row = Row(i++);
    EXPECT_EQ(e["uid"], "skywatch-track-" + std::to_string(row.track_id));
    uids.insert(e["uid"].get<std::string>());
    // The class: a drone is a rotary-wing UAV (MIL-STD-2525 A-M-H-Q), every
    // class and its probability in the remarks.
    EXPECT_EQ(e["type"], row.target_class == TargetClass::kDrone ? "a-h-A-M-H-Q" : "a-h-A");
    char p[16];
    std::snprintf(p, sizeof p, "%.2f", row.class_score);
    EXPECT_NE(e["remarks"].get<std::string>().find(std::string("class ") +
                                                   TargetClassName(row.target_class) + " p=" + p),
              std::string::npos)
        << line;
    EXPECT_EQ(e["how"], "m-f");
    EXPECT_NEAR(e["time_ms"].get<double>(), (Epoch() + row.t) * 1000, 1.0);
    EXPECT_EQ(e["start_ms"], e["time_ms"]);
    EXPECT_EQ(e["stale_ms"].get<double>() - e["time_ms"].get<double>(), 5000);
    const Eigen::Vector3d back =
        site_.ToSite({e["lat"].get<double>(), e["lon"].get<double>(), e["hae"].get<double>()});
    worst = std::max(worst, Distance(back, row));
    EXPECT_LT(Distance(back, row), 0.01) << line;
    // Course and speed in the target's east-north plane (0.07 deg from the
    // site's axes at 6.9 km): printed to 0.01 deg and 1 mm/s.
    const Eigen::Vector3d v = VelocityAtTarget(row, e["lat"], e["lon"]);
    EXPECT_NEAR(e["speed"].get<double>(), std::hypot(v.x(), v.y()), 0.0006);
    const double course = std::atan2(v.x(), v.y()) * 180 / M_PI;
    EXPECT_LT(AngleDifferenceDeg(e["course"].get<double>(), course), 0.006) << line;
    EXPECT_EQ(e["ce"], 9999999.0);  // tracks.csv has no covariance: unknown
  }
  EXPECT_EQ(i, rows_.size());
  EXPECT_EQ(uids.size(), 3u);
  std::cout << "cot: " << i << " events, worst site-frame error " << worst << " m\n";
  // The checks can fail: a cut event is not well-formed, a point without lat is rejected.
  const std::string text = ReadText(out);
  const std::string cut = Write("cut.cot", text.substr(0, text.find("</event>")) + "\n");
  EXPECT_NE(RunShell(wf + Quote(cut), dir_ + "/wf2.err").status, 0);
  std::string no_lat = text.substr(0, text.find('\n') + 1);
  no_lat.replace(no_lat.find(" lat=\""), 6, " lax=\"");
  const std::string bad = Write("bad.cot", no_lat);
  EXPECT_NE(RunShell("node " + Quote(std::string(SKYWATCH_C2_SCRIPTS) + "/decode_cot.mjs") + " " +
                         Quote(SKYWATCH_WEB_DIR) + " " + Quote(bad),
                     dir_ + "/bad.err")
                .status,
            0);
}

TEST_F(C2Export, SapientDecodedByProtobufjsWithTheOfficialProtos) {
  REQUIRE_DECODERS();
  const std::string out = dir_ + "/tracks.sapient";
  const std::string node_id = "3f2c6a1e-8b7d-4c2a-9e10-5b6f7a8c9d01";
  const auto r = Export("sapient", out, {"--node-id", node_id});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string protos = std::string(SKYWATCH_SHARED_DIR) + "/reference/c2/sapient";
  const Shell d =
      RunShell("node " + Quote(std::string(SKYWATCH_C2_SCRIPTS) + "/decode_sapient.cjs") + " " +
                   Quote(SKYWATCH_WEB_DIR) + " " + Quote(protos) + " " + Quote(out),
               dir_ + "/sapient.err");
  ASSERT_EQ(d.status, 0) << ReadText(dir_ + "/sapient.err");
  std::istringstream lines(d.out);
  std::string line;
  std::size_t i = 0;
  double worst = 0;
  const std::regex ulid("[0-7][0-9A-HJKMNP-TV-Z]{25}");
  std::map<TrackId, std::string> object_ids;
  std::set<std::string> report_ids, distinct_objects;
  while (std::getline(lines, line)) {
    const json m = json::parse(line);
    const TrackRow& row = Row(i++);
    EXPECT_EQ(m["node_id"], node_id);
    EXPECT_EQ(m["content"], "detection_report");
    const double sent = std::stod(m["timestamp"]["seconds"].get<std::string>()) +
                        m["timestamp"].value("nanos", 0) * 1e-9;
    EXPECT_NEAR(sent - Epoch(), row.t, 1e-6);
    const json& dr = m["detection_report"];
    EXPECT_TRUE(std::regex_match(dr["report_id"].get<std::string>(), ulid));
    EXPECT_TRUE(std::regex_match(dr["object_id"].get<std::string>(), ulid));
    const std::string object_id = dr["object_id"].get<std::string>();
    EXPECT_TRUE(report_ids.insert(dr["report_id"].get<std::string>()).second) << "repeated";
    auto [it, first] = object_ids.emplace(row.track_id, object_id);
    EXPECT_EQ(it->second, object_id) << "object id changed for track " << row.track_id;
    if (first) distinct_objects.insert(object_id);
    const json& loc = dr["location"];
    EXPECT_EQ(loc["coordinate_system"], "LOCATION_COORDINATE_SYSTEM_LAT_LNG_DEG_M");
    EXPECT_EQ(loc["datum"], "LOCATION_DATUM_WGS84_E");
    const Eigen::Vector3d back = site_.ToSite(
        {loc["y"].get<double>(), loc["x"].get<double>(), loc["z"].get<double>()});  // x is lon
    worst = std::max(worst, Distance(back, row));
    EXPECT_LT(Distance(back, row), 0.01) << line;
    // The class in the standard's taxonomy, with its probability.
    ASSERT_EQ(dr["classification"].size(), 1u) << line;
    const json& c = dr["classification"][0];
    const char* type = row.target_class == TargetClass::kDrone  ? "Air Vehicle"
                       : row.target_class == TargetClass::kBird ? "Animal"
                                                                : "Unknown";
    EXPECT_EQ(c["type"], type);
    EXPECT_NEAR(c["confidence"].get<double>(), row.class_score, 1e-6);
    if (row.target_class == TargetClass::kDrone) {
      EXPECT_EQ(c["sub_class"][0]["type"], "UAV Rotary Wing");
    }
    const json& v = dr["enu_velocity"];
    const Eigen::Vector3d expected = VelocityAtTarget(row, loc["y"], loc["x"]);
    EXPECT_NEAR(v.value("east_rate", 0.0), expected.x(), 1e-6);
    EXPECT_NEAR(v.value("north_rate", 0.0), expected.y(), 1e-6);
    EXPECT_NEAR(v.value("up_rate", 0.0), expected.z(), 1e-6);
  }
  EXPECT_EQ(i, rows_.size());
  EXPECT_EQ(distinct_objects.size(), 3u);
  std::cout << "sapient: " << i << " messages, worst site-frame error " << worst << " m\n";
  // The decoder can fail: a cut stream is rejected.
  const std::string bytes = ReadText(out);
  const std::string cut = Write("cut.sapient", bytes.substr(0, bytes.size() - 3));
  EXPECT_NE(RunShell("node " + Quote(std::string(SKYWATCH_C2_SCRIPTS) + "/decode_sapient.cjs") +
                         " " + Quote(SKYWATCH_WEB_DIR) + " " + Quote(protos) + " " + Quote(cut),
                     dir_ + "/cut.err")
                .status,
            0);
}

// One UDP datagram per data block, as the live output sends them, in a pcap.
void WritePcap(const std::string& path, const std::vector<std::string>& payloads) {
  std::ofstream o(path, std::ios::binary);
  auto le32 = [&](std::uint32_t v) { o.write(reinterpret_cast<const char*>(&v), 4); };
  auto le16 = [&](std::uint16_t v) { o.write(reinterpret_cast<const char*>(&v), 2); };
  le32(0xA1B2C3D4);
  le16(2);
  le16(4);
  le32(0);
  le32(0);
  le32(65535);
  le32(1);  // Ethernet
  std::uint32_t second = 1780315200;
  for (const std::string& p : payloads) {
    std::string udp, ip, frame;
    auto be16 = [](std::string& s, unsigned v) {
      s.push_back(static_cast<char>(v >> 8));
      s.push_back(static_cast<char>(v & 0xFF));
    };
    be16(udp, 40000);
    be16(udp, 8600);
    be16(udp, 8 + static_cast<unsigned>(p.size()));
    be16(udp, 0);
    udp += p;
    ip = std::string("\x45\x00", 2);
    be16(ip, 20 + static_cast<unsigned>(udp.size()));
    ip += std::string("\x00\x01\x00\x00\x40\x11\x00\x00\x7f\x00\x00\x01\x7f\x00\x00\x01", 16);
    std::uint32_t sum = 0;
    for (std::size_t i = 0; i < 20; i += 2)
      sum += (static_cast<unsigned char>(ip[i]) << 8) | static_cast<unsigned char>(ip[i + 1]);
    while (sum >> 16) sum = (sum & 0xFFFF) + (sum >> 16);
    ip[10] = static_cast<char>((~sum >> 8) & 0xFF);
    ip[11] = static_cast<char>(~sum & 0xFF);
    frame = std::string(12, '\0') + std::string("\x08\x00", 2) + ip + udp;
    le32(second++);
    le32(0);
    le32(static_cast<std::uint32_t>(frame.size()));
    le32(static_cast<std::uint32_t>(frame.size()));
    o.write(frame.data(), static_cast<std::streamsize>(frame.size()));
  }
}

// Splits a file of back-to-back CAT062 data blocks by their LEN.
std::vector<std::string> Blocks(const std::string& bytes) {
  std::vector<std::string> out;
  for (std::size_t at = 0; at + 3 <= bytes.size();) {
    const std::size_t len = (static_cast<unsigned char>(bytes[at + 1]) << 8) |
                            static_cast<unsigned char>(bytes[at + 2]);
    if (len < 3 || at + len > bytes.size()) break;
    out.push_back(bytes.substr(at, len));
    at += len;
  }
  return out;
}

std::vector<double> Numbers(const std::string& field) {
  std::vector<double> v;
  std::stringstream ss(field);
  std::string item;
  while (std::getline(ss, item, ',')) v.push_back(std::stod(item));
  return v;
}

TEST_F(C2Export, AsterixDissectedByTsharkAgreesWithinTheResolution) {
  REQUIRE_DECODERS();
  const std::string out = dir_ + "/tracks.ast";
  const auto r = Export("asterix", out, {"--sac", "25", "--sic", "100"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string bytes = ReadText(out);
  const auto blocks = Blocks(bytes);
  ASSERT_EQ(blocks.size(), 6u);  // one per frame set
  std::size_t total = 0;
  for (const auto& b : blocks) total += b.size();
  EXPECT_EQ(total, bytes.size());
  const std::string pcap = dir_ + "/tracks.pcap";
  WritePcap(pcap, blocks);
  const std::string tshark = "tshark -n -r " + Quote(pcap) + " -d udp.port==8600,asterix ";
  const Shell v = RunShell(tshark + "-V", dir_ + "/v.err");
  ASSERT_EQ(v.status, 0) << ReadText(dir_ + "/v.err");
  EXPECT_EQ(v.out.find("Malformed"), std::string::npos);
  EXPECT_EQ(v.out.find("Expert Info"), std::string::npos);
  const Shell f =
      RunShell(tshark +
                   "-T fields -E separator=';' -E aggregator=',' -e asterix.category "
                   "-e asterix.062_010_SAC -e asterix.062_010_SIC -e asterix.062_040_VALUE "
                   "-e asterix.062_070_VALUE -e asterix.062_105_LAT -e asterix.062_105_LON "
                   "-e asterix.062_130_VALUE -e asterix.062_185_VX -e asterix.062_185_VY",
               dir_ + "/f.err");
  ASSERT_EQ(f.status, 0) << ReadText(dir_ + "/f.err");
  const double lsb_deg = 180.0 / 33554432.0, ft = 0.3048;
  std::istringstream lines(f.out);
  std::string line;
  std::size_t i = 0;
  double worst_h = 0, worst_v = 0;
  while (std::getline(lines, line)) {
    std::vector<std::string> c;
    std::stringstream ss(line);
    std::string cell;
    while (std::getline(ss, cell, ';')) c.push_back(cell);
    ASSERT_EQ(c.size(), 10u) << line;
    EXPECT_EQ(c[0].substr(0, 2), "62");
    const auto track = Numbers(c[3]), tod = Numbers(c[4]), lat = Numbers(c[5]), lon = Numbers(c[6]),
               alt_ft = Numbers(c[7]), vx = Numbers(c[8]), vy = Numbers(c[9]);
    for (std::size_t k = 0; k < track.size(); ++k) {
      const TrackRow& row = Row(i++);
      EXPECT_EQ(std::stoi(c[1].substr(0, c[1].find(',')), nullptr, 0), 25);
      EXPECT_EQ(static_cast<TrackId>(track[k]), row.track_id);
      EXPECT_NEAR(tod[k], std::fmod(Epoch() + row.t, 86400.0), 0.5 / 128 + 1e-9);
      const GeodeticPoint truth = site_.ToGeodetic({row.x, row.y, row.z});
      EXPECT_NEAR(lat[k], truth.lat_deg, lsb_deg / 2 + 1e-12);
      EXPECT_NEAR(lon[k], truth.lon_deg, lsb_deg / 2 + 1e-12);
      EXPECT_NEAR(alt_ft[k] * ft, truth.alt_m, 6.25 * ft / 2 + 1e-9);
      const Eigen::Vector3d v = VelocityAtTarget(row, lat[k], lon[k]);
      EXPECT_NEAR(vx[k], v.x(), 0.125 + 1e-9);  // east, north at the target, 0.25 m/s LSB
      EXPECT_NEAR(vy[k], v.y(), 0.125 + 1e-9);
      const Eigen::Vector3d back = site_.ToSite({lat[k], lon[k], alt_ft[k] * ft});
      const Eigen::Vector3d d = back - Eigen::Vector3d(row.x, row.y, row.z);
      worst_h = std::max(worst_h, std::hypot(d.x(), d.y()));
      worst_v = std::max(worst_v, std::abs(d.z()));
      // Half an LSB each way: 0.30 m north, 0.19 m east, 0.95 m of height.
      EXPECT_LT(std::hypot(d.x(), d.y()), 0.36);
      EXPECT_LT(std::abs(d.z()), 0.96);
    }
  }
  EXPECT_EQ(i, rows_.size());
  std::cout << "asterix: " << i << " records in " << blocks.size()
            << " blocks, worst site-frame error " << worst_h << " m horizontal, " << worst_v
            << " m vertical\n";
  // The dissector can fail: a block cut inside a record is malformed.
  WritePcap(dir_ + "/cut.pcap", {blocks[0].substr(0, blocks[0].size() - 5)});
  const Shell cut =
      RunShell("tshark -n -r " + Quote(dir_ + "/cut.pcap") + " -V", dir_ + "/cut.err");
  EXPECT_NE(cut.out.find("Malformed"), std::string::npos);
}

TEST_F(C2Export, BadInputIsExit2WithOneLineAndNoOutput) {
  const std::string out = dir_ + "/never.out";
  auto expect_exit2 = [&](const testing::CommandResult& r, const std::string& says) {
    EXPECT_EQ(r.exit_code, 2) << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_NE(r.err.find(says), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(out));
  };
  expect_exit2(Export("kml", out), "unknown format 'kml'");
  expect_exit2(Export("cot", out, {"--affiliation", "x"}), "affiliation");
  expect_exit2(Export("sapient", out, {"--node-id", "NODE-1"}), "node_id");
  expect_exit2(Export("asterix", out, {"--sic", "300"}), "sic");
  expect_exit2(RunSkywatch({"export", "cot", "--rig", rig_, "--tracks", tracks_, "--epoch",
                            "2026-06-01 12:00", "--out", out}),
               "--epoch: '2026-06-01 12:00' is not an ISO 8601 UTC time");
  const std::string no_site = Write("no_site.json", RigText(false));
  expect_exit2(RunSkywatch({"export", "asterix", "--rig", no_site, "--tracks", tracks_, "--epoch",
                            kEpoch, "--out", out}),
               "no_site.json: site: the rig has no site origin");
  std::string far = RigText(true);
  far.replace(far.find("51.1789"), 7, "95.0");
  const std::string bad_site = Write("bad_site.json", far);
  expect_exit2(RunSkywatch({"export", "cot", "--rig", bad_site, "--tracks", tracks_, "--epoch",
                            kEpoch, "--out", out}),
               "bad_site.json: site.lat_deg: out of range");
  const std::string bad_tracks =
      Write("bad.csv", "frame,t,track_id,x,y,z,vx,vy,vz\n0,0,1,x,0,0,0,0,0\n");
  expect_exit2(RunSkywatch({"export", "cot", "--rig", rig_, "--tracks", bad_tracks, "--epoch",
                            kEpoch, "--out", out}),
               "bad.csv:2");
}

TEST_F(C2Export, AnExistingOutputIsReplacedWhole) {
  const std::string out = Write("old.cot", "old contents\n");
  ASSERT_EQ(Export("cot", out).exit_code, 0);
  const std::string text = ReadText(out);
  EXPECT_EQ(text.find("old contents"), std::string::npos);
  EXPECT_EQ(static_cast<std::size_t>(std::count(text.begin(), text.end(), '\n')), rows_.size());
  // A failing export leaves it as it was.
  EXPECT_EQ(Export("cot", out, {"--stale-s", "-1"}).exit_code, 2);
  EXPECT_EQ(ReadText(out), text);
}

}  // namespace
}  // namespace skywatch
