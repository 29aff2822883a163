"""What every ridelab node shares (ROS glue, no physics).

* :mod:`ridelab_ros.topics`: the rig's topic names, message types and QoS, one table.
* :mod:`ridelab_ros.params`: node parameters declared from tables, with ranges.
* :mod:`ridelab_ros.codec`: the fixed-layout CDR codec of the per-step messages.
* :mod:`ridelab_ros.spin`: the wait-set spinner of raw subscriptions.
* :mod:`ridelab_ros.lifecycle`: init, signals, bad parameters (exit 2), shutdown.
* :mod:`ridelab_ros.clock`: sim-time stamps, one rule.
* :mod:`ridelab_ros.realtime`: absolute sleeps and realtime scheduling of a loop thread.
* :mod:`ridelab_ros.ranges`: the validity range of every shared run parameter (ROS-free).

Imports run one way: ``suspension_interfaces`` <- ``ridelab_ros`` <- the node packages
(``road_publisher``, ``controller_node``, ``suspension_sim``).
"""
