# The installed package, step by step (cmake -P; registered by
# tests/CMakeLists.txt as the `install` tests, which share WORK_DIR):
#   STEP=install   cmake --install the build into a fresh WORK_DIR/prefix, check the tree
#   STEP=paths     no path of the source tree, the build tree or the dependency
#                  prefixes in the installed library and CLI, RPATH aside; the
#                  RPATH holds only $ORIGIN-relative entries and the
#                  dependencies' own folders (RPATH_DIRS)
#   STEP=consumer  tests/consumer configured and built against the prefix with
#                  CMAKE_PREFIX_PATH=<prefix>;<dependency prefixes> only, run from
#                  a folder without robots/: it must load them from <prefix>/share/hmpc
#   STEP=cli       <prefix>/bin/hmpc run --robot robots/D.yaml ... from that folder
# Inputs (-D): STEP, SOURCE_DIR, BUILD_DIR, WORK_DIR, DEP_PREFIXES and
# RPATH_DIRS ('|'-separated), GENERATOR, CXX_COMPILER, BUILD_TYPE.
cmake_minimum_required(VERSION 3.22)

string(REPLACE "|" ";" DEP_PREFIXES "${DEP_PREFIXES}")
string(REPLACE "|" ";" RPATH_DIRS "${RPATH_DIRS}")
set(prefix "${WORK_DIR}/prefix")
set(run_dir "${WORK_DIR}/run here")
# The lookups under test, not the environment's.
unset(ENV{HMPC_DATA_DIR})
unset(ENV{HMPC_PACKAGE_PATH})

function(run_checked what)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err
                  WORKING_DIRECTORY "${run_dir}")
  message("== ${what}\n${out}${err}")
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "${what}: exit status ${rc}")
  endif()
  set(output "${out}${err}" PARENT_SCOPE)
endfunction()

# The installed ELF files: the CLI and the real file behind libhmpc.so.
function(installed_binaries out_var)
  file(GLOB libs "${prefix}/lib*/libhmpc.so*" "${prefix}/lib*/*/libhmpc.so*")
  set(files "${prefix}/bin/hmpc")
  foreach(l IN LISTS libs)
    if(NOT IS_SYMLINK "${l}")
      list(APPEND files "${l}")
    endif()
  endforeach()
  set(${out_var} "${files}" PARENT_SCOPE)
endfunction()

if(STEP STREQUAL "install")
  file(REMOVE_RECURSE "${WORK_DIR}")
  file(MAKE_DIRECTORY "${run_dir}")
  run_checked("install" "${CMAKE_COMMAND}" --install "${BUILD_DIR}" --prefix "${prefix}")
  set(missing "")
  foreach(f bin/hmpc include/hmpc/io/data.hpp include/hmpc/control/controller.hpp
            share/hmpc/robots/D.yaml share/hmpc/tasks/spiral.yaml share/hmpc/python/report.py)
    if(NOT EXISTS "${prefix}/${f}")
      list(APPEND missing "${f}")
    endif()
  endforeach()
  file(GLOB_RECURSE config "${prefix}/*/hmpcConfig.cmake")
  file(GLOB_RECURSE version "${prefix}/*/hmpcConfigVersion.cmake")
  file(GLOB_RECURSE lib "${prefix}/*/libhmpc.so")
  foreach(v config version lib)
    if(NOT ${v})
      list(APPEND missing "${v}")
    endif()
  endforeach()
  if(EXISTS "${prefix}/share/hmpc/python/tests")
    list(APPEND missing "(python/tests must not be installed)")
  endif()
  if(missing)
    message(FATAL_ERROR "install: missing in ${prefix}: ${missing}")
  endif()

elseif(STEP STREQUAL "paths")
  set(forbidden "${SOURCE_DIR}" "${BUILD_DIR}")
  foreach(p IN LISTS DEP_PREFIXES)
    file(REAL_PATH "${p}" real)
    list(APPEND forbidden "${p}" "${real}")
  endforeach()
  list(REMOVE_DUPLICATES forbidden)
  set(regex "")
  foreach(p IN LISTS forbidden)
    string(REGEX REPLACE "([][+.*()^$?|\\\\{}])" "\\\\\\1" p "${p}")
    list(APPEND regex "${p}")
  endforeach()
  list(JOIN regex "|" regex)
  installed_binaries(binaries)
  set(failures "")
  foreach(f IN LISTS binaries)
    file(READ_ELF "${f}" RUNPATH runpath RPATH rpath CAPTURE_ERROR elf_error)
    if(elf_error)
      message(FATAL_ERROR "paths: ${f}: ${elf_error}")
    endif()
    # READ_ELF gives the entries as a list; the file holds them ':'-joined.
    set(entries ${runpath} ${rpath})
    list(REMOVE_ITEM entries "")
    list(JOIN runpath ":" runpath)
    list(JOIN rpath ":" rpath)
    foreach(e IN LISTS entries)
      if(e MATCHES "^\\$ORIGIN")
        continue()
      endif()
      if(NOT e IN_LIST RPATH_DIRS)
        list(APPEND failures "${f}: RPATH entry ${e} is neither $ORIGIN-relative nor a dependency's folder")
      endif()
    endforeach()
    message("${f}: RUNPATH ${runpath} RPATH ${rpath}")
    # The library must find its dependencies wherever the prefix is.
    if(f MATCHES "libhmpc")
      foreach(d IN LISTS RPATH_DIRS)
        if(NOT d IN_LIST entries)
          list(APPEND failures "${f}: no RPATH entry for the dependencies' folder ${d}")
        endif()
      endforeach()
    endif()
    file(STRINGS "${f}" strings LENGTH_MINIMUM 4 REGEX "${regex}")
    list(REMOVE_ITEM strings "${runpath}" "${rpath}")
    foreach(s IN LISTS strings)
      list(APPEND failures "${f}: contains '${s}'")
    endforeach()
  endforeach()
  if(failures)
    list(JOIN failures "\n  " failures)
    message(FATAL_ERROR "paths: absolute paths compiled in:\n  ${failures}")
  endif()
  message("paths: none of ${forbidden} in ${binaries} (RPATH aside)")

elseif(STEP STREQUAL "consumer")
  set(build "${WORK_DIR}/consumer build")
  set(search "${prefix}" ${DEP_PREFIXES})
  # Not through run_checked: its ARGN would split the list at its ';'.
  execute_process(COMMAND "${CMAKE_COMMAND}" -S "${SOURCE_DIR}/tests/consumer" -B "${build}"
                          -G "${GENERATOR}" "-DCMAKE_CXX_COMPILER=${CXX_COMPILER}"
                          "-DCMAKE_BUILD_TYPE=${BUILD_TYPE}" "-DCMAKE_PREFIX_PATH=${search}"
                          -DCMAKE_FIND_USE_PACKAGE_REGISTRY=OFF
                  RESULT_VARIABLE rc OUTPUT_VARIABLE output ERROR_VARIABLE err)
  message("== configure the consumer\n${output}${err}")
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "configure the consumer: exit status ${rc}")
  endif()
  string(FIND "${output}" "from ${prefix}/" at)
  if(at EQUAL -1)
    message(FATAL_ERROR "consumer: hmpc was not found in ${prefix}")
  endif()
  run_checked("build the consumer" "${CMAKE_COMMAND}" --build "${build}")
  run_checked("run the consumer" "${build}/hmpc_consumer")
  foreach(expected "data_dir: ${prefix}/share/hmpc\n" "robot: ${prefix}/share/hmpc/robots/D.yaml\n"
                   "task: ${prefix}/share/hmpc/tasks/spiral.yaml\n" "status: ok\n")
    string(FIND "${output}" "${expected}" at)
    if(at EQUAL -1)
      message(FATAL_ERROR "consumer: expected '${expected}' in its output")
    endif()
  endforeach()

elseif(STEP STREQUAL "cli")
  set(out "${WORK_DIR}/cli out")
  run_checked("the installed CLI" "${prefix}/bin/hmpc" run --robot robots/D.yaml
              --task tasks/spiral.yaml --out "${out}")
  file(GLOB written "${out}/*")
  if(NOT written)
    message(FATAL_ERROR "cli: nothing written to ${out}")
  endif()

else()
  message(FATAL_ERROR "install_test.cmake: unknown STEP '${STEP}'")
endif()
