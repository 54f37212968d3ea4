// Camera images and candidates through the server (docs/server.md "Camera
// images and candidates"): a CameraImage on the bus is served byte for byte
// by GET /cameras/{id}/image (viewer role, newest wins, ETag/304, 204 for a
// rig camera without an image, 404 otherwise), and a CandidateUpdate becomes
// a `candidates` stream message with each candidate's point and track.
#include <gtest/gtest.h>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "engine/display/camera_images.h"
#include "tests/server/server_fixture.h"

namespace skywatch::server::testing {
namespace {

using namespace std::chrono_literals;
using nlohmann::json;

events::CameraImage Image(const std::string& camera, std::int64_t frame, int grey) {
  display::CameraImageOptions options;
  options.max_side = 64;
  return display::EncodeCameraImage(camera, cv::Mat(256, 256, CV_8UC1, cv::Scalar(grey)),
                                    frame * 0.1, frame, options);
}

TEST(CameraImages, TheNewestImageIsServedByteForByte) {
  TestServer s;
  HttpClient client(s.port());
  const std::string rig =
      R"({"version": 1, "cameras": [{"id": "cam1", "model": "pinhole", "width": 256,
          "height": 256, "intrinsics": {"fx": 200, "fy": 200, "cx": 128, "cy": 128}}]})";
  ASSERT_EQ(client.Request(http::verb::put, "/api/v1/rig", s.admin, rig).status, 200);
  EXPECT_EQ(client.Get("/api/v1/cameras/cam1/image", s.viewer).status, 204);
  EXPECT_EQ(client.Get("/api/v1/cameras/cam9/image", s.viewer).status, 404);

  const auto first = Image("cam1", 3, 50);
  s.bus.Publish(first);
  auto r = client.Get("/api/v1/cameras/cam1/image", s.viewer);
  ASSERT_EQ(r.status, 200);
  EXPECT_EQ(r.content_type, "image/jpeg");
  EXPECT_EQ(r.body, *first.jpeg);
  EXPECT_EQ(std::string(r.raw["X-Image-Frame"]), "3");
  EXPECT_EQ(std::string(r.raw["X-Source-Width"]), "256");
  EXPECT_NEAR(std::stod(std::string(r.raw["X-Image-Time"])), 0.3, 1e-6);
  const std::vector<unsigned char> bytes(r.body.begin(), r.body.end());
  const cv::Mat decoded = cv::imdecode(bytes, cv::IMREAD_GRAYSCALE);
  ASSERT_EQ(decoded.cols, 64);
  EXPECT_NEAR(decoded.at<unsigned char>(10, 10), 50, 3);
  const std::string etag(r.raw[http::field::etag]);

  // Unchanged: 304 for its ETag. A newer image replaces it.
  auto conditional = [&](const std::string& tag) {
    return StatusOf(RawExchange(s.port(),
                                "GET /api/v1/cameras/cam1/image HTTP/1.1\r\nHost: x\r\n"
                                "Authorization: Bearer " +
                                    s.viewer + "\r\nIf-None-Match: " + tag +
                                    "\r\nConnection: close\r\n\r\n"));
  };
  EXPECT_EQ(conditional(etag), 304);
  const auto second = Image("cam1", 4, 200);
  s.bus.Publish(second);
  EXPECT_EQ(conditional(etag), 200);
  r = client.Get("/api/v1/cameras/cam1/image", s.viewer);
  EXPECT_EQ(r.body, *second.jpeg);
  EXPECT_NE(std::string(r.raw[http::field::etag]), etag);

  // A viewer token is needed; the bytes are counted.
  EXPECT_EQ(client.Get("/api/v1/cameras/cam1/image").status, 401);
  EXPECT_EQ(s.server->metrics().camera_images, 2);
  EXPECT_EQ(s.server->metrics().camera_image_bytes_served,
            static_cast<std::int64_t>(first.jpeg->size() + 2 * second.jpeg->size()));
  EXPECT_TRUE(s.Healthy());
}

TEST(CameraImages, CandidatesStreamWithTheirPointAndTrack) {
  TestServer s;
  WsClient ws(s.port(), "/api/v1/stream", s.viewer);
  // Joined once the snapshot arrives (candidates are not in it).
  ASSERT_TRUE(ws.ReadType("health", 3s));
  events::CandidateUpdate update;
  update.t = 2.5;
  update.frame = 25;
  update.cameras = {{"cam1", {{100.5, 200.25, 6, 4, 0.9, 0, 3}, {10, 20, 0, 0, 0.2, -1, -1}}},
                    {"cam2", {{300, 310, 5, 5, 0.7, 0, 3}}}};
  s.bus.Publish(update);
  const auto message = ws.ReadType("candidates", 3s);
  ASSERT_TRUE(message);
  const json& m = *message;
  EXPECT_EQ(m["t"], 2.5);
  EXPECT_EQ(m["frame"], 25);
  ASSERT_EQ(m["cameras"].size(), 2u);
  EXPECT_EQ(m["cameras"][0]["camera"], "cam1");
  const json& c = m["cameras"][0]["candidates"];
  ASSERT_EQ(c.size(), 2u);
  EXPECT_EQ(c[0]["x"], 100.5);
  EXPECT_EQ(c[0]["y"], 200.25);
  EXPECT_EQ(c[0]["w"], 6);
  EXPECT_EQ(c[0]["point"], 0);
  EXPECT_EQ(c[0]["track_id"], 3);
  EXPECT_FALSE(c[1].contains("point"));
  EXPECT_FALSE(c[1].contains("track_id"));
  EXPECT_EQ(m["cameras"][1]["candidates"][0]["track_id"], 3);
  EXPECT_EQ(s.server->metrics().candidate_updates, 1);
}

}  // namespace
}  // namespace skywatch::server::testing
