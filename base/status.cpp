#include "base/status.hpp"

namespace arkin {

const char* to_string(StatusCode code) noexcept {
  switch (code) {
    case StatusCode::kOk: return "ok";
    case StatusCode::kInvalidArgument: return "invalid argument";
    case StatusCode::kCapacityExceeded: return "capacity exceeded";
    case StatusCode::kNotFound: return "not found";
    case StatusCode::kOutOfRange: return "out of range";
    case StatusCode::kTimeout: return "timeout";
    case StatusCode::kIoError: return "i/o error";
    case StatusCode::kParseError: return "parse error";
    case StatusCode::kFault: return "fault";
    case StatusCode::kUnavailable: return "unavailable";
  }
  return "unknown status";
}

}  // namespace arkin
