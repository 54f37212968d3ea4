// skywatch export cot|sapient|asterix: what the live C2 output of that kind
// sends for the rows of a tracks.csv, written to one file (spec "C2
// exports", docs/c2.md): CoT one event a line, SAPIENT framed messages and
// ASTERIX CAT062 data blocks back to back.
#include <cstdio>
#include <iostream>
#include <memory>
#include <stdexcept>

#include "engine/c2/c2_encoder.h"
#include "engine/c2/ulid.h"
#include "engine/core/atomic_file.h"
#include "engine/core/error.h"
#include "engine/io/csv_io.h"
#include "engine/io/rig_io.h"
#include "server/cli/commands.h"

namespace skywatch::cli {
namespace {

struct ExportOptions {
  std::string format, rig, tracks, epoch, out;
  std::string affiliation = "u";
  std::string uid_prefix = "skywatch";
  double stale_s = 5;
  std::string node_id;  // "" = derived from the site origin
  int sac = 0, sic = 1, service_id = 1;
};

int RunExport(const ExportOptions& o) {
  const auto format = c2::ParseC2Format(o.format);
  if (!format)
    throw InputError("export: unknown format '" + o.format + "' (cot, sapient, asterix)");
  const auto epoch = c2::ParseUtcIso8601(o.epoch);
  if (!epoch) {
    throw InputError("--epoch: '" + o.epoch +
                     "' is not an ISO 8601 UTC time such as 2026-06-01T12:00:00Z");
  }
  const Rig rig = ReadRig(o.rig);
  if (!rig.site) {
    throw InputError(o.rig +
                     ": site: the rig has no site origin (site.lat_deg, lon_deg, alt_m): "
                     "export needs the WGS84 position of the site frame");
  }
  c2::C2Options options;
  if (o.affiliation.size() != 1) throw InputError("--affiliation: one letter of f h u p a n s j k");
  options.cot.affiliation = o.affiliation[0];
  options.cot.uid_prefix = o.uid_prefix;
  options.cot.stale_s = o.stale_s;
  options.sapient.node_id = o.node_id.empty() ? c2::DefaultSapientNodeId(*rig.site) : o.node_id;
  options.sapient.session_start = *epoch;
  options.asterix.sac = o.sac;
  options.asterix.sic = o.sic;
  options.asterix.service_id = o.service_id;
  std::unique_ptr<c2::C2Encoder> encoder;
  try {
    encoder = std::make_unique<c2::C2Encoder>(*format, options, *rig.site, *epoch);
  } catch (const std::invalid_argument& e) {
    throw InputError(std::string("export ") + o.format + ": " + e.what());
  }
  const std::vector<c2::C2Frame> frames = c2::FramesFromTrackRows(ReadTracks(o.tracks));
  std::size_t messages = 0, rows = 0;
  WriteFileAtomically(o.out, [&](std::ostream& out) {
    for (const c2::C2Frame& frame : frames) {
      rows += frame.tracks.size();
      for (const std::string& m : encoder->Encode(frame)) {
        out << encoder->ForFile(m);
        ++messages;
      }
    }
  });
  std::cout << "export " << o.format << ": " << rows << " track rows in " << frames.size()
            << " frame sets, " << messages << " messages -> " << o.out << "\n";
  return kExitOk;
}

}  // namespace

void AddExportCommand(CLI::App& app, Action* run) {
  auto o = std::make_shared<ExportOptions>();
  auto* cmd = app.add_subcommand(
      "export",
      "Write what a live C2 output sends for the rows of a tracks.csv: Cursor on Target (one "
      "event a line), SAPIENT BSI Flex 335 v2.0 (length-prefixed SapientMessages) or ASTERIX "
      "CAT062 (one data block per frame set); positions in WGS84 from the rig's site origin");
  cmd->add_option("format", o->format, "cot, sapient or asterix")->required();
  cmd->add_option("--rig", o->rig, "rig.json with a site origin (site.lat_deg, lon_deg, alt_m)")
      ->required();
  cmd->add_option("--tracks", o->tracks, "tracks.csv")->required();
  cmd->add_option("--epoch", o->epoch, "UTC time of t = 0, ISO 8601 (2026-06-01T12:00:00Z)")
      ->required();
  cmd->add_option("--out", o->out, "file to write")->required();
  cmd->add_option("--affiliation", o->affiliation,
                  "cot: the type's affiliation letter (f h u p a n s j k)")
      ->capture_default_str();
  cmd->add_option("--uid-prefix", o->uid_prefix, "cot: uid <prefix>-track-<id>")
      ->capture_default_str();
  cmd->add_option("--stale-s", o->stale_s, "cot: stale = time + this")->capture_default_str();
  cmd->add_option("--node-id", o->node_id,
                  "sapient: this node's lower-case UUID v4 (default: one derived from the site "
                  "origin)");
  cmd->add_option("--sac", o->sac, "asterix: I062/010 system area code")->capture_default_str();
  cmd->add_option("--sic", o->sic, "asterix: I062/010 system identification code")
      ->capture_default_str();
  cmd->add_option("--service-id", o->service_id, "asterix: I062/015")->capture_default_str();
  cmd->callback([run, o] { *run = [o] { return RunExport(*o); }; });
}

}  // namespace skywatch::cli
