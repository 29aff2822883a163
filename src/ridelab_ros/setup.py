"""ament_python build of ridelab_ros: everything it installs is declared in setup.cfg."""

from setuptools import setup

setup()
