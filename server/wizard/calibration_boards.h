#pragma once
// Step 1 of the calibration wizard (docs/calibration.md "Wizard"): a
// camera's chessboard images uploaded from the browser, one at a time, and
// its intrinsics fitted with the engine's CalibrateIntrinsics (the same fit
// as `skywatch calibrate intrinsics`). Only the detected corners are kept,
// not the images. On the demo site the simulator's cameras have no
// chessboard to photograph: DemoBoardImages renders a set through a camera.
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "engine/calibration/intrinsic_calibration.h"
#include "engine/camera/camera.h"

namespace skywatch::server {

// An uploaded image with the board's corners if it was found.
struct BoardImage {
  std::string name;
  std::optional<BoardView> view;
};
// Decodes the bytes (PNG, JPEG, BMP, TIFF) and looks for the board (slow:
// call it without locks held). InputError: not an image, or not the
// camera's image size.
BoardImage ReadBoardImage(const std::string& name, const std::string& bytes,
                          const ChessboardSpec& board, const Camera& camera);

// One camera's uploaded images and, once fitted, its intrinsics.
struct BoardSet {
  ChessboardSpec board;
  int width = 0, height = 0;        // the camera's image size
  std::vector<BoardView> views;     // images where the board was found
  std::vector<ImageReport> failed;  // images where it was not
  std::optional<IntrinsicResult> result;

  // An examined image (ReadBoardImage) added: a board other than the set's
  // starts a new set; an image of a name already in the set replaces it; an
  // image without the board is listed as failed ("board not found").
  void Add(BoardImage image, const ChessboardSpec& board, const Camera& camera);
  // Fits the intrinsics (CalibrateIntrinsics). InputError naming `camera_id`
  // when fewer than kMinViews images show the board.
  void Calibrate(const std::string& camera_id);
  static constexpr int kMinViews = 3;
};

// {"board", "images": [{name, found, failure, rms_px}], "found", "rms_px",
// "first_stage_rms_px", "params"} for the page.
nlohmann::json BoardSetJson(const BoardSet& set);
// With the corners and the fitted camera, for the wizard's state file.
nlohmann::json BoardSetToState(const BoardSet& set);
BoardSet BoardSetFromState(const nlohmann::json& state);

// {"cols", "rows", "square_m"}; InputError naming the field.
ChessboardSpec ParseBoard(const nlohmann::json& j);
nlohmann::json BoardJson(const ChessboardSpec& board);

std::string EncodeBase64(const std::string& bytes);
std::string DecodeBase64(const std::string& text);  // InputError if not base64

// The demo site's chessboard set for `camera`: `views` JPEG images of
// `board` rendered through it (engine/calibration/synthetic_boards.h), as
// {"board", "images": [{"name", "type", "data" (base64)}]}.
nlohmann::json DemoBoardImages(const Camera& camera, const ChessboardSpec& board, int views);

}  // namespace skywatch::server
