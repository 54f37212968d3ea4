// The "aravis" source of a site config end to end into Aravis's in-process
// fake camera: the settings parsed from the config reach the camera (it
// reports them back), per-camera entries override the source's, and the
// synchronisation chosen in the config is the pipeline's. Bad values are
// serve_site_test's (exit 2, one line naming the config).
#include <arv.h>
#include <gtest/gtest.h>

#include "engine/core/error.h"
#include "engine/io/rig_io.h"
#include "server/app/site_config.h"
#include "server/app/site_engine.h"

namespace skywatch::server {
namespace {

const char* kRig = R"({"version": 1, "cameras": [
  {"id": "cam1", "model": "pinhole", "width": 320, "height": 240,
   "intrinsics": {"fx": 300, "fy": 300, "cx": 160, "cy": 120},
   "pose": {"R_wc": [1,0,0, 0,1,0, 0,0,1], "t_wc": [0,0,0]}},
  {"id": "cam2", "model": "pinhole", "width": 160, "height": 120,
   "intrinsics": {"fx": 150, "fy": 150, "cx": 80, "cy": 60},
   "pose": {"R_wc": [1,0,0, 0,1,0, 0,0,1], "t_wc": [1,0,0]}}]})";

SiteConfig Parse(const std::string& source) {
  return ParseSiteConfig(R"({"source": )" + source + R"(, "rig": )" + kRig + "}", "site.json", "");
}

// Opens camera c of the site on the fake and returns what the fake itself
// reports, read with Aravis directly (not through AravisSource).
struct Reported {
  double exposure_us, gain, frame_rate_hz;
  std::string pixel_format, trigger_mode, trigger_source;
  int width, height;
  AravisApplied applied;
};

Reported OpenOnTheFake(const SiteConfig& site, std::size_t c) {
  AravisOptions o = SiteAravisOptions(site, site.rig, c);
  o.on_open = nullptr;  // no stderr line in the test
  AravisSource source(o);
  source.Open();
  auto* camera = static_cast<ArvCamera*>(source.native_camera());
  GError* error = nullptr;
  Reported r;
  r.exposure_us = arv_camera_get_exposure_time(camera, &error);
  r.gain = arv_camera_get_gain(camera, &error);
  r.frame_rate_hz = arv_camera_get_frame_rate(camera, &error);
  r.pixel_format = arv_camera_get_pixel_format_as_string(camera, &error);
  r.trigger_mode = arv_camera_get_string(camera, "TriggerMode", &error);
  r.trigger_source = arv_camera_get_string(camera, "TriggerSource", &error);
  gint x, y;
  arv_camera_get_region(camera, &x, &y, &r.width, &r.height, &error);
  EXPECT_EQ(error, nullptr) << (error ? error->message : "");
  r.applied = source.applied();
  source.Close();
  return r;
}

TEST(SiteAravis, ConfigSettingsReachTheCameraAndAreReadBack) {
  const SiteConfig site = Parse(R"({"type": "aravis", "fake_interface": true, "fps": 40,
      "exposure_us": 2500, "gain_db": 4, "pixel_format": "Mono8",
      "cameras": {"cam1": "Fake_1",
                  "cam2": {"device": "Fake_1", "exposure_us": 800, "pixel_format": "Mono16"}}})");
  ASSERT_EQ(site.aravis.cameras.size(), 2u);
  const Reported cam1 = OpenOnTheFake(site, 0);
  EXPECT_DOUBLE_EQ(cam1.exposure_us, 2500);
  EXPECT_DOUBLE_EQ(cam1.gain, 4);
  EXPECT_DOUBLE_EQ(cam1.frame_rate_hz, 40);  // a period of 25000 us: exact
  EXPECT_EQ(cam1.pixel_format, "Mono8");
  EXPECT_EQ(cam1.trigger_mode, "Off");
  EXPECT_EQ(cam1.width, 320);  // the rig's image size is the region
  EXPECT_EQ(cam1.height, 240);
  EXPECT_DOUBLE_EQ(cam1.applied.exposure_us.value_or(-1), cam1.exposure_us);
  EXPECT_DOUBLE_EQ(cam1.applied.frame_rate_hz.value_or(-1), cam1.frame_rate_hz);
  // cam2: its own exposure and format, the source's gain.
  const Reported cam2 = OpenOnTheFake(site, 1);
  EXPECT_DOUBLE_EQ(cam2.exposure_us, 800);
  EXPECT_DOUBLE_EQ(cam2.gain, 4);
  EXPECT_EQ(cam2.pixel_format, "Mono16");
  EXPECT_EQ(cam2.width, 160);
  // Free-running cameras: sets by (host) timestamp.
  const PipelineOptions p = SitePipelineOptions(site);
  EXPECT_EQ(p.acquisition.sync.mode, SyncMode::kTimestamp);
}

TEST(SiteAravis, TriggerModesReachTheCameraAndChooseFrameIdSets) {
  SiteConfig site = Parse(R"({"type": "aravis", "fake_interface": true, "fps": 25,
      "trigger": "software", "sync": {"max_wait_ms": 60},
      "cameras": {"cam1": "Fake_1", "cam2": "Fake_1"}})");
  Reported r = OpenOnTheFake(site, 0);
  EXPECT_EQ(r.trigger_mode, "On");
  EXPECT_EQ(r.trigger_source, "Software");
  PipelineOptions p = SitePipelineOptions(site);
  EXPECT_EQ(p.acquisition.sync.mode, SyncMode::kFrameId);  // the default when triggered
  EXPECT_EQ(p.acquisition.sync.frame_id_wrap, 65536);
  EXPECT_TRUE(p.acquisition.sync.frame_id_skips_zero);
  EXPECT_EQ(p.acquisition.sync.max_wait, 60'000'000);
  EXPECT_TRUE(p.acquisition.sync.align_frame_ids);         // cameras count from their own start
  EXPECT_EQ(p.acquisition.sync.align_window, 10'000'000);  // < 0.4 x 40 ms

  site = Parse(R"({"type": "aravis", "fake_interface": true,
      "trigger": {"mode": "hardware", "source": "Line0", "activation": "RisingEdge"},
      "sync": {"mode": "timestamp", "tolerance_ms": 2},
      "cameras": {"cam1": "Fake_1", "cam2": "Fake_1"}})");
  r = OpenOnTheFake(site, 1);
  EXPECT_EQ(r.trigger_mode, "On");
  EXPECT_EQ(r.trigger_source, "Line0");
  EXPECT_EQ(r.applied.trigger_activation, "RisingEdge");
  p = SitePipelineOptions(site);
  EXPECT_EQ(p.acquisition.sync.mode, SyncMode::kTimestamp);
  EXPECT_EQ(p.acquisition.sync.tolerance, 2'000'000);
}

// A trigger line the camera does not have: the config is valid, the camera
// refuses it when it opens, with a message naming what it offers.
TEST(SiteAravis, ALineTheCameraLacksIsAClearOpenError) {
  const SiteConfig site = Parse(R"({"type": "aravis", "fake_interface": true,
      "trigger": {"mode": "hardware", "source": "Line3"},
      "cameras": {"cam1": "Fake_1", "cam2": "Fake_1"}})");
  EXPECT_THROW(
      {
        try {
          OpenOnTheFake(site, 0);
        } catch (const std::runtime_error& e) {
          EXPECT_NE(std::string(e.what()).find("TriggerSource Line3 is not offered by the camera "
                                               "(it offers Line0, Software)"),
                    std::string::npos)
              << e.what();
          throw;
        }
      },
      std::runtime_error);
}

}  // namespace
}  // namespace skywatch::server
