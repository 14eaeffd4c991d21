# libFuzzer targets (HMPC_FUZZ=ON, clang): `make fuzz` builds and runs them.
foreach(name fuzz_task fuzz_robot fuzz_settings fuzz_step fuzz_cases)
  add_executable(${name} ${name}.cpp)
  target_compile_options(${name} PRIVATE ${HMPC_WARNINGS} -fsanitize=fuzzer)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  target_compile_definitions(${name} PRIVATE HMPC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  target_link_libraries(${name} PRIVATE hmpc::hmpc)
endforeach()
