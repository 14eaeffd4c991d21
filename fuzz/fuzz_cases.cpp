// libFuzzer target: the case-file YAML parser of hmpc tune --cases (make fuzz).
#include "loaders.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  hmpc::fuzz::cases_input(data, size);
  return 0;
}
