# One executable per examples/*.cpp, named after the file stem (examples/quickstart.cpp -> quickstart).
# Each is also a ctest test "example_<stem>" (label "example"), run WITHOUT arguments, so the default run of
# every example must be quick.
file(GLOB NEXTING_EXAMPLE_SOURCES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*.cpp")
list(SORT NEXTING_EXAMPLE_SOURCES)

foreach(_src IN LISTS NEXTING_EXAMPLE_SOURCES)
  get_filename_component(_stem "${_src}" NAME_WE)
  add_executable(${_stem} "${_src}")
  target_link_libraries(${_stem} PRIVATE nexting::nexting)
  nexting_setup_target(${_stem})
  add_test(NAME example_${_stem} COMMAND ${_stem})
  set_tests_properties(example_${_stem} PROPERTIES
    LABELS example
    WORKING_DIRECTORY "${CMAKE_CURRENT_BINARY_DIR}"
    TIMEOUT 120)
endforeach()

# Larger programs live in their own folder with a CMakeLists.txt of their own.
file(GLOB NEXTING_EXAMPLE_DIRS LIST_DIRECTORIES true "${CMAKE_CURRENT_SOURCE_DIR}/*")
foreach(_dir IN LISTS NEXTING_EXAMPLE_DIRS)
  if(IS_DIRECTORY "${_dir}" AND EXISTS "${_dir}/CMakeLists.txt")
    add_subdirectory("${_dir}")
  endif()
endforeach()
