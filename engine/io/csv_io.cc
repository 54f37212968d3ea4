#include "engine/io/csv_io.h"

#include <cinttypes>
#include <cstdio>
#include <fstream>
#include <limits>

#include "engine/core/atomic_file.h"
#include "engine/core/csv_reader.h"
#include "engine/core/error.h"

namespace skywatch {
namespace {

constexpr std::int64_t kMaxFrame = std::int64_t{1} << 40;

template <typename Row, typename ParseRow>
std::vector<Row> ReadCsv(std::istream& in, const std::string& source,
                         const std::vector<std::string>& columns, ParseRow parse) {
  CsvReader reader(in, source);
  reader.ReadHeader(columns);
  std::vector<Row> rows;
  while (reader.Next()) rows.push_back(parse(reader));
  return rows;
}

template <typename Row>
std::vector<Row> ReadCsvFile(const std::string& path,
                             std::vector<Row> (*read)(std::istream&, const std::string&)) {
  std::ifstream in(path);
  if (!in) throw InputError(path + ": cannot open");
  return read(in, path);
}

// printf into a std::string (the writers' only formatting primitive).
template <typename... Args>
void Append(std::string& out, const char* fmt, Args... args) {
  char buf[512];
  const int n = std::snprintf(buf, sizeof(buf), fmt, args...);
  out.append(buf, static_cast<std::size_t>(n));
}

void WriteText(const std::string& path, const std::string& text) {
  WriteFileAtomically(path, [&](std::ostream& o) { o << text; });
}

// The class columns (spec "Target classes"): class and class_score, both
// or neither.
void ReadClass(const CsvReader& r, TargetClass* target_class, double* class_score) {
  if (!r.HasColumn("class") || !r.HasColumn("class_score"))
    r.Fail("columns 'class' and 'class_score' come together");
  const std::string& name = r.Text("class");
  if (!ParseTargetClass(name, target_class))
    r.Fail("class '" + name + "' is not one of drone, bird, aircraft, unknown");
  *class_score = r.Finite("class_score");
  if (*class_score < 0 || *class_score > 1) r.Fail("class_score outside [0, 1]");
}

// A detections row's: class, class_score and tracklet.
void ReadClass(const CsvReader& r, Observation2d* o) {
  if (!r.HasColumn("class_score") || !r.HasColumn("tracklet"))
    r.Fail("column 'class' needs 'class_score' and 'tracklet'");
  o->tracklet = static_cast<int>(r.Integer("tracklet", -1, std::numeric_limits<int>::max()));
  ReadClass(r, &o->target_class, &o->class_score);
}

}  // namespace

std::vector<Observation2d> ReadObservations(const std::string& path, const Rig* rig) {
  std::ifstream in(path);
  if (!in) throw InputError(path + ": cannot open");
  return ReadObservations(in, path, rig);
}

std::vector<Observation2d> ReadObservations(std::istream& in, const std::string& source,
                                            const Rig* rig) {
  return ReadCsv<Observation2d>(in, source, {"frame", "t", "camera", "x", "y"},
                                [rig](const CsvReader& r) {
                                  Observation2d o;
                                  o.frame = r.Integer("frame", 0, kMaxFrame);
                                  o.t = r.Finite("t");
                                  o.camera = r.Text("camera");
                                  if (rig && rig->IndexOf(o.camera) < 0)
                                    r.Fail("unknown camera id '" + o.camera + "' (not in the rig)");
                                  o.x = r.Finite("x");
                                  o.y = r.Finite("y");
                                  if (std::abs(o.x) > 1e6 || std::abs(o.y) > 1e6)
                                    r.Fail("pixel coordinates out of range (|x|,|y| > 1e6)");
                                  if (r.HasColumn("w") && r.HasColumn("h")) {
                                    o.w = r.Finite("w");
                                    o.h = r.Finite("h");
                                    if (o.w < 0 || o.h < 0) r.Fail("negative box size");
                                  }
                                  if (r.HasColumn("score")) o.score = r.Finite("score");
                                  if (r.HasColumn("class")) ReadClass(r, &o);
                                  return o;
                                });
}

void WriteObservations(const std::string& path, const std::vector<Observation2d>& rows) {
  bool box = false, score = false, classified = false;
  for (const auto& o : rows) {
    box |= o.HasBox();
    score |= std::isfinite(o.score);
    classified |= o.HasClass();
  }
  std::string s = "frame,t,camera,x,y";
  if (box) s += ",w,h";
  if (score) s += ",score";
  if (classified) s += ",class,class_score,tracklet";
  s += "\n";
  for (const auto& o : rows) {
    Append(s, "%" PRId64 ",%.6f,%s,%.4f,%.4f", o.frame, o.t, o.camera.c_str(), o.x, o.y);
    if (box) Append(s, ",%.2f,%.2f", o.HasBox() ? o.w : 0.0, o.HasBox() ? o.h : 0.0);
    if (score) Append(s, ",%.4f", std::isfinite(o.score) ? o.score : 0.0);
    if (classified) {
      // A row without a class among classified ones (no producer makes
      // such a mix) is written as unknown with score 0.
      Append(s, ",%s,%.4f,%d", o.HasClass() ? TargetClassName(o.target_class) : "unknown",
             o.HasClass() ? o.class_score : 0.0, o.tracklet);
    }
    s += "\n";
  }
  WriteText(path, s);
}

void WriteTracks(const std::string& path, const std::vector<TrackRow>& rows) {
  std::string s = "frame,t,track_id,x,y,z,vx,vy,vz,class,class_score\n";
  for (const auto& r : rows) {
    Append(s, "%" PRId64 ",%.6f,%" PRId64 ",%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%s,%.4f\n", r.frame, r.t,
           r.track_id, r.x, r.y, r.z, r.vx, r.vy, r.vz, TargetClassName(r.target_class),
           r.class_score);
  }
  WriteText(path, s);
}

std::vector<TrackRow> ReadTracks(const std::string& path) {
  return ReadCsvFile<TrackRow>(path, ReadTracks);
}

std::vector<TrackRow> ReadTracks(std::istream& in, const std::string& source) {
  return ReadCsv<TrackRow>(in, source, {"frame", "t", "track_id", "x", "y", "z", "vx", "vy", "vz"},
                           [](const CsvReader& r) {
                             TrackRow row{r.Integer("frame", 0, kMaxFrame),
                                          r.Finite("t"),
                                          r.Integer("track_id"),
                                          r.Finite("x"),
                                          r.Finite("y"),
                                          r.Finite("z"),
                                          r.Finite("vx"),
                                          r.Finite("vy"),
                                          r.Finite("vz")};
                             if (r.HasColumn("class") || r.HasColumn("class_score"))
                               ReadClass(r, &row.target_class, &row.class_score);
                             return row;
                           });
}

void WritePoints(const std::string& path, const std::vector<PointRow>& rows) {
  std::string s = "frame,t,x,y,z,n_views,reproj_rms_px\n";
  for (const auto& r : rows) {
    Append(s, "%" PRId64 ",%.6f,%.6f,%.6f,%.6f,%d,%.4f\n", r.frame, r.t, r.x, r.y, r.z, r.n_views,
           r.reproj_rms_px);
  }
  WriteText(path, s);
}

std::vector<PointRow> ReadPoints(const std::string& path) {
  return ReadCsvFile<PointRow>(path, ReadPoints);
}

std::vector<PointRow> ReadPoints(std::istream& in, const std::string& source) {
  return ReadCsv<PointRow>(in, source, {"frame", "t", "x", "y", "z", "n_views", "reproj_rms_px"},
                           [](const CsvReader& r) {
                             return PointRow{r.Integer("frame", 0, kMaxFrame),
                                             r.Finite("t"),
                                             r.Finite("x"),
                                             r.Finite("y"),
                                             r.Finite("z"),
                                             static_cast<int>(r.Integer("n_views", 0, 64)),
                                             r.Finite("reproj_rms_px")};
                           });
}

void WriteGroundTruth(const std::string& path, const std::vector<GtRow>& rows) {
  std::string s = "frame,t,uav_id,x,y,z\n";
  for (const auto& r : rows) {
    Append(s, "%" PRId64 ",%.6f,%s,%.6f,%.6f,%.6f\n", r.frame, r.t, r.uav_id.c_str(), r.x, r.y,
           r.z);
  }
  WriteText(path, s);
}

std::vector<GtRow> ReadGroundTruth(const std::string& path) {
  return ReadCsvFile<GtRow>(path, ReadGroundTruth);
}

std::vector<GtRow> ReadGroundTruth(std::istream& in, const std::string& source) {
  return ReadCsv<GtRow>(in, source, {"frame", "t", "uav_id", "x", "y", "z"},
                        [](const CsvReader& r) {
                          return GtRow{r.Integer("frame", 0, kMaxFrame),
                                       r.Finite("t"),
                                       r.Text("uav_id"),
                                       r.Finite("x"),
                                       r.Finite("y"),
                                       r.Finite("z")};
                        });
}

}  // namespace skywatch
