"""ament_python build of road_publisher: everything it installs is declared in setup.cfg."""

from setuptools import setup

setup()
