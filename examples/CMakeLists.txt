# Short programs against the library, as a user would write them. Built and run by the test suite.
add_executable(summarize summarize.cpp)
target_link_libraries(summarize PRIVATE ergbd::ergbd)
target_compile_options(summarize PRIVATE ${ERGBD_WARNINGS})
if(ERGBD_BUILD_TESTS)
  add_test(NAME example_summarize COMMAND summarize ${ERGBD_SHARED_DIR}/data/real/imx636_evt3_trigger.raw)
  set_tests_properties(example_summarize PROPERTIES
    PASS_REGULAR_EXPRESSION "1280x720, 82469 CD events \\(41439 ON\\), 2 trigger edges over 1251317 us")
endif()
