# The layering check must fail on fixture/, naming each violation planted there and nothing else:
#   cmake -P run_fixture.cmake
# so that the check of the real tree (check_includes.cmake on the repository) cannot pass vacuously.
cmake_minimum_required(VERSION 3.16)
set(here "${CMAKE_CURRENT_LIST_DIR}")
execute_process(COMMAND "${CMAKE_COMMAND}" -DROOT=${here}/fixture -P "${here}/check_includes.cmake"
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
set(report "${out}${err}")
if(rc EQUAL 0)
  message(FATAL_ERROR "the layering check passed a tree with upward includes:\n${report}")
endif()
set(expected
  "include/nexting/gvf/question.hpp (gvf) includes <nexting/pipeline/pipeline.hpp> (pipeline), a layer above"
  "include/nexting/pipeline/pipeline.hpp (pipeline) includes <nexting/run/run.hpp> (run), a layer above"
  "include/nexting/run/run.hpp (run) includes <nexting/critterbot/robot.hpp> (robot), a layer above"
  "include/nexting/stray/stray.hpp is in no layer"
  "apps/app/main.cpp includes <nexting/unknown/thing.hpp>, which is in no layer"
  "apps/app/main.cpp (apps) uses nexting::detail, the library's private part: nexting::detail::helper")
foreach(finding IN LISTS expected)
  string(FIND "${report}" "${finding}" at)
  if(at EQUAL -1)
    message(FATAL_ERROR "the layering check did not report\n  ${finding}\nin:\n${report}")
  endif()
endforeach()
# Only those: the allowed includes (own layer, a layer below) are not reported.
list(LENGTH expected count)
string(FIND "${report}" "check_includes: ${count} layering violations:" at)
if(at EQUAL -1)
  message(FATAL_ERROR "the layering check should report exactly ${count} violations:\n${report}")
endif()
message(STATUS "the layering check caught the ${count} violations of fixture/")
