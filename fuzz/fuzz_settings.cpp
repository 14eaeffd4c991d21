// libFuzzer target: the controller settings loader (make fuzz).
#include "loaders.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  hmpc::fuzz::settings_input(data, size);
  return 0;
}
