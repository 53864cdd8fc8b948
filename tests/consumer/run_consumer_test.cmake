# cmake -P script: install nexting from a build tree into a private prefix, then configure, build and run
# the consumer project in tests/consumer against it. Any failure -> FATAL_ERROR (non-zero exit).
#
# Inputs (-D):
#   NEXTING_BUILD_DIR     nexting build tree to install from (required)
#   CONSUMER_SOURCE_DIR   tests/consumer (required)
#   CONSUMER_WORK_DIR     scratch dir; prefix/ and build/ are created below it (required)
#   CONSUMER_CONFIG       build configuration (optional, e.g. Release)
#   CONSUMER_GENERATOR    CMake generator for the consumer (optional)
#   CONSUMER_CXX_COMPILER C++ compiler for the consumer (optional)
#   CONSUMER_MAKE_PROGRAM make program for the consumer (optional)
cmake_minimum_required(VERSION 3.16)

foreach(_var NEXTING_BUILD_DIR CONSUMER_SOURCE_DIR CONSUMER_WORK_DIR)
  if(NOT DEFINED ${_var} OR "${${_var}}" STREQUAL "")
    message(FATAL_ERROR "run_consumer_test.cmake: -D${_var}=... is required")
  endif()
endforeach()

set(_prefix "${CONSUMER_WORK_DIR}/prefix")
set(_build "${CONSUMER_WORK_DIR}/build")
# Start from scratch so a stale install cannot hide a broken one.
file(REMOVE_RECURSE "${_prefix}" "${_build}")
file(MAKE_DIRECTORY "${_prefix}" "${_build}")

set(_config_args "")
if(CONSUMER_CONFIG)
  set(_config_args --config "${CONSUMER_CONFIG}")
endif()

function(_run step)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE _rc OUTPUT_VARIABLE _out ERROR_VARIABLE _out)
  message(STATUS "[${step}] ${_out}")
  if(NOT _rc STREQUAL "0")
    message(FATAL_ERROR "install_and_consume: step '${step}' failed (result: ${_rc})")
  endif()
endfunction()

# 1. install
_run(install "${CMAKE_COMMAND}" --install "${NEXTING_BUILD_DIR}" --prefix "${_prefix}" ${_config_args})

# 2. configure the consumer against the private prefix only
set(_configure_args -S "${CONSUMER_SOURCE_DIR}" -B "${_build}" "-DCMAKE_PREFIX_PATH=${_prefix}"
    -DCMAKE_FIND_PACKAGE_NO_PACKAGE_REGISTRY=ON)
if(CONSUMER_GENERATOR)
  list(APPEND _configure_args -G "${CONSUMER_GENERATOR}")
endif()
if(CONSUMER_CXX_COMPILER)
  list(APPEND _configure_args "-DCMAKE_CXX_COMPILER=${CONSUMER_CXX_COMPILER}")
endif()
if(CONSUMER_MAKE_PROGRAM)
  list(APPEND _configure_args "-DCMAKE_MAKE_PROGRAM=${CONSUMER_MAKE_PROGRAM}")
endif()
if(CONSUMER_CONFIG)
  list(APPEND _configure_args "-DCMAKE_BUILD_TYPE=${CONSUMER_CONFIG}")
endif()
_run(configure "${CMAKE_COMMAND}" ${_configure_args})

# 3. build
_run(build "${CMAKE_COMMAND}" --build "${_build}" ${_config_args})

# 4. run (single-config: build/consumer; multi-config: build/<Config>/consumer)
set(_exe "")
foreach(_candidate
    "${_build}/consumer${CMAKE_EXECUTABLE_SUFFIX}"
    "${_build}/consumer"
    "${_build}/consumer.exe"
    "${_build}/${CONSUMER_CONFIG}/consumer"
    "${_build}/${CONSUMER_CONFIG}/consumer.exe")
  if(EXISTS "${_candidate}" AND NOT IS_DIRECTORY "${_candidate}")
    set(_exe "${_candidate}")
    break()
  endif()
endforeach()
if(NOT _exe)
  message(FATAL_ERROR "install_and_consume: consumer executable not found under ${_build}")
endif()
_run(run "${_exe}")
get_filename_component(_exe_dir "${_exe}" DIRECTORY)
_run(run_critterbot "${_exe_dir}/consumer_critterbot${CMAKE_EXECUTABLE_SUFFIX}")
message(STATUS "install_and_consume: OK")
