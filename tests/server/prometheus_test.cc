// The one Prometheus text writer (server/http/prometheus.h): families,
// labels, escaping and number formatting.
#include "server/http/prometheus.h"

#include <gtest/gtest.h>

#include <limits>

namespace skywatch::server {
namespace {

TEST(PrometheusText, UnlabelledCounterAndGauge) {
  PrometheusText out;
  out.Counter("a_total", "things counted", 42);
  out.Gauge("b", "a level", 0.25);
  EXPECT_EQ(out.str(),
            "# HELP a_total things counted\n# TYPE a_total counter\na_total 42\n"
            "# HELP b a level\n# TYPE b gauge\nb 0.25\n");
}

TEST(PrometheusText, NumbersIntegralExactlyOthersToTenDigits) {
  PrometheusText out;
  out.Gauge("big", "h", 1234567890123.0);
  out.Gauge("neg", "h", -1);
  out.Gauge("third", "h", 1.0 / 3.0);
  out.Gauge("nan", "h", std::numeric_limits<double>::quiet_NaN());
  out.Gauge("inf", "h", -std::numeric_limits<double>::infinity());
  const std::string& s = out.str();
  EXPECT_NE(s.find("\nbig 1234567890123\n"), std::string::npos) << s;
  EXPECT_NE(s.find("\nneg -1\n"), std::string::npos) << s;
  EXPECT_NE(s.find("\nthird 0.3333333333\n"), std::string::npos) << s;
  EXPECT_NE(s.find("\nnan NaN\n"), std::string::npos) << s;
  EXPECT_NE(s.find("\ninf -Inf\n"), std::string::npos) << s;
}

TEST(PrometheusText, LabelledFamilyKeepsLabelOrderAndEscapes) {
  PrometheusText out;
  out.Family("cam_fps", "gauge", "per camera",
             {{{{"camera", "cam\"1\\\n"}, {"stat", "mean"}}, 14.5}, {{{"camera", "b"}}, 3}});
  EXPECT_EQ(out.str(),
            "# HELP cam_fps per camera\n# TYPE cam_fps gauge\n"
            "cam_fps{camera=\"cam\\\"1\\\\\\n\",stat=\"mean\"} 14.5\n"
            "cam_fps{camera=\"b\"} 3\n");
}

TEST(PrometheusText, FamilyWithoutSamplesStillDeclaresItself) {
  PrometheusText out;
  out.Family("stage_ms", "gauge", "per stage", {});
  EXPECT_EQ(out.str(), "# HELP stage_ms per stage\n# TYPE stage_ms gauge\n");
}

}  // namespace
}  // namespace skywatch::server
