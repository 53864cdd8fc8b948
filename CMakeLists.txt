cmake_minimum_required(VERSION 3.16)

# --- Version: single source of truth is include/nexting/config.hpp -----------------------------------------
set(_nexting_config_header "${CMAKE_CURRENT_SOURCE_DIR}/include/nexting/config.hpp")
if(NOT EXISTS "${_nexting_config_header}")
  message(FATAL_ERROR "nexting: ${_nexting_config_header} not found (needed to read the version)")
endif()
foreach(_part MAJOR MINOR PATCH)
  file(STRINGS "${_nexting_config_header}" _line
       REGEX "^[ \t]*#[ \t]*define[ \t]+NEXTING_VERSION_${_part}[ \t]+[0-9]+")
  if(NOT _line)
    message(FATAL_ERROR "nexting: NEXTING_VERSION_${_part} not found in ${_nexting_config_header}")
  endif()
  list(GET _line 0 _line)
  string(REGEX REPLACE "^[ \t]*#[ \t]*define[ \t]+NEXTING_VERSION_${_part}[ \t]+([0-9]+).*$" "\\1"
         _nexting_version_${_part} "${_line}")
endforeach()
# Re-run configure when the version header changes.
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS "${_nexting_config_header}")

project(nexting
  VERSION ${_nexting_version_MAJOR}.${_nexting_version_MINOR}.${_nexting_version_PATCH}
  DESCRIPTION "Header-only C++17 library for nexting predictions (GVFs, TD(lambda))"
  LANGUAGES CXX)

# --- Top-level detection (PROJECT_IS_TOP_LEVEL only exists from CMake 3.21) --------------------------------
if(CMAKE_VERSION VERSION_GREATER_EQUAL 3.21)
  set(NEXTING_IS_TOP_LEVEL ${PROJECT_IS_TOP_LEVEL})
elseif(CMAKE_SOURCE_DIR STREQUAL PROJECT_SOURCE_DIR)
  set(NEXTING_IS_TOP_LEVEL ON)
else()
  set(NEXTING_IS_TOP_LEVEL OFF)
endif()

# --- Default build type (single-config generators only) ----------------------------------------------------
get_property(_nexting_multi_config GLOBAL PROPERTY GENERATOR_IS_MULTI_CONFIG)
if(NEXTING_IS_TOP_LEVEL AND NOT _nexting_multi_config AND NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type (Debug, Release, RelWithDebInfo, MinSizeRel)" FORCE)
  set_property(CACHE CMAKE_BUILD_TYPE PROPERTY STRINGS Debug Release RelWithDebInfo MinSizeRel)
endif()

# --- Options ----------------------------------------------------------------------------------------------
option(NEXTING_BUILD_TESTS "Build the nexting unit tests" ${NEXTING_IS_TOP_LEVEL})
option(NEXTING_BUILD_BENCHMARKS "Build the nexting benchmarks (needs google benchmark)" ${NEXTING_IS_TOP_LEVEL})
option(NEXTING_BUILD_EXAMPLES "Build the nexting examples" ${NEXTING_IS_TOP_LEVEL})
option(NEXTING_BUILD_APPS "Build the applications of apps/ (the critterbot_nexting main job)" ${NEXTING_IS_TOP_LEVEL})
# Python bindings are OFF by default even at top level: pip install . builds them with scikit-build-core
# (which sets -DNEXTING_BUILD_PYTHON=ON itself). Switch on manually only for development.
option(NEXTING_BUILD_PYTHON "Build the nexting Python bindings (normally done via pip/scikit-build)" OFF)
option(NEXTING_NATIVE "Compile the project's own targets with -march=native" OFF)
option(NEXTING_WERROR "Treat warnings as errors in the project's own targets" OFF)
option(NEXTING_INSTALL "Generate the install target" ON)

# --- Dependencies -----------------------------------------------------------------------------------------
find_package(Eigen3 3.4 REQUIRED NO_MODULE)

# --- The library (header-only) ----------------------------------------------------------------------------
add_library(nexting INTERFACE)
add_library(nexting::nexting ALIAS nexting)
target_include_directories(nexting INTERFACE
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:include>)
target_compile_features(nexting INTERFACE cxx_std_17)
target_link_libraries(nexting INTERFACE Eigen3::Eigen)

# --- The Critterbot layer: the robot's sensors, tile layout and questions, its .crtrlog logs and the pen
# simulator, on top of the library and apart from it (find_package(nexting COMPONENTS critterbot)).
add_library(nexting_critterbot INTERFACE)
add_library(nexting::critterbot ALIAS nexting_critterbot)
set_target_properties(nexting_critterbot PROPERTIES EXPORT_NAME critterbot)
target_include_directories(nexting_critterbot INTERFACE
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/critterbot/include>
  $<INSTALL_INTERFACE:include>)
target_link_libraries(nexting_critterbot INTERFACE nexting::nexting)

# Flags for the project's OWN executables/objects (tests, examples, benchmarks, header check).
# Never applied to the INTERFACE target, so consumers never inherit them.
# Threads in the learner bank come from OpenMP. The library target does not force it on its users (they
# opt in with -fopenmp or OpenMP::OpenMP_CXX); the project's own tests, examples and benchmarks use it.
option(NEXTING_OPENMP "Build the project's own targets with OpenMP, for threaded learner banks" ON)
if(NEXTING_OPENMP)
  find_package(OpenMP COMPONENTS CXX)
endif()

# MPI, for the Horde sharded over processes (include/nexting/distributed/, its tests under mpirun, and
# critterbot_nexting --gvfs). Only those use it; without MPI they are left out, saying so.
option(NEXTING_MPI "Build the MPI parts (the sharded Horde, its tests, the main job's --gvfs), where MPI is found" ON)
if(NEXTING_MPI)
  find_package(MPI COMPONENTS CXX)
  if(NOT MPI_CXX_FOUND)
    message(STATUS "nexting: MPI not found; the sharded Horde's tests and --gvfs are left out (apt install libopenmpi-dev openmpi-bin)")
  endif()
endif()

# Sanitizers for the project's own targets, e.g. -DNEXTING_SANITIZE=address,undefined or =thread
# (make sanitize). Empty: none.
set(NEXTING_SANITIZE "" CACHE STRING "Sanitizers for the project's own targets (address,undefined | thread)")

function(nexting_setup_target target)
  if(NEXTING_SANITIZE)
    target_compile_options(${target} PRIVATE -fsanitize=${NEXTING_SANITIZE} -fno-omit-frame-pointer
                                             -fno-sanitize-recover=all)
    target_link_options(${target} PRIVATE -fsanitize=${NEXTING_SANITIZE})
  endif()
  if(NEXTING_OPENMP AND OpenMP_CXX_FOUND)
    target_link_libraries(${target} PRIVATE OpenMP::OpenMP_CXX)
  endif()
  set_target_properties(${target} PROPERTIES CXX_STANDARD 17 CXX_STANDARD_REQUIRED ON CXX_EXTENSIONS OFF)
  target_compile_features(${target} PRIVATE cxx_std_17)
  if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
    target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic)
    if(NEXTING_WERROR)
      target_compile_options(${target} PRIVATE -Werror)
    endif()
    if(NEXTING_NATIVE)
      target_compile_options(${target} PRIVATE -march=native)
    endif()
  elseif(MSVC)
    target_compile_options(${target} PRIVATE /W4 /permissive-)
    if(NEXTING_WERROR)
      target_compile_options(${target} PRIVATE /WX)
    endif()
  endif()
endfunction()

# --- Subdirectories ---------------------------------------------------------------------------------------
if(NEXTING_BUILD_EXAMPLES AND EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/examples/CMakeLists.txt")
  enable_testing()  # examples are registered as ctest tests (label "example"); before tests, which run the main job
  add_subdirectory(examples)
endif()
if(NEXTING_BUILD_APPS AND EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/apps/CMakeLists.txt")
  enable_testing()  # before tests, which run the main job end to end
  add_subdirectory(apps)
endif()
if(NEXTING_BUILD_TESTS AND EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/tests/CMakeLists.txt")
  enable_testing()
  add_subdirectory(tests)
endif()
if(NEXTING_BUILD_BENCHMARKS AND EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/bench/CMakeLists.txt")
  add_subdirectory(bench)
endif()
option(NEXTING_FUZZ "Build the libFuzzer targets of tests/fuzz (needs clang)" OFF)
if(NEXTING_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
if(NEXTING_BUILD_PYTHON AND EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/python/CMakeLists.txt")
  add_subdirectory(python)
endif()

# --- Install / package config -----------------------------------------------------------------------------
if(NEXTING_INSTALL)
  include(GNUInstallDirs)
  include(CMakePackageConfigHelpers)

  # Header-only + ARCH_INDEPENDENT version file => architecture-independent location.
  set(NEXTING_INSTALL_CMAKEDIR "${CMAKE_INSTALL_DATADIR}/cmake/nexting"
      CACHE STRING "Install directory for nexting's CMake package files")

  install(DIRECTORY include/ critterbot/include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
  install(TARGETS nexting nexting_critterbot EXPORT nextingTargets INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
  install(EXPORT nextingTargets
    NAMESPACE nexting::
    DESTINATION ${NEXTING_INSTALL_CMAKEDIR})

  configure_package_config_file(
    "${CMAKE_CURRENT_SOURCE_DIR}/cmake/nextingConfig.cmake.in"
    "${CMAKE_CURRENT_BINARY_DIR}/nextingConfig.cmake"
    INSTALL_DESTINATION ${NEXTING_INSTALL_CMAKEDIR})
  write_basic_package_version_file(
    "${CMAKE_CURRENT_BINARY_DIR}/nextingConfigVersion.cmake"
    VERSION ${PROJECT_VERSION}
    COMPATIBILITY SameMajorVersion
    ARCH_INDEPENDENT)
  install(FILES
    "${CMAKE_CURRENT_BINARY_DIR}/nextingConfig.cmake"
    "${CMAKE_CURRENT_BINARY_DIR}/nextingConfigVersion.cmake"
    DESTINATION ${NEXTING_INSTALL_CMAKEDIR})
endif()

if(NEXTING_IS_TOP_LEVEL)
  message(STATUS "nexting ${PROJECT_VERSION}: tests=${NEXTING_BUILD_TESTS} examples=${NEXTING_BUILD_EXAMPLES} apps=${NEXTING_BUILD_APPS} "
                 "benchmarks=${NEXTING_BUILD_BENCHMARKS} python=${NEXTING_BUILD_PYTHON} native=${NEXTING_NATIVE}")
endif()
