// libFuzzer target: the task YAML parser (make fuzz).
#include "loaders.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  hmpc::fuzz::task_input(data, size);
  return 0;
}
