# The ergbd command-line tool: one file per subcommand, each a thin layer over the library.
add_executable(ergbd
  ergbd/main.cpp
  ergbd/cmd_info.cpp
  ergbd/cmd_convert.cpp
  ergbd/cmd_patterns.cpp
  ergbd/cmd_projector.cpp
  ergbd/cmd_simulate.cpp
  ergbd/cmd_reconstruct.cpp
  ergbd/cmd_run.cpp
  ergbd/stop_signals.cpp
  ergbd/reconstruction_cli.cpp
  ergbd/cmd_compare.cpp
  ergbd/cmd_calibrate.cpp
  ergbd/cmd_calibrate_colour.cpp
  ergbd/cmd_evaluate.cpp
  ergbd/cmd_evaluate_adaptive.cpp
)
target_link_libraries(ergbd PRIVATE ergbd::ergbd CLI11::CLI11 nlohmann_json::nlohmann_json)
target_compile_options(ergbd PRIVATE ${ERGBD_WARNINGS})
target_compile_definitions(ergbd PRIVATE ERGBD_WITH_ROS=$<BOOL:${ERGBD_BUILD_ROS}>)
if(ERGBD_BUILD_ROS)
  target_sources(ergbd PRIVATE ergbd/cmd_view.cpp)
endif()

# The ROS node, in the layout roslaunch and rosrun look for: build/ros/ergbd/ (package.xml, launch/, the node).
if(ERGBD_BUILD_ROS)
  add_executable(ergbd_ros_node ergbd_ros/main.cpp)
  target_link_libraries(ergbd_ros_node PRIVATE ergbd::ergbd)
  target_compile_options(ergbd_ros_node PRIVATE ${ERGBD_WARNINGS})
  set_target_properties(ergbd_ros_node PROPERTIES OUTPUT_NAME ergbd_ros
                                                  RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/ros/ergbd)
endif()
if(ERGBD_BUILD_ROS)
  configure_file(${PROJECT_SOURCE_DIR}/ros/package.xml ${PROJECT_BINARY_DIR}/ros/ergbd/package.xml COPYONLY)
  configure_file(${PROJECT_SOURCE_DIR}/ros/launch/ergbd.launch ${PROJECT_BINARY_DIR}/ros/ergbd/launch/ergbd.launch
                 COPYONLY)
  # Installed as catkin installs a package: share/ergbd/ (package.xml, launch/), lib/ergbd/ (the node).
  install(TARGETS ergbd_ros_node RUNTIME DESTINATION lib/ergbd COMPONENT ros)
  install(FILES ${PROJECT_SOURCE_DIR}/ros/package.xml DESTINATION share/ergbd COMPONENT ros)
  install(FILES ${PROJECT_SOURCE_DIR}/ros/launch/ergbd.launch DESTINATION share/ergbd/launch COMPONENT ros)
  # catkin's mark of a prefix that holds packages: roslaunch and rosrun look for nodes in its lib/<package>/.
  install(FILES ${PROJECT_SOURCE_DIR}/ros/.catkin DESTINATION . COMPONENT ros)
endif()
