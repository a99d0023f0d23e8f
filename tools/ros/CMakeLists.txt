# hallucinate_node: the ROS 1 node (Debian's ros-core, libroscpp-dev, libsensor-msgs-dev). Built only
# when roscpp is found; Debian ships roscpp.pc, and the messages are headers in /usr/include.
find_package(PkgConfig QUIET)
if(PkgConfig_FOUND)
  pkg_check_modules(ROSCPP QUIET IMPORTED_TARGET roscpp)
endif()
find_path(HALLUCINATE_SENSOR_MSGS_INCLUDE sensor_msgs/LaserScan.h)
if(NOT ROSCPP_FOUND OR NOT HALLUCINATE_SENSOR_MSGS_INCLUDE)
  message(STATUS "hallucinate_node: roscpp or sensor_msgs not found, the ROS node is not built "
                 "(apt-get install ros-core libroscpp-dev libsensor-msgs-dev)")
  return()
endif()

add_executable(hallucinate_node hallucinate_node.cpp)
target_include_directories(hallucinate_node PRIVATE ${HALLUCINATE_SENSOR_MSGS_INCLUDE})
target_link_libraries(hallucinate_node PRIVATE hallucinate_runtime PkgConfig::ROSCPP)
install(TARGETS hallucinate_node RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

# The integration test's publisher and checker (run by scripts/stages/50-ros.sh with a roscore).
add_executable(ros_scan_check ${PROJECT_SOURCE_DIR}/tests/ros/ros_scan_check.cpp)
target_include_directories(ros_scan_check PRIVATE ${HALLUCINATE_SENSOR_MSGS_INCLUDE})
target_link_libraries(ros_scan_check PRIVATE hallucinate::hallucinate PkgConfig::ROSCPP)
