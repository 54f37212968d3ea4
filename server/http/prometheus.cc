#include "server/http/prometheus.h"

#include <cmath>
#include <cstdio>

namespace skywatch::server {

namespace {

// Integral values (counters, counts held in a double) as integers, others
// with ten significant digits; NaN and infinities as the format spells them.
std::string Number(double value) {
  if (std::isnan(value)) return "NaN";
  if (std::isinf(value)) return value > 0 ? "+Inf" : "-Inf";
  if (value == std::floor(value) && std::fabs(value) < 9.0e15) {
    return std::to_string(static_cast<std::int64_t>(value));
  }
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.10g", value);
  return buffer;
}

}  // namespace

std::string PrometheusLabelValue(const std::string& value) {
  std::string out;
  for (char c : value) {
    if (c == '\\' || c == '"') out.push_back('\\');
    if (c == '\n') {
      out += "\\n";
      continue;
    }
    out.push_back(c);
  }
  return out;
}

void PrometheusText::Family(const std::string& name, const char* type, const std::string& help,
                            const std::vector<Sample>& samples) {
  text_ += "# HELP " + name + " " + help + "\n# TYPE " + name + " " + type + "\n";
  for (const Sample& sample : samples) {
    text_ += name;
    if (!sample.labels.empty()) {
      text_ += '{';
      for (std::size_t i = 0; i < sample.labels.size(); ++i) {
        if (i > 0) text_ += ',';
        text_ +=
            sample.labels[i].first + "=\"" + PrometheusLabelValue(sample.labels[i].second) + '"';
      }
      text_ += '}';
    }
    text_ += ' ' + Number(sample.value) + '\n';
  }
}

void PrometheusText::Counter(const std::string& name, const std::string& help, std::int64_t value) {
  Family(name, "counter", help, {{{}, static_cast<double>(value)}});
}

void PrometheusText::Gauge(const std::string& name, const std::string& help, double value) {
  Family(name, "gauge", help, {{{}, value}});
}

}  // namespace skywatch::server
