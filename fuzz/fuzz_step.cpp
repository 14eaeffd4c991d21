// libFuzzer target: Controller::step with hostile times and states (make fuzz).
#include "loaders.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  hmpc::fuzz::step_input(data, size);
  return 0;
}
