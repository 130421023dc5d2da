# kinefit's Python module: build/python/kinefit/ holds the package (__init__.py) and the compiled
# _kinefit, so that PYTHONPATH=build/python imports it; cmake --install puts it in site-packages.
set(KINEFIT_PYTHON_DIR ${CMAKE_BINARY_DIR}/python/kinefit)
pybind11_add_module(_kinefit NO_EXTRAS src/module.cpp)  # no LTO: it links a static library built without
target_link_libraries(_kinefit PRIVATE kinefit_lib)
target_compile_options(_kinefit PRIVATE -Wall -Wextra)
set_target_properties(_kinefit PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${KINEFIT_PYTHON_DIR})
configure_file(kinefit/__init__.py ${KINEFIT_PYTHON_DIR}/__init__.py COPYONLY)

set(KINEFIT_PYTHON_INSTALL_DIR
    ${CMAKE_INSTALL_LIBDIR}/python${Python_VERSION_MAJOR}.${Python_VERSION_MINOR}/dist-packages/kinefit)
install(TARGETS _kinefit LIBRARY DESTINATION ${KINEFIT_PYTHON_INSTALL_DIR})
install(FILES kinefit/__init__.py DESTINATION ${KINEFIT_PYTHON_INSTALL_DIR})

if(KINEFIT_BUILD_TESTS)
  add_test(NAME python.pytest
           COMMAND ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/tests)
  set(KINEFIT_PYTEST_ENVIRONMENT
      "PYTHONPATH=${CMAKE_BINARY_DIR}/python;KINEFIT_CLI=$<TARGET_FILE:kinefit>;KINEFIT_SHARED_DIR=${CMAKE_SOURCE_DIR}/../shared")
  if(KINEFIT_SANITIZE)
    # The interpreter is not instrumented: AddressSanitizer's runtime must be loaded first, and
    # libstdc++ with it (else its __cxa_throw interceptor finds nothing to wrap and the first C++
    # exception aborts the interpreter); CPython keeps memory until exit by design, so leaks
    # are not checked in this one test.
    execute_process(COMMAND ${CMAKE_CXX_COMPILER} -print-file-name=libasan.so OUTPUT_VARIABLE KINEFIT_LIBASAN
                    OUTPUT_STRIP_TRAILING_WHITESPACE)
    execute_process(COMMAND ${CMAKE_CXX_COMPILER} -print-file-name=libstdc++.so.6 OUTPUT_VARIABLE KINEFIT_LIBSTDCXX
                    OUTPUT_STRIP_TRAILING_WHITESPACE)
    list(APPEND KINEFIT_PYTEST_ENVIRONMENT "LD_PRELOAD=${KINEFIT_LIBASAN}:${KINEFIT_LIBSTDCXX}" "ASAN_OPTIONS=detect_leaks=0")
  endif()
  set_tests_properties(python.pytest PROPERTIES ENVIRONMENT "${KINEFIT_PYTEST_ENVIRONMENT}")
endif()
