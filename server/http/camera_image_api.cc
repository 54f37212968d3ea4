#include "server/http/camera_image_api.h"

#include <nlohmann/json.hpp>

#include "engine/io/json_text.h"

namespace skywatch::server {

namespace http = boost::beast::http;

namespace {

// Is `camera` in the active rig? (A camera the site has but that sent no
// image yet is 204, not 404.)
bool InActiveRig(db::Store& store, const std::string& camera) {
  const auto rig = store.ActiveRig();
  if (!rig) return false;
  const auto doc = nlohmann::json::parse(rig->json, nullptr, false);
  if (!doc.is_object() || !doc.contains("cameras") || !doc["cameras"].is_array()) return false;
  for (const auto& c : doc["cameras"]) {
    if (c.is_object() && c.value("id", std::string()) == camera) return true;
  }
  return false;
}

http::response<http::string_body> Empty(const http::request<http::string_body>& request,
                                        http::status status) {
  http::response<http::string_body> response{status, request.version()};
  response.set(http::field::server, "skywatch");
  response.set(http::field::cache_control, "no-cache");
  response.keep_alive(request.keep_alive());
  response.prepare_payload();
  return response;
}

}  // namespace

http::response<http::string_body> CameraImageResponse(
    const http::request<http::string_body>& request, Hub& hub, db::Store& store, Metrics& metrics,
    const std::string& camera) {
  const auto image = hub.LatestImage(camera);
  if (!image || !image->jpeg) {
    if (!InActiveRig(store, camera)) {
      http::response<http::string_body> response{http::status::not_found, request.version()};
      response.set(http::field::content_type, "application/json");
      response.set(http::field::server, "skywatch");
      response.keep_alive(request.keep_alive());
      response.body() = DumpJson(nlohmann::json{{"error", "no such camera: " + camera}});
      response.prepare_payload();
      return response;
    }
    return Empty(request, http::status::no_content);
  }
  const std::string etag = "\"" + std::to_string(image->frame) + "-" +
                           std::to_string(static_cast<long long>(image->t * 1e6)) + "\"";
  const auto match = request.find(http::field::if_none_match);
  auto response = match != request.end() && std::string(match->value()) == etag
                      ? Empty(request, http::status::not_modified)
                      : http::response<http::string_body>{http::status::ok, request.version()};
  response.set(http::field::etag, etag);
  response.set("X-Image-Time", std::to_string(image->t));
  response.set("X-Image-Frame", std::to_string(image->frame));
  response.set("X-Source-Width", std::to_string(image->source_width));
  response.set("X-Source-Height", std::to_string(image->source_height));
  if (response.result() == http::status::not_modified) return response;
  response.set(http::field::content_type, "image/jpeg");
  response.set(http::field::server, "skywatch");
  // Revalidate every time (the ETag makes an unchanged image a 304).
  response.set(http::field::cache_control, "no-cache");
  response.set("X-Content-Type-Options", "nosniff");
  response.keep_alive(request.keep_alive());
  response.body() = *image->jpeg;
  response.prepare_payload();
  metrics.camera_image_bytes_served += static_cast<std::int64_t>(image->jpeg->size());
  return response;
}

}  // namespace skywatch::server
