#pragma once
// The spec's CSV files: observations/spots/detections, tracks, points, gt.
// Readers are strict (errors name file, line, column); writers are atomic.
#include <istream>
#include <string>
#include <vector>

#include "engine/camera/rig.h"
#include "engine/core/observation.h"

namespace skywatch {

// Reads observations.csv / spots.csv. With a rig, an unknown camera id is an
// error naming the line. Rows are returned in file order.
std::vector<Observation2d> ReadObservations(const std::string& path, const Rig* rig = nullptr);
// Every reader also reads a stream; `source` names it in errors.
std::vector<Observation2d> ReadObservations(std::istream& in, const std::string& source,
                                            const Rig* rig = nullptr);
// Writes frame,t,camera,x,y and, if any row has them, w,h and score, then,
// if any row has a class (Observation2d::HasClass: detections of `detect`),
// class,class_score,tracklet (a row without a class among them is written
// unknown with score 0). ReadObservations reads the class columns when
// present (class one of the four words, class_score in [0, 1], tracklet >= -1).
void WriteObservations(const std::string& path, const std::vector<Observation2d>& rows);

// tracks.csv: frame,t,track_id,x,y,z,vx,vy,vz,class,class_score. The
// reader also takes files without the class columns (older outputs): their
// rows are unknown with score 1.
void WriteTracks(const std::string& path, const std::vector<TrackRow>& rows);
std::vector<TrackRow> ReadTracks(const std::string& path);
std::vector<TrackRow> ReadTracks(std::istream& in, const std::string& source);

void WritePoints(const std::string& path, const std::vector<PointRow>& rows);
std::vector<PointRow> ReadPoints(const std::string& path);
std::vector<PointRow> ReadPoints(std::istream& in, const std::string& source);

void WriteGroundTruth(const std::string& path, const std::vector<GtRow>& rows);
std::vector<GtRow> ReadGroundTruth(const std::string& path);
std::vector<GtRow> ReadGroundTruth(std::istream& in, const std::string& source);

}  // namespace skywatch
