<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>ridelab_ros</name>
  <version>0.1.0</version>
  <description>Node support shared by every ridelab node: the rig's topic names and QoS in one table, parameters declared from tables with descriptors and ranges, the fixed-layout CDR codec, the wait-set spinner, the node life cycle (SIGINT/SIGTERM, bad parameters exit 2), sim-time stamps and realtime sleeps.</description>
  <maintainer email="ridelab@example.org">ridelab</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>rclpy</exec_depend>
  <exec_depend>rcl_interfaces</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <!-- lean_imports: numba and rosidl_generator_py for the nodes -->
  <exec_depend>python3-numba</exec_depend>
  <exec_depend>rosidl_generator_py</exec_depend>
  <!-- entry_scripts: the develop command of the node packages' setup.py -->
  <build_export_depend>python3-setuptools</build_export_depend>

  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
