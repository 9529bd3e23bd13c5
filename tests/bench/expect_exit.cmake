# cmake -P script: runs EXE with ARGS (a ;-list) and fails unless it exits with EXPECT_RC and its
# output (stdout and stderr) matches EXPECT_REGEX.
execute_process(COMMAND ${EXE} ${ARGS} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc STREQUAL "${EXPECT_RC}")
  message(FATAL_ERROR "${EXE} ${ARGS}: exit status ${rc}, expected ${EXPECT_RC}\n${out}${err}")
endif()
if(NOT "${out}${err}" MATCHES "${EXPECT_REGEX}")
  message(FATAL_ERROR "${EXE} ${ARGS}: output does not match '${EXPECT_REGEX}':\n${out}${err}")
endif()
message(STATUS "exit ${rc}: ${err}")
