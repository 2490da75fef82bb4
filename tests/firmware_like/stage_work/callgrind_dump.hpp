// Reading callgrind's per-case dumps: one file per CALLGRIND_DUMP_STATS_AT("case") client request.
//
// callgrind writes `<out-file>.<n>` for the n-th dump and `<out-file>` itself at program termination. Each
// file names its trigger ("desc: Trigger: Client Request: <case>" or "desc: Trigger: Program termination")
// and its event totals ("totals: <Ir>", or the older "summary: <Ir>"). Only instructions (Ir) are read: they
// are deterministic for deterministic code, unlike time or cache misses. Test tooling, not realtime code.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace arkin::stage_work {

struct CallgrindDump {
  std::string file;     // path read
  std::string trigger;  // the DUMP_STATS_AT string, or "" for the program-termination dump
  bool termination = false;
  std::int64_t instructions = -1;  // totals (Ir); -1 when the file has no totals line
};

// Parses one dump file's text. `file` is only recorded.
CallgrindDump parse_callgrind_dump(const std::string& text, const std::string& file);

// Every dump in `folder` whose name starts with `prefix` (e.g. "callgrind.out"), in dump order (n ascending,
// the termination dump last). `error` is set when the folder cannot be read or a file has no totals.
std::vector<CallgrindDump> read_callgrind_dumps(const std::string& folder, const std::string& prefix,
                                                std::string* error);

}  // namespace arkin::stage_work
