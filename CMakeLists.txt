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

# Built as a Python package (scikit-build-core, pyproject.toml): the C++
# wheels are in the building Python's site-packages.
if(SKBUILD)
  execute_process(COMMAND "${Python_EXECUTABLE}" -c "import sysconfig; print(sysconfig.get_paths()['purelib'])"
                  OUTPUT_VARIABLE HMPC_SITE_PACKAGES OUTPUT_STRIP_TRAILING_WHITESPACE)
  list(PREPEND CMAKE_PREFIX_PATH "${HMPC_SITE_PACKAGES}/cmeel.prefix")
endif()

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

# --- MuJoCo (physics plant, src/sim/mujoco_plant.cpp) -------------------------
# From the pinned `mujoco-core` wheel (requirements.txt): its C headers and
# libmujoco.so.X.Y.Z in <venv>/lib/python3.11/site-packages/mujoco. Found from
# CMAKE_PREFIX_PATH (= <venv>/.../site-packages/cmeel.prefix) or HMPC_MUJOCO_DIR.
# Linked by full path: the build RPATH (and the install RPATH, through
# CMAKE_INSTALL_RPATH_USE_LINK_PATH) carries its folder. Private to hmpc:
# no MuJoCo header is in include/.
set(HMPC_MUJOCO_HINTS "")
foreach(prefix ${CMAKE_PREFIX_PATH})
  list(APPEND HMPC_MUJOCO_HINTS "${prefix}/../mujoco")
endforeach()
find_path(HMPC_MUJOCO_INCLUDE_DIR mujoco/mujoco.h
          HINTS ${HMPC_MUJOCO_DIR}/include ${HMPC_MUJOCO_HINTS} PATH_SUFFIXES include NO_DEFAULT_PATH)
file(GLOB HMPC_MUJOCO_LIBRARIES "${HMPC_MUJOCO_INCLUDE_DIR}/../libmujoco.so.*")
if(NOT HMPC_MUJOCO_INCLUDE_DIR OR NOT HMPC_MUJOCO_LIBRARIES)
  message(FATAL_ERROR "hmpc: MuJoCo not found (mujoco/include/mujoco/mujoco.h and libmujoco.so.* of "
                      "the mujoco-core wheel beside ${CMAKE_PREFIX_PATH}). Run `make setup`, or set HMPC_MUJOCO_DIR.")
endif()
list(GET HMPC_MUJOCO_LIBRARIES 0 HMPC_MUJOCO_LIBRARY)
get_filename_component(HMPC_MUJOCO_LIBRARY ${HMPC_MUJOCO_LIBRARY} ABSOLUTE)
get_filename_component(HMPC_MUJOCO_SONAME ${HMPC_MUJOCO_LIBRARY} NAME)
add_library(hmpc_mujoco SHARED IMPORTED)
set_target_properties(hmpc_mujoco PROPERTIES IMPORTED_LOCATION ${HMPC_MUJOCO_LIBRARY}
                      IMPORTED_SONAME ${HMPC_MUJOCO_SONAME})
target_include_directories(hmpc_mujoco SYSTEM INTERFACE ${HMPC_MUJOCO_INCLUDE_DIR})
message(STATUS "hmpc: MuJoCo ${HMPC_MUJOCO_SONAME} at ${HMPC_MUJOCO_LIBRARY}")
# --- end MuJoCo -----------------------------------------------------------------

# console_bridge (urdfdom's logger, a cmeel wheel without a CMake config):
# the robot loader collects urdfdom's messages instead of letting them print.
find_library(HMPC_CONSOLE_BRIDGE_LIBRARY console_bridge HINTS ${CMAKE_PREFIX_PATH}
             PATH_SUFFIXES lib NO_DEFAULT_PATH)
find_path(HMPC_CONSOLE_BRIDGE_INCLUDE_DIR console_bridge/console.h HINTS ${CMAKE_PREFIX_PATH}
          PATH_SUFFIXES include NO_DEFAULT_PATH)
if(NOT HMPC_CONSOLE_BRIDGE_LIBRARY OR NOT HMPC_CONSOLE_BRIDGE_INCLUDE_DIR)
  message(FATAL_ERROR "hmpc: console_bridge not found beside ${CMAKE_PREFIX_PATH} (cmeel-console-bridge)")
endif()
add_library(hmpc_console_bridge INTERFACE)
target_include_directories(hmpc_console_bridge SYSTEM INTERFACE ${HMPC_CONSOLE_BRIDGE_INCLUDE_DIR})
target_link_libraries(hmpc_console_bridge INTERFACE ${HMPC_CONSOLE_BRIDGE_LIBRARY})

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
# The control loop's numerics (QP builds and solver), listed one by one: they
# are compiled for HMPC_KERNEL_ARCH below, so none of them may include
# Pinocchio (whose inline code must match the wheel's baseline build).
set(HMPC_KERNEL_SOURCES
  src/control/constraints.cpp
  src/control/controllers.cpp
  src/control/cost.cpp
  src/control/level.cpp
  src/control/prediction.cpp
  src/control/safety.cpp
  src/qp/dual_active_set.cpp
  src/qp/qp.cpp)
list(TRANSFORM HMPC_KERNEL_SOURCES PREPEND ${PROJECT_SOURCE_DIR}/)
file(GLOB_RECURSE HMPC_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/src/*.cpp)
list(REMOVE_ITEM HMPC_SOURCES ${HMPC_KERNEL_SOURCES})
add_library(hmpc_kernels OBJECT ${HMPC_KERNEL_SOURCES})
add_library(hmpc ${HMPC_SOURCES} $<TARGET_OBJECTS:hmpc_kernels>)
add_library(hmpc::hmpc ALIAS hmpc)
foreach(t hmpc hmpc_kernels)
  target_include_directories(${t} PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
                                  PRIVATE ${PROJECT_SOURCE_DIR}/src)
  target_compile_options(${t} PRIVATE ${HMPC_WARNINGS})
  set_target_properties(${t} PROPERTIES POSITION_INDEPENDENT_CODE ON)
endforeach()
# Eigen is public (it is in our headers); Pinocchio, qpOASES, yaml-cpp stay private.
target_link_libraries(hmpc_kernels PUBLIC Eigen3::Eigen)
target_link_libraries(hmpc
  PUBLIC Eigen3::Eigen
  PRIVATE pinocchio::pinocchio_default pinocchio::pinocchio_parsers hmpc_qpoases
          proxsuite::proxsuite yaml-cpp nlohmann_json::nlohmann_json hmpc_mujoco
          hmpc_console_bridge)
target_compile_definitions(hmpc PRIVATE
  HMPC_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  HMPC_CMEEL_PREFIX="${CMAKE_PREFIX_PATH}")

# Eigen's memory model, fixed for every translation unit and every consumer:
# 16-byte alignment and plain malloc, as in the Pinocchio wheel (built for
# baseline x86-64). Without these, a unit compiled with AVX (below, or a
# user's -march=native) switches Eigen to 32-byte handmade aligned
# allocation, and memory allocated on one side and freed on the other
# crashes (e.g. a double free in ~HierarchicalController). GCC's ASan
# (__SANITIZE_ADDRESS__) makes the same switch: this also covers make sanitize.
target_compile_definitions(hmpc PUBLIC EIGEN_MAX_ALIGN_BYTES=16 EIGEN_MALLOC_ALREADY_ALIGNED=1)
target_compile_definitions(hmpc_kernels PUBLIC EIGEN_MAX_ALIGN_BYTES=16 EIGEN_MALLOC_ALREADY_ALIGNED=1)

# Instruction set of hmpc_kernels: x86-64-v3 (AVX2 + FMA) when this machine
# has it ("auto"), baseline otherwise (docs/performance.md has the gain). A
# library built with x86-64-v3 needs a CPU with AVX2 and FMA, as
# -march=native does; set HMPC_ARCH=none for others.
set(HMPC_ARCH "auto" CACHE STRING "ISA of the QP kernels: auto | x86-64-v3 | none")
set_property(CACHE HMPC_ARCH PROPERTY STRINGS auto x86-64-v3 none)
set(HMPC_KERNEL_ARCH "")
if(HMPC_ARCH STREQUAL "auto")
  include(CheckCXXCompilerFlag)
  include(CheckCXXSourceRuns)
  check_cxx_compiler_flag(-march=x86-64-v3 HMPC_COMPILER_HAS_V3)
  if(HMPC_COMPILER_HAS_V3)
    check_cxx_source_runs([=[
      int main() {
        __builtin_cpu_init();
        return __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma") ? 0 : 1;
      }]=] HMPC_HOST_HAS_V3)
  endif()
  if(HMPC_COMPILER_HAS_V3 AND HMPC_HOST_HAS_V3)
    set(HMPC_KERNEL_ARCH x86-64-v3)
  endif()
elseif(HMPC_ARCH STREQUAL "x86-64-v3")
  set(HMPC_KERNEL_ARCH x86-64-v3)
elseif(NOT HMPC_ARCH STREQUAL "none")
  message(FATAL_ERROR "hmpc: HMPC_ARCH=${HMPC_ARCH}; expected auto, x86-64-v3 or none")
endif()
if(HMPC_KERNEL_ARCH)
  target_compile_options(hmpc_kernels PRIVATE -march=${HMPC_KERNEL_ARCH})
  message(STATUS "hmpc: control-loop numerics built for ${HMPC_KERNEL_ARCH} (HMPC_ARCH=${HMPC_ARCH})")
else()
  message(STATUS "hmpc: control-loop numerics built for baseline x86-64 (HMPC_ARCH=${HMPC_ARCH})")
endif()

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
option(HMPC_BUILD_PYTHON "Build the Python bindings (python/bindings)" OFF)
if(HMPC_BUILD_PYTHON)
  add_subdirectory(python/bindings)
endif()
