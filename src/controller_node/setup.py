"""ament_python build of controller_node: everything it installs is declared in setup.cfg."""

from setuptools import setup

setup()
