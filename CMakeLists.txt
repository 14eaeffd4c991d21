cmake_minimum_required(VERSION 3.22)
project(hmpc VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

option(HMPC_BUILD_TESTS "Build the unit and integration tests" ON)
option(HMPC_BUILD_BENCH "Build the Google Benchmark suite" ON)
option(HMPC_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(HMPC_FUZZ "Build the libFuzzer targets in fuzz/ (clang; instruments the library)" OFF)

set(Boost_NO_WARN_NEW_VERSIONS ON)  # cmeel Boost 1.90 is newer than CMake 3.25 knows

# One Eigen only: the cmeel-eigen that Pinocchio's wheel was built with
# (found through CMAKE_PREFIX_PATH = .venv/.../cmeel.prefix).
find_package(Eigen3 3.4 REQUIRED CONFIG)
find_package(pinocchio 4.1 REQUIRED CONFIG)
find_package(qpOASES 3.2 REQUIRED CONFIG)
find_package(proxsuite 0.8 REQUIRED CONFIG)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)

if(Eigen3_VERSION VERSION_LESS 3.4.1)
  message(FATAL_ERROR "hmpc: Eigen ${Eigen3_VERSION} at ${Eigen3_DIR}; expected cmeel-eigen 3.4.1 "
                      "(the one Pinocchio was built with). Is CMAKE_PREFIX_PATH the venv's cmeel.prefix?")
endif()

# qpOASES ships a variables-only config: wrap it in an imported target.
add_library(hmpc_qpoases INTERFACE)
target_include_directories(hmpc_qpoases SYSTEM INTERFACE ${qpOASES_INCLUDE_DIR})
target_link_libraries(hmpc_qpoases INTERFACE ${qpOASES_LIBRARY})

set(HMPC_WARNINGS -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor)
if(HMPC_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
if(HMPC_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "hmpc: HMPC_FUZZ needs clang (CXX=clang++-14), not ${CMAKE_CXX_COMPILER_ID}")
  endif()
  # Coverage instrumentation for libFuzzer in every target; fuzz/ links the driver.
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer
                      -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

# The cmeel shared libraries carry RUNPATH=$ORIGIN only: our binaries must
# find them through their own RPATH, also once installed.
set(CMAKE_BUILD_RPATH_USE_ORIGIN OFF)
set(CMAKE_INSTALL_RPATH "${CMAKE_PREFIX_PATH}/lib")
set(CMAKE_INSTALL_RPATH_USE_LINK_PATH ON)

# --- the library -------------------------------------------------------------
file(GLOB_RECURSE HMPC_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/src/*.cpp)
add_library(hmpc ${HMPC_SOURCES})
add_library(hmpc::hmpc ALIAS hmpc)
target_include_directories(hmpc PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
                                PRIVATE ${PROJECT_SOURCE_DIR}/src)
target_compile_options(hmpc PRIVATE ${HMPC_WARNINGS})
# Eigen is public (it is in our headers); Pinocchio, qpOASES, yaml-cpp stay private.
target_link_libraries(hmpc
  PUBLIC Eigen3::Eigen
  PRIVATE pinocchio::pinocchio_default pinocchio::pinocchio_parsers hmpc_qpoases
          proxsuite::proxsuite yaml-cpp nlohmann_json::nlohmann_json)
target_compile_definitions(hmpc PRIVATE
  HMPC_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  HMPC_CMEEL_PREFIX="${CMAKE_PREFIX_PATH}")
set_target_properties(hmpc PROPERTIES POSITION_INDEPENDENT_CODE ON)

add_subdirectory(apps)
if(HMPC_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(HMPC_BUILD_BENCH AND EXISTS ${PROJECT_SOURCE_DIR}/bench/CMakeLists.txt)
  add_subdirectory(bench)
endif()
if(HMPC_FUZZ)
  add_subdirectory(fuzz)
endif()
if(EXISTS ${PROJECT_SOURCE_DIR}/examples/CMakeLists.txt)
  add_subdirectory(examples)
endif()
