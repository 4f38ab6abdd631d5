# ROS 1 from Debian's packages (scripts/install-deps): roscpp and the message headers, rosbag_storage for bags, and
# event_camera_msgs/EventPacket generated from ros/msg/ by Debian's gencpp (the package is not in Debian).
pkg_check_modules(ROS REQUIRED IMPORTED_TARGET roscpp roscpp_serialization rostime roslz4 console_bridge)
# rosbag_storage's pkg-config file names the ROS 2 pluginlib Debian ships: link the library itself.
find_library(ERGBD_ROSBAG_STORAGE rosbag_storage REQUIRED)
find_package(Boost REQUIRED COMPONENTS filesystem)
find_file(ERGBD_GENCPP gen_cpp.py PATHS /usr/lib/gencpp REQUIRED NO_DEFAULT_PATH)
find_path(ERGBD_STD_MSGS_DIR Header.msg PATHS /usr/share/std_msgs/msg REQUIRED NO_DEFAULT_PATH)
if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3)  # Debian's, where apt puts genmsg
endif()
find_package(Python3 REQUIRED COMPONENTS Interpreter)

set(ERGBD_ROS_MSG_DIR ${PROJECT_SOURCE_DIR}/ros/msg)
set(ERGBD_ROS_GENERATED ${PROJECT_BINARY_DIR}/ros/include)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${ERGBD_ROS_MSG_DIR}/EventPacket.msg)
execute_process(
  COMMAND ${Python3_EXECUTABLE} ${ERGBD_GENCPP} ${ERGBD_ROS_MSG_DIR}/EventPacket.msg
          -Ievent_camera_msgs:${ERGBD_ROS_MSG_DIR} -Istd_msgs:${ERGBD_STD_MSGS_DIR} -p event_camera_msgs
          -o ${ERGBD_ROS_GENERATED}/event_camera_msgs -e /usr/share/gencpp
  RESULT_VARIABLE gencpp_result ERROR_VARIABLE gencpp_error OUTPUT_QUIET)
if(NOT gencpp_result EQUAL 0)
  message(FATAL_ERROR "gencpp could not generate event_camera_msgs/EventPacket.h: ${gencpp_error}")
endif()

add_library(ergbd_ros_deps INTERFACE)
# SYSTEM: ROS's and the generated headers are not ours to hold to our warnings.
# rosbag/bag.h includes pluginlib/class_loader.hpp, which Debian ships in ROS 2's layout (and what it includes):
# /usr/include/<package>/<package>/.
set(ros2_layout)
foreach(package pluginlib class_loader rcpputils rcutils ament_index_cpp)
  list(APPEND ros2_layout /usr/include/${package})
endforeach()
target_include_directories(ergbd_ros_deps SYSTEM INTERFACE ${ERGBD_ROS_GENERATED} ${ROS_INCLUDE_DIRS} ${ros2_layout})
target_link_libraries(ergbd_ros_deps INTERFACE PkgConfig::ROS ${ERGBD_ROSBAG_STORAGE} Boost::filesystem)
