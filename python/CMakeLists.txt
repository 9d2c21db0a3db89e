# `import unshake` (docs/python.md): a pybind11 module over the stage libraries, built when
# pybind11 (Debian's pybind11-dev) and Python's headers are found; its pytest tests run in ctest.
# Debian's interpreter by default: a python3 earlier on PATH (pyenv, venv) may lack numpy.
if(NOT DEFINED Python_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python_EXECUTABLE /usr/bin/python3)
endif()
find_package(Python 3 COMPONENTS Interpreter Development.Module)
if(Python_FOUND)
  set(PYBIND11_FINDPYTHON ON)
  find_package(pybind11 2.6 CONFIG QUIET)
endif()
if(NOT pybind11_FOUND)
  message(STATUS "unshake Python module: off (no pybind11 / Python headers: apt-get install pybind11-dev python3-dev)")
  return()
endif()

pybind11_add_module(unshake_python unshake_module.cc)
set_target_properties(unshake_python PROPERTIES OUTPUT_NAME unshake
                      LIBRARY_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
target_link_libraries(unshake_python PRIVATE unshake_library)
set(UNSHAKE_PYTHON_INSTALL_DIR ${CMAKE_INSTALL_LIBDIR}/python3/dist-packages
    CACHE STRING "where cmake --install puts the Python module")
install(TARGETS unshake_python LIBRARY DESTINATION ${UNSHAKE_PYTHON_INSTALL_DIR})

if(UNSHAKE_BUILD_TESTS)
  add_test(NAME python_module
           COMMAND ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/tests
                   --unshake-binary $<TARGET_FILE:unshake>)
  set_tests_properties(python_module PROPERTIES ENVIRONMENT "PYTHONPATH=${CMAKE_CURRENT_BINARY_DIR}"
                       TIMEOUT 300)
endif()
