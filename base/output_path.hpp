// Output files (videos, PNGs, telemetry, reports) are checked before the first frame, so that a run that cannot
// write what it was asked to write fails at start with one line instead of after the work. A missing last folder of
// an output path is created (and said once); deeper invented trees are refused (a typo must not build
// /nonexistent/dir as root). Start-up / exit work only (std::filesystem allocates).
#pragma once

#include <string>

namespace arkin {

// Checks that `path` can be written: its folder exists (the last folder is created when its own parent exists; the
// creation is printed once on stderr as "arkin: created folder F"), `path` is not a folder, and a file there can be
// opened for writing (probed with O_APPEND, so an existing file is left as it was; a probe file that did not exist
// is removed again). `what` names the output in the message ("the telemetry summary"). Returns "" when writable,
// else one line naming the path and the reason.
std::string prepare_output_file(const std::string& path, const std::string& what);

// The same for a folder that will receive files (a PNG sequence's folder, `--out-frames`): created when only the
// last level is missing, and a probe file written and removed there.
std::string prepare_output_folder(const std::string& folder, const std::string& what);

}  // namespace arkin
