find_package(GTest REQUIRED)
# Every tests/**/test_*.cpp is one test executable, registered with CTest.
# Tests run from the source tree so relative paths (robots/, tasks/) resolve.
file(GLOB_RECURSE HMPC_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
# Registered below in two shards.
set(HMPC_SHARDED_TESTS test_true_limits)
# The `matrix` tests (below) are measurements over hundreds of closed loops,
# never run under the sanitizers: the sanitizer build does not compile them.
set(HMPC_MATRIX_TESTS test_true_limits test_tuned_settings)
foreach(src ${HMPC_TEST_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  if(HMPC_SANITIZE AND name IN_LIST HMPC_MATRIX_TESTS)
    continue()
  endif()
  add_executable(${name} ${src})
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/src)
  target_compile_options(${name} PRIVATE ${HMPC_WARNINGS})
  target_compile_definitions(${name} PRIVATE HMPC_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                             HMPC_CLI="$<TARGET_FILE:hmpc_cli>")
  target_link_libraries(${name} PRIVATE hmpc::hmpc GTest::gtest GTest::gtest_main)
  if(NOT name IN_LIST HMPC_SHARDED_TESTS)
    add_test(NAME ${name} COMMAND ${name} WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  endif()
  add_dependencies(${name} hmpc_cli)
endforeach()

# Under the sanitizers (make sanitize: every test about 5-10 times slower)
# the closed-loop matrices run on a subset, the same code paths on fewer arms:
# the full matrices run in the Release build (make test), and so do the
# rates over many closed loops (test_fallbacks' singular-path returns). The
# allocation counts over whole runs (every arm, the default and ProxSuite
# backends) are left to the Release build too: what ASan would add there, the
# other closed loops under it cover.
if(HMPC_SANITIZE)
  set_tests_properties(test_step_allocations PROPERTIES ENVIRONMENT
    "GTEST_FILTER=StepAllocations.QpOasesBackendAllocatesOnlyInsideTheSolver")
  set_tests_properties(test_dual_active_set_loop PROPERTIES ENVIRONMENT "GTEST_FILTER=*/D")
  set_tests_properties(test_closed_loop PROPERTIES ENVIRONMENT
    "GTEST_FILTER=Hierarchy.*:Safety.*:DelayCompensation.*:*SpiralLoop*/D_*:*SpiralLoop*/panda_*:*Hierarchy.*/3")
  set_tests_properties(test_real_arms PROPERTIES ENVIRONMENT
    "GTEST_FILTER=RealArms.*:*RealArmLoop*/so100_*:*RealArmLoop*/kinova_j2s6s200_square_*")
  set_tests_properties(test_fallbacks PROPERTIES ENVIRONMENT
    "GTEST_FILTER=-HardTasks.*EndBackAtTheStart")
  set_tests_properties(test_presets PROPERTIES ENVIRONMENT
    "GTEST_FILTER=-*PaperPresetLoop*/B_*:*PaperPresetLoop*/C_*:*PaperPresetLoop*/E_*")
endif()

# The robot layer's dynamics (dynamics.hpp) against Pinocchio itself, which
# libhmpc keeps private: this test links it.
if(TARGET test_robot_dynamics)
  target_link_libraries(test_robot_dynamics PRIVATE pinocchio::pinocchio_default)
endif()

# The shipped tuned settings against the settings they must beat: 100
# closed loops of the training set, a measurement rather than a code path;
# labelled `matrix` (left out of make sanitize).
if(TARGET test_tuned_settings)
  set_tests_properties(test_tuned_settings PROPERTIES LABELS matrix)
endif()

# The Python report scripts' own tests (fabricated compare directories); not
# under the sanitizers, which instrument no Python.
if(NOT HMPC_SANITIZE)
add_test(NAME python_report
         COMMAND ${PROJECT_SOURCE_DIR}/.venv/bin/python -m unittest discover -s python/tests
         WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
set_tests_properties(python_report PROPERTIES ENVIRONMENT "MPLBACKEND=Agg")

# The house's rules on the tree (tests/tools/test_house.py): the layers'
# include order and no include cycle, the docs' links, no function in src/
# or apps/ over 120 lines (lizard).
add_test(NAME house
         COMMAND ${PROJECT_SOURCE_DIR}/.venv/bin/python -m unittest discover -s tests/tools
         WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})

# The 3-D replay (hmpc view, report.html; docs/viewer.md), on real runs of
# the CLI in temporary folders: the pages' contents and the refusal of
# corrupt run directories (viewer_files), and the pages in Debian's headless
# Chromium through selenium (viewer_browser; it fails, not skips, when
# chromium or chromium-driver is missing: scripts/setup.sh installs them).
foreach(t files browser)
  add_test(NAME viewer_${t}
           COMMAND ${PROJECT_SOURCE_DIR}/.venv/bin/python -m unittest -v tests/viewer/test_viewer_${t}.py
           WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  set_tests_properties(viewer_${t} PROPERTIES TIMEOUT 600
    ENVIRONMENT "MPLBACKEND=Agg;HMPC_CLI=$<TARGET_FILE:hmpc_cli>")
endforeach()

# hmpc benchmark and make results-doc (tests/benchmark/benchmark_tests.cmake).
include(${CMAKE_CURRENT_SOURCE_DIR}/benchmark/benchmark_tests.cmake)
endif()

# test_true_limits is a matrix of 336 closed loops: two CTest entries (gtest
# shards) so that `ctest -j2` runs it on both cores. Labelled `matrix`:
# `make sanitize` leaves it out (its code paths are the closed loops that the
# other tests run under the sanitizers; a full matrix there would not fit
# CI's time).
if(TARGET test_true_limits)
  foreach(shard 0 1)
    add_test(NAME test_true_limits_${shard} COMMAND test_true_limits
             WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
    set_tests_properties(test_true_limits_${shard} PROPERTIES
      ENVIRONMENT "GTEST_TOTAL_SHARDS=2;GTEST_SHARD_INDEX=${shard}" LABELS matrix COST 1000)
  endforeach()
endif()

# The installed package (tests/install/install_test.cmake): installed into a
# fresh prefix whose path has a space and a quote, checked for compiled-in
# absolute paths, used by an outside CMake project (tests/consumer) and run
# as the installed CLI, both from a folder without robots/. Labelled
# `install`; the steps share one prefix (the fixture hmpc_installed).
set(HMPC_INSTALL_WORK_DIR "${PROJECT_BINARY_DIR}/install test/it's here")
string(REPLACE ";" "|" HMPC_RPATH_DIRS "${HMPC_DEPENDENCY_RPATH}")
string(REPLACE ";" "|" HMPC_DEP_PREFIXES "${CMAKE_PREFIX_PATH}")
foreach(step install paths consumer cli)
  add_test(NAME install_${step}
           COMMAND ${CMAKE_COMMAND} -DSTEP=${step} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
                   -DBUILD_DIR=${PROJECT_BINARY_DIR} -DWORK_DIR=${HMPC_INSTALL_WORK_DIR}
                   -DDEP_PREFIXES=${HMPC_DEP_PREFIXES} -DRPATH_DIRS=${HMPC_RPATH_DIRS}
                   -DGENERATOR=${CMAKE_GENERATOR} -DCXX_COMPILER=${CMAKE_CXX_COMPILER}
                   -DBUILD_TYPE=${CMAKE_BUILD_TYPE}
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/install/install_test.cmake)
  set_tests_properties(install_${step} PROPERTIES LABELS install TIMEOUT 900)
  if(step STREQUAL "install")
    set_tests_properties(install_${step} PROPERTIES FIXTURES_SETUP hmpc_installed)
  else()
    set_tests_properties(install_${step} PROPERTIES FIXTURES_REQUIRED hmpc_installed)
  endif()
endforeach()

# hmpc design's Python tests (tests/design/design_tests.cmake); not under the
# sanitizers, which instrument no Python.
if(NOT HMPC_SANITIZE)
  include(${CMAKE_CURRENT_SOURCE_DIR}/design/design_tests.cmake)
endif()
