# critterbot_nexting on a log with one malformed line: it must stop with the file and line number, and
# with --skip-malformed it must skip that line, count it and finish.
#   cmake -DEXE=... -DLOG=<good log> -DOUT=... -P malformed_log.cmake
file(STRINGS "${LOG}" lines LIMIT_COUNT 400)
list(SUBLIST lines 0 200 head)
list(SUBLIST lines 200 200 tail)
file(REMOVE_RECURSE "${OUT}/malformed")  # a fresh run refuses a folder holding an earlier run
set(bad "${OUT}/malformed.crtrlog")
string(REPLACE ";" "\n" head_text "${head}")
string(REPLACE ";" "\n" tail_text "${tail}")
file(WRITE "${bad}" "${head_text}\n1286293953300 1 2 3\n${tail_text}\n")

execute_process(COMMAND "${EXE}" --log "${bad}" --out "${OUT}" --name malformed --no-progress
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(rc EQUAL 0 OR NOT err MATCHES "malformed.crtrlog:201: expected 64 values, got 4")
  message(FATAL_ERROR "expected a failure naming line 201, got exit ${rc}: ${err}")
endif()
execute_process(COMMAND "${EXE}" --log "${bad}" --skip-malformed --out "${OUT}" --name malformed --no-progress
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 0 OR NOT out MATCHES "1 malformed lines skipped")
  message(FATAL_ERROR "--skip-malformed should skip and count the line; exit ${rc}: ${out} ${err}")
endif()
message(STATUS "malformed line reported, then skipped and counted")
