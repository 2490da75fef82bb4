// libFuzzer target: the EDS / DCF reader on arbitrary bytes. It must never crash, and what it returns
// must hold together: no errors means every object it lists can be found again.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "hal/canopen/eds.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  arkin::hal::canopen::Eds eds;
  const std::string errors =
      arkin::hal::canopen::parse_eds(std::string_view(reinterpret_cast<const char*>(data), size), "fuzz.eds", eds);
  if (errors.empty()) {
    for (const arkin::hal::canopen::EdsObject& o : eds.objects) {
      if (!eds.find(o.index, o.sub) || !eds.has_index(o.index)) __builtin_trap();
    }
  } else if (errors.rfind("fuzz.eds:", 0) != 0) {
    __builtin_trap();  // every problem names the file
  }
  return 0;
}
