# Builds the libFuzzer targets in fuzz/ with clang, as an external project of the main build, and runs each for a
# short smoke time in the test suite. Skipped, with a message, where clang or its fuzzer runtime is missing.
find_program(ERGBD_CLANGXX NAMES clang++ clang++-14)
file(GLOB ERGBD_LIBFUZZER /usr/lib/llvm-*/lib/clang/*/lib/linux/libclang_rt.fuzzer-x86_64.a)
if(NOT ERGBD_CLANGXX OR NOT ERGBD_LIBFUZZER)
  message(STATUS "fuzz targets skipped: needs clang++ and libclang-rt-dev (scripts/install-deps installs both)")
  return()
endif()

include(ExternalProject)
set(ERGBD_FUZZ_BIN ${CMAKE_BINARY_DIR}/fuzz)
ExternalProject_Add(ergbd_fuzzers
  SOURCE_DIR ${CMAKE_SOURCE_DIR}/fuzz
  BINARY_DIR ${ERGBD_FUZZ_BIN}
  CMAKE_ARGS -DCMAKE_CXX_COMPILER=${ERGBD_CLANGXX} -DCMAKE_BUILD_TYPE=RelWithDebInfo
             -DERGBD_GENERATED_DIR=${CMAKE_BINARY_DIR}/generated
  BUILD_ALWAYS ON
  INSTALL_COMMAND "")

if(ERGBD_BUILD_TESTS)
  set(ERGBD_FUZZ_SECONDS 8 CACHE STRING "Seconds each fuzz target runs in the test suite")
  foreach(target fuzz_evt2 fuzz_evt21 fuzz_evt3 fuzz_raw_file fuzz_dat fuzz_csv fuzz_aedat4 fuzz_config fuzz_sequencer
                 fuzz_scene)
    # The first corpus folder is scratch (libFuzzer writes what it finds there). The decoders are seeded by the real
    # recordings and by small files with trigger words in their first 8 KB (the fuzzer reads no further: the real
    # imx636 file's first trigger is 0.3 s in); the text parsers by fuzz/seeds/config; the sequencer by trigger
    # streams of whole scans; the scene parser by scene files.
    set(seeds ${ERGBD_SHARED_DIR}/data/real ${CMAKE_SOURCE_DIR}/fuzz/seeds/decoders)
    if(target STREQUAL fuzz_config)
      set(seeds ${CMAKE_SOURCE_DIR}/fuzz/seeds/config)
    elseif(target STREQUAL fuzz_sequencer)
      set(seeds ${CMAKE_SOURCE_DIR}/fuzz/seeds/triggers)
    elseif(target STREQUAL fuzz_scene)
      set(seeds ${CMAKE_SOURCE_DIR}/fuzz/seeds/scenes)
    endif()
    add_test(NAME ${target}
             COMMAND ${CMAKE_COMMAND} -E env ASAN_OPTIONS=detect_leaks=1
                     ${CMAKE_SOURCE_DIR}/scripts/run-fuzzer ${ERGBD_FUZZ_BIN}/${target}
                     ${CMAKE_BINARY_DIR}/fuzz-corpus/${target} ${ERGBD_FUZZ_SECONDS} ${seeds})
    set_tests_properties(${target} PROPERTIES LABELS fuzz TIMEOUT 120)
  endforeach()
endif()
