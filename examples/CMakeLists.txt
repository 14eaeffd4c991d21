# Examples: small programs on hmpc's public API, built with the library and
# run by ctest (short runs) so that they keep compiling and working.
add_executable(own_loop own_loop.cpp)
target_compile_options(own_loop PRIVATE ${HMPC_WARNINGS})
target_link_libraries(own_loop PRIVATE hmpc::hmpc)
if(HMPC_BUILD_TESTS)
  # From a folder without robots/: the shipped files come from data_dir()
  # (<build>/share/hmpc).
  add_test(NAME example_own_loop COMMAND own_loop --seconds 2
           WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
  set_tests_properties(example_own_loop PROPERTIES LABELS example)
endif()
