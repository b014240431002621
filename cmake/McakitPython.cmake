# Finds what the Python package needs (python/): an interpreter that has numpy (Debian's
# /usr/bin/python3 when the first python3 on PATH has none, e.g. a pyenv one), its headers
# and pybind11. Sets MCAKIT_PYTHON OFF with a message naming what is missing; otherwise
# Python3_EXECUTABLE, MCAKIT_PY_INSTALL_DIR (site-packages below the prefix) and
# MCAKIT_PY_TO_LIBDIR (from there to the libraries, for the installed RPATH).
if(NOT MCAKIT_PYTHON)
  return()
endif()
if(NOT MCA_SANITIZE STREQUAL "" OR MCA_FUZZ)
  # An extension built with a sanitizer loads only into an interpreter started with its runtime
  # preloaded; the sanitizer builds test the C++ side, the normal build the package.
  message(STATUS "MCAKIT_PYTHON: off in a sanitizer or fuzzing build")
  set(MCAKIT_PYTHON OFF)
  return()
endif()
if(NOT Python3_EXECUTABLE)
  foreach(candidate python3 /usr/bin/python3)
    find_program(_mcakit_py NAMES ${candidate} NO_CACHE)
    if(_mcakit_py)
      execute_process(COMMAND ${_mcakit_py} -c "import numpy" RESULT_VARIABLE _mcakit_np OUTPUT_QUIET ERROR_QUIET)
      if(_mcakit_np EQUAL 0)
        set(Python3_EXECUTABLE ${_mcakit_py})
        break()
      endif()
    endif()
    unset(_mcakit_py)
  endforeach()
endif()
find_package(Python3 COMPONENTS Interpreter Development.Module NumPy QUIET)
if(NOT Python3_Interpreter_FOUND OR NOT Python3_Development.Module_FOUND OR NOT Python3_NumPy_FOUND)
  message(STATUS "MCAKIT_PYTHON: off: needs python3 with numpy and its headers (apt-get install python3-dev python3-numpy, or tools/setup.sh)")
  set(MCAKIT_PYTHON OFF)
  return()
endif()
find_package(pybind11 CONFIG QUIET)
if(NOT pybind11_FOUND)
  message(STATUS "MCAKIT_PYTHON: off: pybind11 not found (apt-get install pybind11-dev, or tools/setup.sh)")
  set(MCAKIT_PYTHON OFF)
  return()
endif()
if(NOT MCAKIT_PY_INSTALL_DIR)
  execute_process(COMMAND ${Python3_EXECUTABLE} -c
    "import sysconfig; print(sysconfig.get_path('platlib', 'posix_prefix', vars={'base': '', 'platbase': ''}).lstrip('/'))"
    OUTPUT_VARIABLE MCAKIT_PY_INSTALL_DIR OUTPUT_STRIP_TRAILING_WHITESPACE)
endif()
file(RELATIVE_PATH MCAKIT_PY_TO_LIBDIR /${MCAKIT_PY_INSTALL_DIR}/mcakit /${CMAKE_INSTALL_LIBDIR})
message(STATUS "MCAKIT_PYTHON: on (${Python3_EXECUTABLE}, pybind11 ${pybind11_VERSION}; installs to <prefix>/${MCAKIT_PY_INSTALL_DIR})")
