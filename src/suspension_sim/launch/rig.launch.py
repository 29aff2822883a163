"""Start the ridelab rig under ``ros2 launch`` on a full ROS 2 install.

    ros2 launch suspension_sim rig.launch.py params_file:=rig_params.yaml bag:=run1

``params_file`` is the same ROS 2 parameter YAML that ``ridelab run`` writes
(``<bag>.logs/params.yaml``) or accepts with ``--params``: one section per node
(``recorder``, ``road_node``, ``controller``, ``sim_node``). PyPI has no
``launch_ros``, so ``ridelab run`` does the same thing itself; this file exists
for users with a ROS 2 distribution. Kept thin on purpose: no logic lives here.
"""

from launch import LaunchDescription
from launch.actions import (
    DeclareLaunchArgument,
    EmitEvent,
    RegisterEventHandler,
    SetEnvironmentVariable,
)
from launch.event_handlers import OnProcessExit
from launch.events import Shutdown
from launch.substitutions import EnvironmentVariable, LaunchConfiguration, PathJoinSubstitution
from launch_ros.actions import Node
from launch_ros.substitutions import FindPackageShare

#: Fast DDS profile of the rig (docs/rig.md, "Fast DDS profile"); a profile already named
#: by the environment is kept, as ``ridelab run`` does.
PROFILE = "FASTDDS_DEFAULT_PROFILES_FILE"


#: (package, executable) of every node, in start order: the sim node last, it waits for the
#: others; each node is named after its executable.
NODES = (
    ("suspension_sim", "recorder"),
    ("road_publisher", "road_node"),
    ("controller_node", "controller"),
    ("suspension_sim", "sim_node"),
)


def generate_launch_description() -> LaunchDescription:
    params = LaunchConfiguration("params_file")
    bag = LaunchConfiguration("bag")
    nodes = [
        Node(
            package=package,
            executable=executable,
            name=executable,
            parameters=[params, {"output": bag}] if executable == "recorder" else [params],
            output="screen",
        )
        for package, executable in NODES
    ]
    sim = nodes[-1]
    return LaunchDescription(
        [
            DeclareLaunchArgument("params_file", description="ROS 2 parameter YAML of the rig"),
            DeclareLaunchArgument("bag", default_value="ridelab_run", description="bag directory"),
            SetEnvironmentVariable(
                PROFILE,
                EnvironmentVariable(
                    PROFILE,
                    default_value=PathJoinSubstitution(
                        [FindPackageShare("suspension_sim"), "config", "fastdds_rig.xml"]
                    ),
                ),
            ),
            *nodes,
            # the run ends when the sim node has simulated its duration
            RegisterEventHandler(
                OnProcessExit(target_action=sim, on_exit=[EmitEvent(event=Shutdown())])
            ),
        ]
    )
