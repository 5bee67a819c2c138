cmake_minimum_required(VERSION 3.16)
project(sar_msgs)

find_package(catkin REQUIRED COMPONENTS
  message_generation std_msgs geometry_msgs nav_msgs actionlib_msgs)

add_message_files(FILES
  DistressedPerson.msg
  DistressedPersonArray.msg
  AgentState.msg
  AgentCommand.msg
  MissionState.msg
  VisualOdometry.msg
  LinkProbe.msg
  MocapBody.msg
  MocapFrame.msg
  Collision.msg
  RcInput.msg
  NavigationStatus.msg
  ExplorationStatus.msg
  FlightControllerState.msg
)
add_service_files(FILES
  TakeOff.srv
  Land.srv
  SupplySignal.srv
  MissionCommand.srv
  PlanPath.srv
)
add_action_files(FILES
  CollectSupplies.action
  DeliverSupplies.action
)
generate_messages(DEPENDENCIES std_msgs geometry_msgs nav_msgs actionlib_msgs)

catkin_package(CATKIN_DEPENDS message_runtime std_msgs geometry_msgs nav_msgs actionlib_msgs)
