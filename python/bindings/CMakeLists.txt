# The Python extension hmpc._hmpc (nanobind), staged with the pure-Python
# package python/hmpc into <build>/python/hmpc, so that
# PYTHONPATH=<build>/python imports the build tree's module (the pytest suite
# does). Installed (pip install . / make python, scikit-build-core) into the
# wheel's hmpc/ folder.
find_package(Python 3.8 REQUIRED COMPONENTS Interpreter Development.Module)
execute_process(COMMAND "${Python_EXECUTABLE}" -m nanobind --cmake_dir
                OUTPUT_VARIABLE HMPC_NANOBIND_DIR OUTPUT_STRIP_TRAILING_WHITESPACE
                RESULT_VARIABLE HMPC_NANOBIND_RC)
if(NOT HMPC_NANOBIND_RC EQUAL 0)
  message(FATAL_ERROR "hmpc: nanobind not found for ${Python_EXECUTABLE} (pip install nanobind; "
                      "make setup installs the pinned one into .venv)")
endif()
find_package(nanobind CONFIG REQUIRED PATHS "${HMPC_NANOBIND_DIR}" NO_DEFAULT_PATH)

set(HMPC_PY_STAGE ${CMAKE_BINARY_DIR}/python/hmpc)
nanobind_add_module(_hmpc NB_STATIC module.cpp bind_model.cpp bind_summary.cpp
                     bind_control.cpp)
target_link_libraries(_hmpc PRIVATE hmpc::hmpc)
# -Wall -Wextra only: nanobind's headers trip -Wshadow.
target_compile_options(_hmpc PRIVATE -Wall -Wextra)
set_target_properties(_hmpc PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${HMPC_PY_STAGE})

# The package's Python files, copied beside the module in the build tree.
file(GLOB HMPC_PY_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/python/hmpc/*.py
     ${PROJECT_SOURCE_DIR}/python/hmpc/py.typed)
set(HMPC_PY_STAGED "")
foreach(f ${HMPC_PY_SOURCES})
  get_filename_component(n ${f} NAME)
  add_custom_command(OUTPUT ${HMPC_PY_STAGE}/${n} COMMAND ${CMAKE_COMMAND} -E copy ${f} ${HMPC_PY_STAGE}/${n}
                     DEPENDS ${f} VERBATIM)
  list(APPEND HMPC_PY_STAGED ${HMPC_PY_STAGE}/${n})
endforeach()
add_custom_target(hmpc_python_files ALL DEPENDS ${HMPC_PY_STAGED})

# Type stubs from the compiled module (nanobind's stubgen imports it).
nanobind_add_stub(hmpc_stub MODULE hmpc._hmpc OUTPUT ${HMPC_PY_STAGE}/_hmpc.pyi
                  PYTHON_PATH ${CMAKE_BINARY_DIR}/python DEPENDS _hmpc hmpc_python_files)

if(SKBUILD)
  # The wheel: hmpc/_hmpc.so finds libhmpc beside it, and the cmeel
  # libraries and libmujoco of the same site-packages, relative to itself.
  set_target_properties(_hmpc PROPERTIES INSTALL_RPATH "$ORIGIN;$ORIGIN/../cmeel.prefix/lib;$ORIGIN/../mujoco")
  install(TARGETS _hmpc LIBRARY DESTINATION hmpc)
  install(FILES ${HMPC_PY_STAGE}/_hmpc.pyi DESTINATION hmpc)
endif()

# The pytest suite (tests/python) against the staged build-tree package;
# pytest's "no tests collected" (exit status 5) fails like any other
# non-zero status. Not in the wheel's build.
if(HMPC_BUILD_TESTS AND NOT SKBUILD)
  add_library(hmpc_alloc_counter SHARED ${PROJECT_SOURCE_DIR}/tests/python/alloc_counter.cpp)
  target_compile_options(hmpc_alloc_counter PRIVATE ${HMPC_WARNINGS})
  target_include_directories(hmpc_alloc_counter PRIVATE ${PROJECT_SOURCE_DIR}/tests)
  add_test(NAME python_bindings
           COMMAND "${Python_EXECUTABLE}" -m pytest -q -p no:cacheprovider tests/python
           WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  set_tests_properties(python_bindings PROPERTIES ENVIRONMENT
    "PYTHONPATH=${CMAKE_BINARY_DIR}/python;HMPC_CLI=$<TARGET_FILE:hmpc_cli>;HMPC_ALLOC_COUNTER=$<TARGET_FILE:hmpc_alloc_counter>;MPLBACKEND=Agg")
  add_custom_target(hmpc_python_test_deps ALL DEPENDS hmpc_alloc_counter hmpc_stub)
endif()

# The Python examples, run short (CI runs them through make test).
if(HMPC_BUILD_TESTS AND NOT SKBUILD)
  add_test(NAME example_own_loop_py
           COMMAND "${Python_EXECUTABLE}" examples/own_loop.py robots/D.yaml tasks/spiral.yaml 3
           WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  add_test(NAME example_mujoco_loop_py
           COMMAND "${Python_EXECUTABLE}" examples/mujoco_loop.py robots/D.yaml tasks/spiral.yaml 3
           WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  set_tests_properties(example_own_loop_py example_mujoco_loop_py PROPERTIES
    ENVIRONMENT "PYTHONPATH=${CMAKE_BINARY_DIR}/python")
endif()
