# A page's module example (README.md, docs/writing-modules.md) must be examples/filter_module/moving_average.h, verbatim.
#   cmake -DREADME=README.md -DEXAMPLE=examples/filter_module/moving_average.h -P check_readme_example.cmake
file(READ ${README} readme)
file(READ ${EXAMPLE} example)
string(FIND "${readme}" "```cpp\n${example}```" at)
if(at EQUAL -1)
  message(FATAL_ERROR "${README}: its module example is not ${EXAMPLE} verbatim; copy the file into the code block")
endif()
message(STATUS "${README} shows ${EXAMPLE} verbatim")
