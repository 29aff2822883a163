<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>controller_node</name>
  <version>0.1.0</version>
  <description>Semi-active damper control laws (passive, sky-hook, ground-hook, hybrid, ADD, SH-ADD, PID) compiled with numba, and the controller node that runs them on the rig's topics.</description>
  <maintainer email="ridelab@example.org">ridelab</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>rclpy</exec_depend>
  <exec_depend>rcl_interfaces</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>suspension_interfaces</exec_depend>
  <build_depend>ridelab_ros</build_depend>
  <exec_depend>ridelab_ros</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-numba</exec_depend>

  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
