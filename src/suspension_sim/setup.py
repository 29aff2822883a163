"""The ament_python build of suspension_sim: metadata, package data and executables are in
setup.cfg; the data files are listed here, where the launch files and DDS profiles are globbed."""

from glob import glob

from ridelab_ros.entry_scripts import develop
from setuptools import setup

setup(
    cmdclass={"develop": develop},  # the node scripts as they are (ridelab_ros.entry_scripts)
    data_files=[
        ("share/ament_index/resource_index/packages", ["resource/suspension_sim"]),
        ("share/suspension_sim", ["package.xml"]),
        ("share/suspension_sim/launch", glob("launch/*.launch.py")),
        ("share/suspension_sim/config", glob("config/*.xml")),
    ],
)
