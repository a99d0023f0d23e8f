# Runs hallucinate-sim on a bad recipe: it must exit non-zero with one "file:line:" error line
# and create no output files.
file(REMOVE_RECURSE ${OUT})
execute_process(COMMAND ${SIM} generate --recipe ${RECIPE} --out ${OUT}
                RESULT_VARIABLE rc ERROR_VARIABLE err OUTPUT_VARIABLE out)
if(rc EQUAL 0)
  message(FATAL_ERROR "expected failure, got exit code 0")
endif()
if(NOT err MATCHES "unknown_key.recipe:4: unknown key 'beamz' in \\[sensor\\]\n$")
  message(FATAL_ERROR "unexpected error text: ${err}")
endif()
if(EXISTS ${OUT})
  file(GLOB left ${OUT}/*)
  if(left)
    message(FATAL_ERROR "partial output left behind: ${left}")
  endif()
endif()
