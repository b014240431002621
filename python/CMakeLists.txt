# The `mcakit` Python package: pybind11 extension mcakit._mcakit plus the pure-Python files,
# laid out in ${build}/python/mcakit so that PYTHONPATH=<build>/python finds it; installed into
# the interpreter's site-packages under the install prefix.
set(MCAKIT_PY_DIR ${PROJECT_BINARY_DIR}/python/mcakit)
pybind11_add_module(mcakit_python MODULE
  src/bindings.cpp src/part_handle.cpp src/access.cpp src/trace.cpp src/py_module.cpp)
set_target_properties(mcakit_python PROPERTIES
  OUTPUT_NAME _mcakit
  LIBRARY_OUTPUT_DIRECTORY ${MCAKIT_PY_DIR}
  INSTALL_RPATH "$ORIGIN/${MCAKIT_PY_TO_LIBDIR}")
target_link_libraries(mcakit_python PRIVATE mcakit::framework mcakit::record opencv_core)
# The module libraries register their types when loaded (see mca_link_modules): a part loaded
# from Python finds the same module types as `mca run`.
target_link_options(mcakit_python PRIVATE "LINKER:--no-as-needed")
target_link_libraries(mcakit_python PRIVATE mcakit_control mcakit_vision mcakit_tactile mcakit_grasp mcakit_sim
  mcakit_replay mcakit_gripper)

set(MCAKIT_PY_SOURCES mcakit/__init__.py mcakit/__init__.pyi mcakit/py.typed)
foreach(f ${MCAKIT_PY_SOURCES})
  configure_file(${f} ${PROJECT_BINARY_DIR}/python/${f} COPYONLY)
endforeach()

install(TARGETS mcakit_python LIBRARY DESTINATION ${MCAKIT_PY_INSTALL_DIR}/mcakit)
install(FILES ${MCAKIT_PY_SOURCES} DESTINATION ${MCAKIT_PY_INSTALL_DIR}/mcakit)

# The pytest suite and the Python examples, against the package in the build tree.
if(MCA_BUILD_TESTS)
  set(_mcakit_py_env "PYTHONPATH=${PROJECT_BINARY_DIR}/python" "MCAKIT_SOURCE_DIR=${PROJECT_SOURCE_DIR}"
    "MCAKIT_BUILD_DIR=${PROJECT_BINARY_DIR}" "MPLBACKEND=Agg")
  add_test(NAME python_tests COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider ${PROJECT_SOURCE_DIR}/tests/python)
  add_test(NAME python_examples COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider ${PROJECT_SOURCE_DIR}/examples/python)
  set_tests_properties(python_tests python_examples PROPERTIES ENVIRONMENT "${_mcakit_py_env}" TIMEOUT 900
    WORKING_DIRECTORY ${PROJECT_BINARY_DIR})
endif()

# tools/run-benchmarks.sh runs every build/tests/bench/bench_*: the Python benchmark joins them.
if(MCA_BUILD_BENCHMARKS)
  file(GENERATE OUTPUT ${PROJECT_BINARY_DIR}/tests/bench/bench_python
    CONTENT "#!/bin/sh\nPYTHONPATH=${PROJECT_BINARY_DIR}/python MCAKIT_SOURCE_DIR=${PROJECT_SOURCE_DIR} exec ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/tests/python/bench_python.py \"$@\"\n"
    FILE_PERMISSIONS OWNER_READ OWNER_WRITE OWNER_EXECUTE GROUP_READ GROUP_EXECUTE WORLD_READ WORLD_EXECUTE)
endif()
