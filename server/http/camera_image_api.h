#pragma once
// GET /api/v1/cameras/{id}/image: the newest display image of a camera, as
// the engine encoded it (engine/display; docs/server.md "Camera images and
// candidates").
#include <boost/beast/http.hpp>
#include <string>

#include "db/store.h"
#include "server/http/hub.h"
#include "server/http/metrics.h"

namespace skywatch::server {

// 200 image/jpeg with X-Image-Time (rig s), X-Image-Frame (the camera's
// frame id), X-Source-Width/-Height (the raw size candidates are in) and an
// ETag; 304 for a matching If-None-Match; 204 while a camera of the active
// rig has no image yet; 404 for a camera that is neither.
boost::beast::http::response<boost::beast::http::string_body> CameraImageResponse(
    const boost::beast::http::request<boost::beast::http::string_body>& request, Hub& hub,
    db::Store& store, Metrics& metrics, const std::string& camera);

}  // namespace skywatch::server
