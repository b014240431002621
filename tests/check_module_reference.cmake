# docs/modules.md must be what `mca modules --markdown` prints today.
#   cmake -DMCA=path/to/mca -DDOC=docs/modules.md -P check_module_reference.cmake
execute_process(COMMAND ${MCA} modules --markdown OUTPUT_VARIABLE now ERROR_VARIABLE err RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "mca modules --markdown failed (exit ${rc}): ${err}")
endif()
if(NOT EXISTS ${DOC})
  message(FATAL_ERROR "${DOC} does not exist; generate it: build/tools/mca modules --markdown > docs/modules.md")
endif()
file(READ ${DOC} doc)
if(NOT now STREQUAL doc)
  file(WRITE modules.md.current "${now}")
  execute_process(COMMAND diff -u ${DOC} modules.md.current OUTPUT_VARIABLE d)
  message(FATAL_ERROR "docs/modules.md is not current; regenerate it with\n"
                      "  build/tools/mca modules --markdown > docs/modules.md\nDifferences:\n${d}")
endif()
message(STATUS "docs/modules.md is current")
