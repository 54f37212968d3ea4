#include "server/app/c2_config.h"

#include <stdexcept>

#include "engine/c2/ulid.h"

namespace skywatch::server {
namespace {

GeodeticPoint ParseOrigin(io::StrictObject& c2) {
  io::StrictObject o = c2.Object("site");
  GeodeticPoint g{o.RequiredNumber("lat_deg", -90, 90), o.RequiredNumber("lon_deg", -180, 180),
                  o.RequiredNumber("alt_m", -12000, 100000)};
  o.Done();
  return g;
}

C2OutputSettings ParseOutput(const nlohmann::json& value, const std::string& path,
                             const std::string& source, const GeodeticPoint& origin) {
  io::StrictObject o(value, path, &source);
  C2OutputSettings s;
  const std::string kind = o.String("kind");
  const auto format = c2::ParseC2Format(kind);
  if (!format) {
    o.Fail("kind", "expected \"cot\", \"sapient\" or \"asterix\", found \"" + kind + "\"");
  }
  s.format = *format;
  // CoT: either; SAPIENT: a TCP client (the standard's framing); ASTERIX: UDP.
  const bool sapient = s.format == c2::C2Format::kSapient;
  const std::string transport = o.String("transport", sapient ? "tcp" : "udp");
  if (transport == "udp" && !sapient) {
    s.transport = C2Transport::kUdp;
  } else if (transport == "tcp" && s.format != c2::C2Format::kAsterix) {
    s.transport = C2Transport::kTcp;
  } else {
    o.Fail("transport",
           s.format == c2::C2Format::kCot
               ? "expected \"udp\" or \"tcp\", found \"" + transport + "\""
               : (sapient ? "SAPIENT goes over \"tcp\" only" : "ASTERIX goes over \"udp\" only"));
  }
  s.address = o.String("address");
  try {
    s.endpoint = ParseC2Address(s.address);
  } catch (const std::invalid_argument& e) {
    o.Fail("address", e.what());
  }
  s.rate_hz = o.Number("rate_hz", 0, 0, 100);
  c2::C2Options& c = s.options;
  if (s.format == c2::C2Format::kCot) {
    const std::string affiliation = o.String("affiliation", "u");
    c.cot.affiliation = affiliation.size() == 1 ? affiliation[0] : '?';
    c.cot.stale_s = o.Number("stale_s", 5, 0.1, 3600);
    c.cot.uid_prefix = o.String("uid_prefix", "skywatch");
  } else if (sapient) {
    c.sapient.node_id = o.String("node_id", c2::DefaultSapientNodeId(origin));
    c.sapient.heartbeat_s = o.Number("heartbeat_s", 5, 0.1, 3600);
  } else {
    c.asterix.sac = o.Int("sac", 0, 0, 255);
    c.asterix.sic = o.Int("sic", 1, 0, 255);
    c.asterix.service_id = o.Int("service_id", 1, 0, 255);
  }
  try {  // the encoder's own checks, as `export` makes them ("field: what")
    if (s.format == c2::C2Format::kCot) c.cot.Check();
    if (sapient) c.sapient.Check();
  } catch (const std::invalid_argument& e) {
    const std::string what = e.what();
    o.Fail(what.substr(0, what.find(':')), what.substr(what.find(':') + 2));
  }
  o.Done();
  return s;
}

}  // namespace

C2Settings ParseC2Settings(io::StrictObject& site, const std::optional<GeodeticPoint>& rig_site,
                           bool demo) {
  C2Settings settings;
  if (!site.Has("c2")) return settings;
  io::StrictObject c2 = site.Object("c2");
  if (c2.Has("site")) {
    if (!demo) c2.Fail("site", "the site origin is the rig's (its \"site\"): give none here");
    settings.site = ParseOrigin(c2);
  } else if (rig_site) {
    settings.site = rig_site;
  } else {
    c2.Fail("site", demo ? "the demo needs a site origin for WGS84 outputs: "
                           "{\"lat_deg\", \"lon_deg\", \"alt_m\"}"
                         : "the rig has no site origin (site.lat_deg, lon_deg, alt_m): "
                           "C2 outputs need the WGS84 position of the site frame");
  }
  settings.queue_frames = static_cast<std::size_t>(c2.Int("queue_frames", 8, 1, 1000));
  const nlohmann::json& outputs = c2.Array("outputs");
  for (std::size_t i = 0; i < outputs.size(); ++i) {
    settings.outputs.push_back(ParseOutput(outputs[i], io::IndexPath(c2.ChildPath("outputs"), i),
                                           c2.source(), *settings.site));
  }
  c2.Done();
  return settings;
}

}  // namespace skywatch::server
