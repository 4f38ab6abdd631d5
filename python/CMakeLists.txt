# The Python module `ergbd` (docs/python.md): the package folder build/python/ergbd holds the compiled _ergbd and the
# Python files beside it, so `PYTHONPATH=build/python python3 -c "import ergbd"` works from the checkout, and
# `cmake --install` puts the same folder into the interpreter's site-packages.
#
# Built for Debian's interpreter, where apt puts numpy and pytest, unless -DPython3_EXECUTABLE says otherwise (a
# pyenv or venv python on the PATH first would not see them).
if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3)
endif()
find_package(Python3 REQUIRED COMPONENTS Interpreter Development.Module)
find_package(pybind11 CONFIG)
if(NOT pybind11_FOUND)
  message(FATAL_ERROR "pybind11 not found: run scripts/install-deps (pybind11-dev), or -DERGBD_BUILD_PYTHON=OFF")
endif()

set(package ${PROJECT_BINARY_DIR}/python/ergbd)
file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
pybind11_add_module(ergbd_python MODULE NO_EXTRAS ${sources})
set_target_properties(ergbd_python PROPERTIES OUTPUT_NAME _ergbd LIBRARY_OUTPUT_DIRECTORY ${package})
target_link_libraries(ergbd_python PRIVATE ergbd_lib_pic nlohmann_json::nlohmann_json)
target_compile_options(ergbd_python PRIVATE ${ERGBD_WARNINGS})

# The pure-Python part and the type stubs, copied beside the module (again whenever one changes).
file(GLOB python_files CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/ergbd/*)
foreach(file ${python_files})
  get_filename_component(name ${file} NAME)
  configure_file(${file} ${package}/${name} COPYONLY)
endforeach()

# lib/python3.N/ under the install prefix, and the interpreter's own folder name: dist-packages for Debian's (where
# its python3 looks under /usr/local), site-packages for others.
execute_process(COMMAND ${Python3_EXECUTABLE} -c "import sysconfig, os; print(os.path.basename(sysconfig.get_path('platlib')))"
                OUTPUT_VARIABLE packages OUTPUT_STRIP_TRAILING_WHITESPACE)
set(site lib/python${Python3_VERSION_MAJOR}.${Python3_VERSION_MINOR}/${packages})
set(ERGBD_PYTHON_INSTALL_DIR ${site} CACHE PATH "Where `cmake --install` puts the Python package (relative: to the prefix)")
install(DIRECTORY ${package} DESTINATION ${ERGBD_PYTHON_INSTALL_DIR} COMPONENT python PATTERN __pycache__ EXCLUDE)

if(ERGBD_BUILD_TESTS)
  # One ctest entry per test file, so that they run in parallel.
  file(GLOB tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/tests/test_*.py)
  foreach(test ${tests})
    get_filename_component(name ${test} NAME_WE)
    add_test(NAME python_${name}
             COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider ${test}
             WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
    set_tests_properties(python_${name} PROPERTIES TIMEOUT 300 ENVIRONMENT
      "PYTHONPATH=${PROJECT_BINARY_DIR}/python;ERGBD_BUILD_DIR=${PROJECT_BINARY_DIR};ERGBD_TOOL=$<TARGET_FILE:ergbd>;ERGBD_REAL_DATA=${ERGBD_SHARED_DIR}/data/real;ERGBD_SOURCE_DIR=${PROJECT_SOURCE_DIR};MPLBACKEND=Agg")
  endforeach()
endif()
