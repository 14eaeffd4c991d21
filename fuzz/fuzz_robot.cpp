// libFuzzer target: the robot YAML loader, the module library and the URDF
// it generates, through Pinocchio (make fuzz).
#include "loaders.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  hmpc::fuzz::robot_input(data, size);
  return 0;
}
