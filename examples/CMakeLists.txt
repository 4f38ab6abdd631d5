# Short programs against the library, as a user would write them. Built and run by the test suite.
add_executable(summarize summarize.cpp)
target_link_libraries(summarize PRIVATE ergbd::ergbd)
target_compile_options(summarize PRIVATE ${ERGBD_WARNINGS})
if(ERGBD_BUILD_TESTS)
  add_test(NAME example_summarize COMMAND summarize ${ERGBD_SHARED_DIR}/data/real/imx636_evt3_trigger.raw)
  set_tests_properties(example_summarize PROPERTIES
    PASS_REGULAR_EXPRESSION "1280x720, 82469 CD events \\(41439 ON\\), 2 trigger edges over 1251317 us")
endif()

add_executable(simulate simulate.cpp)
target_link_libraries(simulate PRIVATE ergbd::ergbd)
target_compile_options(simulate PRIVATE ${ERGBD_WARNINGS})
if(ERGBD_BUILD_TESTS)
  # 19 scans of 495 us from t = 1 ms; the last one's ID starts at 9910 us and ends after 10 ms: 18 x 4 + 1 edges.
  add_test(NAME example_simulate COMMAND simulate ${CMAKE_CURRENT_BINARY_DIR}/simulated.raw)
  set_tests_properties(example_simulate PROPERTIES PASS_REGULAR_EXPRESSION "73 trigger edges, 19 scans")
endif()

add_executable(reconstruct reconstruct.cpp)
target_link_libraries(reconstruct PRIVATE ergbd::ergbd)
target_compile_options(reconstruct PRIVATE ${ERGBD_WARNINGS})
if(ERGBD_BUILD_TESTS)
  # The plane of examples/simulate is 600 mm away: a frame per scan whose line came before the end (18 of 19).
  add_test(NAME example_reconstruct COMMAND reconstruct ${CMAKE_CURRENT_BINARY_DIR}/simulated.raw)
  set_tests_properties(example_reconstruct PROPERTIES DEPENDS example_simulate
    PASS_REGULAR_EXPRESSION "18 frames, [0-9]+ points, mean depth 600\\.[0-9] mm")
  set_tests_properties(example_simulate PROPERTIES FIXTURES_SETUP simulated_raw)
  set_tests_properties(example_reconstruct PROPERTIES FIXTURES_REQUIRED simulated_raw)
endif()
