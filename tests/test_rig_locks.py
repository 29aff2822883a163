"""Nothing left behind by a run (issue 17, item 5), without ROS: the domain lock files are
removed at exit, a killed run's file is taken over, the lock directory works for any user,
and Fast DDS's shared-memory files of dead participants are cleaned at the next start."""

from __future__ import annotations

import fcntl
import os
import secrets
import stat
from pathlib import Path

import pytest
from suspension_sim.rig import launcher


@pytest.fixture
def lock_dir(tmp_path, monkeypatch) -> Path:
    d = tmp_path / "locks"
    monkeypatch.setenv(launcher.LOCK_DIR_VAR, str(d))
    return d


def test_the_lock_file_is_held_during_the_run_and_removed_at_its_end(lock_dir):
    with launcher.reserve_domain_id(150) as domain:
        path = lock_dir / "domain-150.lock"
        assert domain == 150 and path.is_file()
        with pytest.raises(launcher.LaunchError, match="ROS_DOMAIN_ID 150 is in use"):
            with launcher.reserve_domain_id(150):
                pass
        with launcher.reserve_domain_id(None, 150, 152) as other:
            assert other == 151  # 150 is held: the free one
    assert list(lock_dir.iterdir()) == []


def test_a_killed_runs_lock_file_is_reclaimed(lock_dir):
    lock_dir.mkdir()
    stale = lock_dir / "domain-160.lock"  # left by a run killed by SIGKILL: nobody holds it
    stale.write_text("")
    held = lock_dir / "domain-161.lock"  # a live run's
    fd = os.open(held, os.O_RDONLY | os.O_CREAT)
    fcntl.flock(fd, fcntl.LOCK_EX)
    try:
        with launcher.reserve_domain_id(162):
            assert not stale.exists() and held.exists()
        with launcher.reserve_domain_id(None, 160, 162) as domain:
            assert domain == 160
    finally:
        os.close(fd)


def test_the_lock_directory_and_files_are_usable_by_every_user(lock_dir):
    old = os.umask(0o077)  # a restrictive umask must not make the files private
    try:
        with launcher.reserve_domain_id(170):
            mode = (lock_dir / "domain-170.lock").stat().st_mode
            assert stat.S_IMODE(mode) == 0o644  # readable: flock needs no write access
            assert stat.S_IMODE(lock_dir.stat().st_mode) == 0o1777  # like /tmp
    finally:
        os.umask(old)
    # another user's file (read-only to us) is locked read-only, without PermissionError
    ro = lock_dir / "domain-171.lock"
    ro.write_text("")
    ro.chmod(0o444)
    with launcher.reserve_domain_id(171) as domain:
        assert domain == 171


def _fake_segment(live: bool):
    """A Fast DDS segment (``fastdds_<16 chars>`` and its ``_el`` lock file) in /dev/shm;
    a live one's lock file is held, as a running participant holds it."""
    name = Path("/dev/shm") / f"fastdds_{secrets.token_hex(8)}"
    name.write_bytes(b"\0" * 16)
    lock = Path(f"{name}_el")
    lock.write_bytes(b"")
    fd = None
    if live:
        fd = os.open(lock, os.O_RDONLY)
        fcntl.flock(fd, fcntl.LOCK_EX)
    return name, lock, fd


@pytest.mark.skipif(not Path("/dev/shm").is_dir(), reason="no /dev/shm on this system")
def test_shared_memory_of_dead_participants_is_cleaned_and_live_ones_kept():
    dead, dead_lock, _ = _fake_segment(live=False)
    live, live_lock, fd = _fake_segment(live=True)
    try:
        assert launcher.clean_shared_memory(), "the venv's fastdds tool is missing"
        assert not dead.exists() and not dead_lock.exists()
        assert live.exists() and live_lock.exists()
    finally:
        os.close(fd)
        for f in (dead, dead_lock, live, live_lock):
            f.unlink(missing_ok=True)


def _fake_tool(tmp_path: Path, clean_py: str | None, script: str) -> None:
    """A ``fastdds`` executable ``bin/fastdds`` (shell ``script``) with, unless None,
    ``tools/fastdds/shm/clean.py`` beside it, as the venv lays them out."""
    bin_dir = tmp_path / "bin"
    bin_dir.mkdir()
    tool = bin_dir / "fastdds"
    tool.write_text(f"#!/bin/sh\n{script}\n")
    tool.chmod(0o755)
    if clean_py is not None:
        shm = tmp_path / "tools" / "fastdds" / "shm"
        shm.mkdir(parents=True)
        (shm / "clean.py").write_text(clean_py)


@pytest.mark.parametrize(
    ("clean_py", "script", "ran"),
    [
        ("class Clean:\n    def run(self, force):\n        print('cleaned')\n", "exit 1", True),
        ("class Clean:\n    def run(self, force):\n        raise RuntimeError('x')\n", "", False),
        ("raise SyntaxError('another Fast DDS')\n", "", False),
        (None, 'test "$1 $2" = "shm clean"', True),
        (None, "exit 3", False),
    ],
    ids=["in-process", "clean-fails", "module-fails", "tool-process", "tool-fails"],
)
def test_the_shared_memory_clean_is_best_effort(
    tmp_path, monkeypatch, capsys, clean_py, script, ran
):
    _fake_tool(tmp_path, clean_py, script)
    monkeypatch.setattr(launcher.shutil, "which", lambda name: str(tmp_path / "bin" / name))
    assert launcher.clean_shared_memory() is ran
    assert capsys.readouterr().out == ""  # the tool's counts are not printed
