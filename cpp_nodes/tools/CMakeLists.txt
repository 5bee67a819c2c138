sar_add_node(link_probe SOURCES link_probe_node.cpp)
sar_add_gtest(test_msgs SOURCES test/test_msgs.cpp LIBS ${catkin_LIBRARIES})

# The mission's recorder (`./sar mission`): rosbag record's bag in one thread.
find_package(rosbag_storage REQUIRED)
find_package(topic_tools REQUIRED)
sar_add_node(recorder SOURCES recorder_node.cpp LIBS ${rosbag_storage_LIBRARIES} ${topic_tools_LIBRARIES})
target_include_directories(recorder SYSTEM PRIVATE ${rosbag_storage_INCLUDE_DIRS} ${topic_tools_INCLUDE_DIRS})
