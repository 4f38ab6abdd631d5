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
  # The plane of examples/simulate is 600 mm away: a frame per scan whose line came before the end (18 of 19), all
  # complete (the latency, ~110 us, brings scan 17's last events before the recording ends); the last written as
  # ergbd reconstruct writes it.
  add_test(NAME example_reconstruct COMMAND reconstruct ${CMAKE_CURRENT_BINARY_DIR}/simulated.raw
                                            ${CMAKE_CURRENT_BINARY_DIR}/rig.yaml M2L1
                                            ${CMAKE_CURRENT_BINARY_DIR}/reconstructed)
  set_tests_properties(example_reconstruct PROPERTIES DEPENDS example_simulate
    PASS_REGULAR_EXPRESSION "18 complete frames; the last, scan 17: [0-9]+ pixels with depth, mean 600\\.[0-9] mm")
  set_tests_properties(example_simulate PROPERTIES FIXTURES_SETUP simulated_raw)
  set_tests_properties(example_reconstruct PROPERTIES FIXTURES_REQUIRED simulated_raw)
endif()

add_executable(live live.cpp)
target_link_libraries(live PRIVATE ergbd::ergbd)
target_compile_options(live PRIVATE ${ERGBD_WARNINGS})
if(ERGBD_BUILD_TESTS)
  # The same recording followed as a live file (finished: it ends two seconds after its last word): the frames of
  # example_reconstruct, and none dropped.
  add_test(NAME example_live COMMAND live ${CMAKE_CURRENT_BINARY_DIR}/simulated.raw ${CMAKE_CURRENT_BINARY_DIR}/rig.yaml
                                          M2L1 ${CMAKE_CURRENT_BINARY_DIR}/followed)
  set_tests_properties(example_live PROPERTIES DEPENDS example_simulate FIXTURES_REQUIRED simulated_raw
    PASS_REGULAR_EXPRESSION "18 frames, 0 scans dropped, [0-9]+ events; the last frame: scan 17")
endif()

add_executable(calibrate calibrate.cpp)
target_link_libraries(calibrate PRIVATE ergbd::ergbd)
target_compile_options(calibrate PRIVATE ${ERGBD_WARNINGS})
if(ERGBD_BUILD_TESTS)
  # A small calibration set from the tool, then the example on it: the default rig's 120 mm baseline comes back.
  add_test(NAME example_calibrate_set COMMAND ergbd simulate --scene calibration --poses 6 --duration 0.02
                                              --out ${CMAKE_CURRENT_BINARY_DIR}/calibration)
  add_test(NAME example_calibrate COMMAND calibrate ${CMAKE_CURRENT_BINARY_DIR}/calibration)
  set_tests_properties(example_calibrate PROPERTIES
    PASS_REGULAR_EXPRESSION "6 views, RMS camera 0\\.[01][0-9]+ px, projector 0\\.[0-2][0-9]+ px; baseline 1(19\\.[4-9]|20\\.[0-5])[0-9]* mm")
  set_tests_properties(example_calibrate_set PROPERTIES FIXTURES_SETUP calibration_set)
  set_tests_properties(example_calibrate PROPERTIES FIXTURES_REQUIRED calibration_set)
endif()
