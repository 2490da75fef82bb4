// open_sink() of the firmware build (no OpenCV): the core sinks; MP4 and windows are not in this build.
#include "hal/sink/frame_sink.hpp"

namespace arkin::hal {

SinkOpenResult open_sink(const std::string& description, int width, int height) {
  const std::string kind = description.substr(0, description.find(':'));
  if (kind == "mp4" || kind == "window") {
    return {nullptr, "sink \"" + description + "\": " + kind +
                         " is not in this build (firmware build without OpenCV: png:, fb:, hash: or none)"};
  }
  return open_core_sink(description, width, height);
}

}  // namespace arkin::hal
