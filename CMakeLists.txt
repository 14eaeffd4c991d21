cmake_minimum_required(VERSION 3.22)
project(hmpc VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

# Tests and benchmarks only when hmpc is the top-level project (not when a
# consumer pulls it in with add_subdirectory or FetchContent).
option(HMPC_BUILD_TESTS "Build the unit and integration tests" ${PROJECT_IS_TOP_LEVEL})
option(HMPC_BUILD_BENCH "Build the Google Benchmark suite" ${PROJECT_IS_TOP_LEVEL})
option(HMPC_BUILD_APPS "Build the hmpc command-line program (apps/)" ON)
option(HMPC_BUILD_PYTHON "Build the Python bindings (python/bindings)" OFF)
option(HMPC_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(HMPC_FUZZ "Build the libFuzzer targets in fuzz/ (clang; instruments the library)" OFF)

# Built as a Python package (scikit-build-core, pyproject.toml): the C++
# wheels are in the building Python's site-packages.
# Every cmeel.prefix on the building Python's path: the venv's with
# --no-build-isolation (make python), pip's isolated build environment's
# with `pip install .`.
if(SKBUILD)
  execute_process(
    COMMAND "${Python_EXECUTABLE}" -c
            "import os, sys; print(';'.join(p + '/cmeel.prefix' for p in sys.path if os.path.isdir(p + '/cmeel.prefix')))"
    OUTPUT_VARIABLE HMPC_CMEEL_PREFIXES OUTPUT_STRIP_TRAILING_WHITESPACE)
  if(NOT HMPC_CMEEL_PREFIXES)
    message(FATAL_ERROR "hmpc: no cmeel.prefix on ${Python_EXECUTABLE}'s path (the pinned C++ wheels of pyproject.toml)")
  endif()
  list(PREPEND CMAKE_PREFIX_PATH ${HMPC_CMEEL_PREFIXES})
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
# Linked by full path: the build RPATH and the install RPATH
# (HMPC_DEPENDENCY_RPATH below) carry its folder. Private to hmpc: no MuJoCo
# header is in include/.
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
# No absolute path in the __FILE__ of what is installed (assertions; the
# dependencies' headers' diagnostics, e.g. ProxSuite's and Pinocchio's): the
# source tree and the dependency prefixes, as given and resolved, are mapped
# to relative paths (docs/install.md). Debug information keeps them.
set(HMPC_PATH_MAPS "")
foreach(dir ${PROJECT_SOURCE_DIR} ${CMAKE_PREFIX_PATH} ${HMPC_MUJOCO_INCLUDE_DIR})
  file(REAL_PATH ${dir} real)
  foreach(d ${dir} ${real})
    list(APPEND HMPC_PATH_MAPS "-fmacro-prefix-map=${d}/=")
  endforeach()
endforeach()
list(REMOVE_DUPLICATES HMPC_PATH_MAPS)
# ASan + UBSan in every target (make sanitize). HMPC_FUZZ (clang) adds
# libFuzzer's coverage instrumentation to the loaders' sources (below) and
# builds fuzz/: one instrumented build serves the suite and the fuzzers.
if(HMPC_SANITIZE OR HMPC_FUZZ)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
if(HMPC_FUZZ AND NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "hmpc: HMPC_FUZZ needs clang (CXX=clang++-14), not ${CMAKE_CXX_COMPILER_ID}")
endif()

include(GNUInstallDirs)

# RPATH (docs/install.md). The cmeel shared libraries carry RUNPATH=$ORIGIN
# only: our binaries must find them through their own RPATH, also once
# installed. hmpc's own library is found relative to $ORIGIN (the CLI in
# <prefix>/bin: $ORIGIN/../lib); its dependencies live outside the install
# prefix (the venv's cmeel.prefix/lib and site-packages/mujoco), chosen at
# configure time while the prefix is chosen at install time, so their
# folders are absolute entries: the dependency prefixes' lib/ and MuJoCo's.
# CMAKE_INSTALL_RPATH_USE_LINK_PATH skips folders inside the source tree,
# where .venv usually is: the cmeel and MuJoCo folders are listed explicitly.
set(CMAKE_BUILD_RPATH_USE_ORIGIN OFF)
set(CMAKE_INSTALL_RPATH_USE_LINK_PATH ON)
set(HMPC_DEPENDENCY_RPATH "")
foreach(prefix ${CMAKE_PREFIX_PATH})
  if(IS_DIRECTORY ${prefix}/lib)
    list(APPEND HMPC_DEPENDENCY_RPATH ${prefix}/lib)
  endif()
endforeach()
get_filename_component(dir ${HMPC_MUJOCO_LIBRARY} DIRECTORY)
list(APPEND HMPC_DEPENDENCY_RPATH ${dir})
list(REMOVE_DUPLICATES HMPC_DEPENDENCY_RPATH)
file(RELATIVE_PATH HMPC_BIN_TO_LIB ${CMAKE_INSTALL_FULL_BINDIR} ${CMAKE_INSTALL_FULL_LIBDIR})

# --- the library -------------------------------------------------------------
file(GLOB_RECURSE HMPC_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/src/*.cpp)
# SHARED: the private dependencies (Pinocchio, MuJoCo, qpOASES, ProxSuite,
# yaml-cpp) stay out of a consumer's link line and find_package.
find_package(Threads REQUIRED)  # hmpc tune's workers (src/eval/tune.cpp)
add_library(hmpc SHARED ${HMPC_SOURCES})
add_library(hmpc::hmpc ALIAS hmpc)
# 0.x: every minor version may break the ABI.
set_target_properties(hmpc PROPERTIES VERSION ${PROJECT_VERSION}
                      SOVERSION ${PROJECT_VERSION_MAJOR}.${PROJECT_VERSION_MINOR}
                      INSTALL_RPATH "${HMPC_DEPENDENCY_RPATH}")
target_include_directories(hmpc PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
                                       $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
                                PRIVATE ${PROJECT_SOURCE_DIR}/src)
target_compile_options(hmpc PRIVATE ${HMPC_WARNINGS} ${HMPC_PATH_MAPS})
# Inline functions (Eigen's, Pinocchio's, ours) stay inside libhmpc: a
# consumer's copies, compiled with other flags, cannot interpose them.
set_target_properties(hmpc PROPERTIES POSITION_INDEPENDENT_CODE ON VISIBILITY_INLINES_HIDDEN ON)
# libFuzzer's coverage (HMPC_FUZZ) on what the fuzz targets reach: the file
# readers, the module library, the robot and task models. The control
# kernels and the plants stay without it: the closed-loop tests that run in
# the same build would pay for its comparison hooks.
if(HMPC_FUZZ)
  file(GLOB HMPC_FUZZED_SOURCES ${PROJECT_SOURCE_DIR}/src/io/*.cpp ${PROJECT_SOURCE_DIR}/src/task/*.cpp)
  list(APPEND HMPC_FUZZED_SOURCES ${PROJECT_SOURCE_DIR}/src/common.cpp
       ${PROJECT_SOURCE_DIR}/src/control/settings.cpp ${PROJECT_SOURCE_DIR}/src/robot/modules.cpp
       ${PROJECT_SOURCE_DIR}/src/robot/robot_model.cpp)
  set_source_files_properties(${HMPC_FUZZED_SOURCES} TARGET_DIRECTORY hmpc PROPERTIES
                              COMPILE_OPTIONS -fsanitize=fuzzer-no-link)
endif()
# The public headers need C++20 in the consumer too.
target_compile_features(hmpc PUBLIC cxx_std_20)
# Eigen is public (it is in our headers); Pinocchio, qpOASES, yaml-cpp stay private.
target_link_libraries(hmpc
  PUBLIC Eigen3::Eigen
  PRIVATE pinocchio::pinocchio_default pinocchio::pinocchio_parsers hmpc_qpoases
          proxsuite::proxsuite yaml-cpp nlohmann_json::nlohmann_json hmpc_mujoco
          hmpc_console_bridge Threads::Threads ${CMAKE_DL_LIBS})
# hmpc::data_dir() (src/io/data.cpp): the shipped data relative to the
# library, <libdir>/<this>, a relative path (no absolute path is compiled in).
file(RELATIVE_PATH HMPC_LIB_TO_DATA ${CMAKE_INSTALL_FULL_LIBDIR} ${CMAKE_INSTALL_FULL_DATADIR}/hmpc)
if(SKBUILD)
  set(HMPC_LIB_TO_DATA share/hmpc)  # the wheel: hmpc/libhmpc.so, hmpc/share/hmpc
endif()
set_property(SOURCE ${PROJECT_SOURCE_DIR}/src/io/data.cpp APPEND PROPERTY COMPILE_DEFINITIONS
             HMPC_LIB_TO_DATA="${HMPC_LIB_TO_DATA}")

# Eigen's memory model, one and the same in every translation unit of hmpc,
# of the Pinocchio wheel (built for baseline x86-64) and of every consumer
# (public definitions): 16-byte alignment, and plain malloc, which returns
# 16-byte-aligned blocks. A unit compiled with AVX (-mavx, -march=native)
# would assume 32 bytes: its Eigen either switches to handmade aligned
# allocation (memory allocated on one side and freed on the other crashes)
# or, told that malloc aligns, packs its products into 16-byte-aligned
# buffers with 32-byte stores (a crash once a buffer is large enough to be
# on the heap). So no unit that includes Eigen is built with AVX; hmpc's own
# dense kernels (src/math/dense_kernels.cpp: raw loops, no Eigen packets)
# carry an AVX2 + FMA build beside the baseline one, chosen by CPU feature. include/hmpc/common.hpp checks this at
# compile time, in hmpc and in every consumer (docs/install.md).
target_compile_definitions(hmpc PUBLIC EIGEN_MAX_ALIGN_BYTES=16 EIGEN_MALLOC_ALREADY_ALIGNED=1)

# --- shipped data in the build tree ---------------------------------------------
# <build>/share/hmpc/{robots,tasks,python} link to the source folders, so that
# data_dir() finds them beside the built library as it does when installed.
if(CMAKE_LIBRARY_OUTPUT_DIRECTORY)
  set(HMPC_BUILD_DATA_DIR ${CMAKE_LIBRARY_OUTPUT_DIRECTORY}/share/hmpc)
else()
  set(HMPC_BUILD_DATA_DIR ${CMAKE_CURRENT_BINARY_DIR}/share/hmpc)
endif()
file(MAKE_DIRECTORY ${HMPC_BUILD_DATA_DIR})
foreach(d robots tasks settings python)
  if(NOT EXISTS ${HMPC_BUILD_DATA_DIR}/${d})
    file(CREATE_LINK ${PROJECT_SOURCE_DIR}/${d} ${HMPC_BUILD_DATA_DIR}/${d} SYMBOLIC)
  endif()
endforeach()

# --- install (docs/install.md) -------------------------------------------------
if(SKBUILD)
  # The Python wheel (pyproject.toml): site-packages/hmpc/ holds libhmpc, the
  # extension (python/bindings) and the shipped data; the C++ wheels'
  # libraries are found relative to it, in the same site-packages.
  # One file, no version symlinks (a wheel is a zip: they would be copies).
  set_target_properties(hmpc PROPERTIES INSTALL_RPATH "$ORIGIN/../cmeel.prefix/lib;$ORIGIN/../mujoco")
  set_property(TARGET hmpc PROPERTY VERSION)
  set_property(TARGET hmpc PROPERTY SOVERSION)
  install(TARGETS hmpc LIBRARY DESTINATION hmpc)
  install(DIRECTORY robots tasks settings DESTINATION hmpc/share/hmpc)
else()
include(CMakePackageConfigHelpers)
set(HMPC_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/hmpc)
install(TARGETS hmpc EXPORT hmpcTargets
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY include/hmpc DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(DIRECTORY robots tasks settings DESTINATION ${CMAKE_INSTALL_DATADIR}/hmpc)
# The report scripts the CLI runs (not their tests, not the bindings).
file(GLOB HMPC_PYTHON_SCRIPTS ${PROJECT_SOURCE_DIR}/python/*.py)
install(FILES ${HMPC_PYTHON_SCRIPTS} DESTINATION ${CMAKE_INSTALL_DATADIR}/hmpc/python)
install(EXPORT hmpcTargets NAMESPACE hmpc:: DESTINATION ${HMPC_CMAKE_DIR})
configure_package_config_file(cmake/hmpcConfig.cmake.in ${PROJECT_BINARY_DIR}/hmpcConfig.cmake
                              INSTALL_DESTINATION ${HMPC_CMAKE_DIR})
write_basic_package_version_file(${PROJECT_BINARY_DIR}/hmpcConfigVersion.cmake
                                 COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/hmpcConfig.cmake ${PROJECT_BINARY_DIR}/hmpcConfigVersion.cmake
        DESTINATION ${HMPC_CMAKE_DIR})
endif()

if(HMPC_BUILD_APPS)
  add_subdirectory(apps)
endif()
if(HMPC_BUILD_TESTS)
  if(NOT HMPC_BUILD_APPS)
    message(FATAL_ERROR "hmpc: HMPC_BUILD_TESTS=ON needs HMPC_BUILD_APPS=ON (the tests run the CLI)")
  endif()
  enable_testing()
  add_subdirectory(tests)
endif()
# After enable_testing(): python/bindings registers the pytest suite.
if(HMPC_BUILD_PYTHON)
  add_subdirectory(python/bindings)
endif()
if(HMPC_BUILD_BENCH AND EXISTS ${PROJECT_SOURCE_DIR}/bench/CMakeLists.txt)
  add_subdirectory(bench)
endif()
if(HMPC_FUZZ)
  add_subdirectory(fuzz)
endif()
if(PROJECT_IS_TOP_LEVEL AND NOT SKBUILD AND EXISTS ${PROJECT_SOURCE_DIR}/examples/CMakeLists.txt)
  add_subdirectory(examples)
endif()
