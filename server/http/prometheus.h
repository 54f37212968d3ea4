#pragma once
// Prometheus text exposition (format 0.0.4) for GET /api/v1/metrics: every
// family is its HELP and TYPE lines, then one sample per label set. One
// writer for the server's own counters and for the sections other parts add
// (Hub::AddMetricsSection), so every family is written, escaped and
// formatted the same way.
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

namespace skywatch::server {

class PrometheusText {
 public:
  using Labels = std::vector<std::pair<std::string, std::string>>;
  struct Sample {
    Labels labels;
    double value = 0;
  };

  // A family with one unlabelled sample.
  void Counter(const std::string& name, const std::string& help, std::int64_t value);
  void Gauge(const std::string& name, const std::string& help, double value);
  // A family with any number of labelled samples ("counter" or "gauge"); the
  // HELP and TYPE lines are written even when there is no sample.
  void Family(const std::string& name, const char* type, const std::string& help,
              const std::vector<Sample>& samples);

  const std::string& str() const { return text_; }

 private:
  std::string text_;
};

// A label value with backslash, quote and newline escaped.
std::string PrometheusLabelValue(const std::string& value);

}  // namespace skywatch::server
