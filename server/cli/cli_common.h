#pragma once
// Shared pieces of the sub-commands. Every sub-command registers itself with
// Add<Name>Command(app, &run): it declares flags and sets `run` to the action
// executed after parsing. Actions return the exit status; bad input is thrown
// as InputError and becomes exit 2 with one line on stderr (main.cc).
#include <CLI/CLI.hpp>
#include <functional>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "engine/core/modality.h"

namespace skywatch::cli {

using Action = std::function<int()>;

// Exit statuses (docs/conventions.md).
inline constexpr int kExitOk = 0;
inline constexpr int kExitBadInput = 2;

// Prints "skywatch <command>: not implemented yet (<where>)" and returns 2.
int NotImplemented(const std::string& command, const std::string& where);

// Parses repeated "ID=FILE" values (e.g. --video cam1=a.mkv); throws
// InputError naming the flag for a malformed or duplicate entry.
std::map<std::string, std::string> ParseIdPairs(const std::vector<std::string>& values,
                                                const std::string& flag);

// Parses "A,B,..." (finite numbers, at least one); throws InputError naming
// the flag and the item that is not a number.
std::vector<double> ParseNumberList(const std::string& text, const std::string& flag);

// The cameras' modalities given by repeated --modality values, by camera
// id: "MODALITY" for every camera of `cameras`, "ID=MODALITY" for one
// (overrides the former); MODALITY is auto, visible, thermal or
// mono-visible; a camera given none is not in the result (it runs with the
// rig's: CameraModalities, engine/camera/rig.h; docs/classification.md
// "Modalities"). Throws InputError naming the flag and the value for a bad
// modality, an ID not in `cameras`, or a camera (or "every camera") given twice.
ModalityChoices ParseModalities(const std::vector<std::string>& values,
                                const std::set<std::string>& cameras, const std::string& flag);

}  // namespace skywatch::cli
