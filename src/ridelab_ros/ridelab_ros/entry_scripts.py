"""``setup.py develop`` that installs a node package's ``scripts`` as they are.

The node executables are plain scripts (``scripts/<executable>`` of each node package, see
:func:`ridelab_ros.early_exit.node_main`), not console-script wrappers. ``setup.py install``
(colcon without ``--symlink-install``) copies them with this interpreter's ``#!`` line;
setuptools' ``develop`` (colcon ``--symlink-install``) would instead write a wrapper that
imports ``pkg_resources`` and execs the source file. :class:`develop` writes them the way
``install`` does. The node packages' ``setup.py`` use it as ``cmdclass``; importing this
module needs setuptools, so nothing but a ``setup.py`` imports it.
"""

from setuptools.command.develop import develop as _develop
from setuptools.command.easy_install import ScriptWriter


class develop(_develop):  # noqa: N801 (the command's name)
    """``develop`` whose scripts are copies of the source with this interpreter's ``#!``."""

    def install_script(self, dist, script_name, script_text, dev_path=None):
        body = script_text.split("\n", 1)[1] if script_text.startswith("#!") else script_text
        text = ScriptWriter.get_header(script_text) + body
        self.write_script(script_name, text.encode(), "b")
