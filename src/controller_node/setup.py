"""ament_python build of controller_node: everything it installs is declared in setup.cfg;
``develop`` installs the node script as it is (ridelab_ros.entry_scripts)."""

from ridelab_ros.entry_scripts import develop
from setuptools import setup

setup(cmdclass={"develop": develop})
