#include "server/wizard/calibration_boards.h"

#include <opencv2/imgcodecs.hpp>

#include <algorithm>
#include <boost/beast/core/detail/base64.hpp>
#include <cmath>
#include <cstdio>

#include "engine/calibration/synthetic_boards.h"
#include "engine/core/error.h"
#include "engine/io/json_text.h"
#include "engine/io/rig_io.h"

namespace skywatch::server {

using nlohmann::json;

namespace {

json Number(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

bool SameBoard(const ChessboardSpec& a, const ChessboardSpec& b) {
  return a.cols == b.cols && a.rows == b.rows && a.square_m == b.square_m;
}

json CornersJson(const std::vector<Eigen::Vector2d>& corners) {
  json out = json::array();
  for (const auto& c : corners) {
    out.push_back(c.x());
    out.push_back(c.y());
  }
  return out;
}

}  // namespace

BoardImage ReadBoardImage(const std::string& name, const std::string& bytes,
                          const ChessboardSpec& board, const Camera& camera) {
  const std::vector<uchar> buffer(bytes.begin(), bytes.end());
  const cv::Mat image = buffer.empty() ? cv::Mat() : cv::imdecode(buffer, cv::IMREAD_GRAYSCALE);
  if (image.empty())
    throw InputError("'" + name + "' is not an image (PNG, JPEG, BMP or TIFF expected)");
  if (image.cols != camera.width() || image.rows != camera.height()) {
    throw InputError("'" + name + "' is " + std::to_string(image.cols) + " x " +
                     std::to_string(image.rows) + ", the camera's images are " +
                     std::to_string(camera.width()) + " x " + std::to_string(camera.height()));
  }
  return {name, DetectChessboard(image, board, name)};
}

void BoardSet::Add(BoardImage image, const ChessboardSpec& board_spec, const Camera& camera) {
  if (!SameBoard(board, board_spec) || width != camera.width() || height != camera.height()) {
    *this = BoardSet{};
    board = board_spec;
    width = camera.width();
    height = camera.height();
  }
  const std::string& name = image.name;
  views.erase(std::remove_if(views.begin(), views.end(),
                             [&](const BoardView& v) { return v.name == name; }),
              views.end());
  failed.erase(std::remove_if(failed.begin(), failed.end(),
                              [&](const ImageReport& r) { return r.name == name; }),
               failed.end());
  result.reset();
  if (image.view)
    views.push_back(std::move(*image.view));
  else
    failed.push_back({name, false, "board not found", kNoValue});
}

void BoardSet::Calibrate(const std::string& camera_id) {
  const int images = static_cast<int>(views.size() + failed.size());
  if (static_cast<int>(views.size()) < kMinViews) {
    throw InputError(camera_id + ": the board was found in " + std::to_string(views.size()) +
                     " of " + std::to_string(images) + " images, at least " +
                     std::to_string(kMinViews) + " are needed");
  }
  result = CalibrateIntrinsics(views, failed, width, height, board);
}

json BoardSetJson(const BoardSet& set) {
  json images = json::array();
  if (set.result) {
    for (const ImageReport& im : set.result->images) {
      images.push_back({{"name", im.name},
                        {"found", im.failure != "board not found"},
                        {"used", im.used},
                        {"failure", im.failure.empty() ? json(nullptr) : json(im.failure)},
                        {"rms_px", Number(im.rms_px)}});
    }
  } else {
    for (const BoardView& v : set.views)
      images.push_back({{"name", v.name},
                        {"found", true},
                        {"used", false},
                        {"failure", nullptr},
                        {"rms_px", nullptr}});
    for (const ImageReport& im : set.failed)
      images.push_back({{"name", im.name},
                        {"found", false},
                        {"used", false},
                        {"failure", im.failure},
                        {"rms_px", nullptr}});
  }
  const auto& r = set.result;
  return {{"board", BoardJson(set.board)},
          {"images", images},
          {"found", set.views.size()},
          {"min_views", BoardSet::kMinViews},
          {"rms_px", r ? Number(r->rms_px) : json(nullptr)},
          {"first_stage_rms_px", r ? Number(r->first_stage_rms_px) : json(nullptr)},
          {"params", r ? json(r->camera.params()) : json(nullptr)}};
}

json BoardSetToState(const BoardSet& set) {
  json views = json::array();
  for (const BoardView& v : set.views)
    views.push_back({{"name", v.name}, {"corners", CornersJson(v.corners)}});
  json failed = json::array();
  for (const ImageReport& r : set.failed)
    failed.push_back({{"name", r.name}, {"failure", r.failure}});
  json result = nullptr;
  if (set.result) {
    Rig rig;
    RigCamera rc;
    rc.id = "camera";
    rc.camera = set.result->camera;
    rig.cameras.push_back(rc);
    json images = json::array();
    for (const ImageReport& im : set.result->images)
      images.push_back({im.name, im.used, im.failure, Number(im.rms_px)});
    result = {{"camera", json::parse(RigToJson(rig))},
              {"rms_px", Number(set.result->rms_px)},
              {"first_stage_rms_px", Number(set.result->first_stage_rms_px)},
              {"images", images}};
  }
  return {{"board", BoardJson(set.board)},
          {"width", set.width},
          {"height", set.height},
          {"views", views},
          {"failed", failed},
          {"result", result}};
}

BoardSet BoardSetFromState(const json& j) {
  const auto value = [](const json& v) { return v.is_null() ? kNoValue : v.get<double>(); };
  BoardSet set;
  set.board = ParseBoard(j.at("board"));
  set.width = j.at("width").get<int>();
  set.height = j.at("height").get<int>();
  for (const json& v : j.at("views")) {
    BoardView view{v.at("name").get<std::string>(), {}};
    const json& c = v.at("corners");
    for (std::size_t i = 0; i + 1 < c.size(); i += 2)
      view.corners.emplace_back(c[i].get<double>(), c[i + 1].get<double>());
    set.views.push_back(std::move(view));
  }
  for (const json& f : j.at("failed"))
    set.failed.push_back(
        {f.at("name").get<std::string>(), false, f.at("failure").get<std::string>(), kNoValue});
  const json& r = j.at("result");
  if (!r.is_null()) {
    IntrinsicResult result;
    result.camera = ParseRig(DumpJson(r.at("camera")), "chessboard result").cameras.at(0).camera;
    result.rms_px = value(r.at("rms_px"));
    result.first_stage_rms_px = value(r.at("first_stage_rms_px"));
    for (const json& im : r.at("images"))
      result.images.push_back({im.at(0).get<std::string>(), im.at(1).get<bool>(),
                               im.at(2).get<std::string>(), value(im.at(3))});
    set.result = std::move(result);
  }
  return set;
}

ChessboardSpec ParseBoard(const json& j) {
  if (!j.is_object()) throw InputError("board: expected {cols, rows, square_m}");
  ChessboardSpec b;
  for (const char* key : {"cols", "rows"}) {
    if (!j.contains(key) || !j[key].is_number_integer() || j[key].get<int>() < 2)
      throw InputError(std::string("board.") + key + ": expected a count of inner corners >= 2");
  }
  if (!j.contains("square_m") || !j["square_m"].is_number() || !(j["square_m"].get<double>() > 0) ||
      !std::isfinite(j["square_m"].get<double>()))
    throw InputError("board.square_m: expected the square size in metres (> 0)");
  b.cols = j["cols"].get<int>();
  b.rows = j["rows"].get<int>();
  b.square_m = j["square_m"].get<double>();
  return b;
}

json BoardJson(const ChessboardSpec& board) {
  return {{"cols", board.cols}, {"rows", board.rows}, {"square_m", board.square_m}};
}

std::string EncodeBase64(const std::string& bytes) {
  namespace b64 = boost::beast::detail::base64;
  std::string out(b64::encoded_size(bytes.size()), '\0');
  out.resize(b64::encode(out.data(), bytes.data(), bytes.size()));
  return out;
}

std::string DecodeBase64(const std::string& text) {
  namespace b64 = boost::beast::detail::base64;
  std::string out(b64::decoded_size(text.size()), '\0');
  // decode() stops at the '=' padding or at the first character that is not
  // base64: everything before the padding must have been read.
  std::size_t end = text.size();
  for (int pad = 0; pad < 2 && end > 0 && text[end - 1] == '='; ++pad) --end;
  const auto [written, read] = b64::decode(out.data(), text.data(), text.size());
  if (read != end) throw InputError("data: not base64");
  out.resize(written);
  return out;
}

json DemoBoardImages(const Camera& camera, const ChessboardSpec& board, int views) {
  // The whole board in view (at most 50 degrees off the axis, 0.3-0.45 m
  // away) and lossless PNG with little noise: JPEG's blocks cost the fit
  // ~0.3 px RMS, and PNG of a noisy image would pass the 1 MiB upload limit.
  SyntheticBoardOptions options;
  options.views = views;
  options.noise = 0.5;
  options.min_distance_m = 0.3;
  options.max_off_axis_deg = 50;
  json images = json::array();
  int i = 0;
  for (const cv::Mat& image : RenderBoardViews(camera, board, options)) {
    std::vector<uchar> png;
    cv::imencode(".png", image, png);
    char name[32];
    std::snprintf(name, sizeof name, "board-%02d.png", ++i);
    images.push_back({{"name", name},
                      {"type", "image/png"},
                      {"data", EncodeBase64(std::string(png.begin(), png.end()))}});
  }
  return {{"board", BoardJson(board)}, {"images", images}};
}

}  // namespace skywatch::server
