# One google-benchmark executable per bench/bench_*.cpp (named after the file stem). Not ctest tests:
# run them with `make bench`. Does nothing while there are no bench sources.
file(GLOB NEXTING_BENCH_SOURCES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/bench_*.cpp")
list(SORT NEXTING_BENCH_SOURCES)
if(NOT NEXTING_BENCH_SOURCES)
  return()
endif()

find_package(benchmark REQUIRED)

foreach(_src IN LISTS NEXTING_BENCH_SOURCES)
  get_filename_component(_stem "${_src}" NAME_WE)
  add_executable(${_stem} "${_src}")
  target_link_libraries(${_stem} PRIVATE nexting::critterbot benchmark::benchmark)
  nexting_setup_target(${_stem})
endforeach()

# The soak run (make soak): not a benchmark, a long check of memory, finiteness and step-time stability.
# It and drift parse their command lines with CLI11, as the main job does.
find_package(CLI11 2.1 CONFIG REQUIRED)
add_executable(soak soak.cpp)
target_link_libraries(soak PRIVATE nexting::critterbot CLI11::CLI11)
nexting_setup_target(soak)
# The change-following step's rounding over a long run (make drift).
add_executable(drift drift.cpp)
target_link_libraries(drift PRIVATE nexting::critterbot CLI11::CLI11)
nexting_setup_target(drift)
# The sharded Horde's cost per step under mpirun (docs/scale-out.md), where MPI is found.
if(MPI_CXX_FOUND)
  add_executable(sharded_cost sharded_cost.cpp)
  target_link_libraries(sharded_cost PRIVATE nexting::critterbot CLI11::CLI11 MPI::MPI_CXX)
  nexting_setup_target(sharded_cost)
endif()
