"""Set-up: what is missing is named with the fix; stamps make a second run a no-op."""
import importlib.util
import os
import subprocess

import pytest

from tests.support.procs import REPO

spec = importlib.util.spec_from_file_location("sar_setup", REPO / "setup" / "sar_setup.py")
sar_setup = importlib.util.module_from_spec(spec)
spec.loader.exec_module(sar_setup)


def test_package_list_is_parsed_without_comments():
    names = sar_setup.wanted_packages()
    assert "catkin" in names and "python3-rospy" in names
    assert not any(n.startswith("#") or " " in n for n in names)


def test_missing_package_without_root_names_it_and_the_fix(tmp_path, monkeypatch):
    deb = tmp_path / "debs.txt"
    deb.write_text("# a comment\ncatkin\nsar-no-such-package-xyz  # missing\n")
    monkeypatch.setattr(sar_setup, "DEB_LIST", deb)
    monkeypatch.setattr(os, "geteuid", lambda: 1000)
    with pytest.raises(sar_setup.SetupError) as err:
        sar_setup.ensure_debian_packages()
    msg = str(err.value)
    assert msg.splitlines()[0] == "1 Debian package(s) missing: sar-no-such-package-xyz"
    assert "sudo ./sar setup" in msg and "apt-get install" in msg


def test_apt_failure_is_reported_with_the_log_and_a_hint(tmp_path, monkeypatch):
    fake = tmp_path / "bin"
    fake.mkdir()
    (fake / "apt-get").write_text("#!/bin/sh\necho 'E: Unable to locate package sar-x'\nexit 100\n")
    (fake / "apt-get").chmod(0o755)
    monkeypatch.setenv("PATH", f"{fake}:{os.environ['PATH']}")
    monkeypatch.setattr(sar_setup, "REPO", tmp_path)
    with pytest.raises(sar_setup.SetupError) as err:
        sar_setup.apt(["install", "-y", "sar-x"], "apt-get install")
    msg = str(err.value)
    assert "exit 100" in msg and "Unable to locate package sar-x" in msg
    assert "registry is reachable" in msg


def test_build_fingerprint_follows_source_changes(tmp_path, monkeypatch):
    (tmp_path / "cpp_nodes" / "m").mkdir(parents=True)
    src = tmp_path / "cpp_nodes" / "m" / "a.cpp"
    src.write_text("int main() {}\n")
    (tmp_path / "CMakeLists.txt").write_text("x\n")
    monkeypatch.setattr(sar_setup, "REPO", tmp_path)
    monkeypatch.setattr(sar_setup, "BUILD_INPUTS", ("CMakeLists.txt", "cpp_nodes"))
    before = sar_setup.build_fingerprint()
    assert sar_setup.build_fingerprint() == before
    src.write_text("int main() { return 0; }\n")
    assert sar_setup.build_fingerprint() != before
    (tmp_path / "cpp_nodes" / "m" / "notes.md").write_text("not a build input\n")
    changed = sar_setup.build_fingerprint()
    (tmp_path / "cpp_nodes" / "m" / "notes.md").write_text("still not\n")
    assert sar_setup.build_fingerprint() == changed


def test_second_setup_has_nothing_to_do():
    out = subprocess.run(["/usr/bin/python3", str(REPO / "setup" / "sar_setup.py")],
                         capture_output=True, text=True, timeout=600)
    assert out.returncode == 0, out.stderr
    assert "nothing to do" in out.stdout.splitlines()[-1]


@pytest.mark.parametrize("command", [[], ["launch"], ["test"], ["bench"], ["world", "check"], ["docs"]])
def test_every_subcommand_has_help(command):
    # through ./sar itself: its shell part sources the catkin environment before the Python CLI
    out = subprocess.run([str(REPO / "sar"), *command, "--help"], cwd=REPO,
                         capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    assert "usage: sar" in out.stdout


def test_setup_help():
    out = subprocess.run(["/usr/bin/python3", str(REPO / "setup" / "sar_setup.py"), "--help"],
                         capture_output=True, text=True)
    assert out.returncode == 0 and "Idempotent" in out.stdout


def test_localhost_that_does_not_resolve_gets_its_hosts_entry(tmp_path, monkeypatch):
    """A minimal system without /etc/hosts: roslaunch cannot resolve "localhost" nor the host's
    name; set-up adds Debian's entries for the names that do not resolve (as root), names the fix
    otherwise, and leaves a resolving system alone."""
    import socket

    hosts = tmp_path / "hosts"
    hosts.write_text("10.0.0.5 somewhere")
    real = socket.getaddrinfo
    monkeypatch.setattr(socket, "gethostname", lambda: "localhost")
    assert sar_setup.ensure_localhost(hosts) is False          # this machine resolves localhost
    assert hosts.read_text() == "10.0.0.5 somewhere"

    unresolved = {"localhost", "rig7"}

    def getaddrinfo(name, *a, **k):
        if name in unresolved:
            raise socket.gaierror(-2, "Name or service not known")
        return real(name, *a, **k)
    monkeypatch.setattr(socket, "getaddrinfo", getaddrinfo)
    monkeypatch.setattr(socket, "gethostname", lambda: "rig7")
    monkeypatch.setattr(os, "geteuid", lambda: 0)
    assert sar_setup.ensure_localhost(hosts) is True
    lines = [ln.split() for ln in hosts.read_text().splitlines()]
    assert lines[0] == ["10.0.0.5", "somewhere"]
    assert ["127.0.0.1", "localhost"] in lines and ["127.0.1.1", "rig7"] in lines
    unresolved.discard("localhost")                   # only the host name missing: only its line
    hosts2 = tmp_path / "hosts2"
    assert sar_setup.ensure_localhost(hosts2) is True
    assert hosts2.read_text().split() == ["127.0.1.1", "rig7"]
    monkeypatch.setattr(os, "geteuid", lambda: 1000)
    with pytest.raises(sar_setup.SetupError) as err:
        sar_setup.ensure_localhost(tmp_path / "absent")
    assert "127.0.1.1 rig7" in str(err.value)


def test_package_dir_links_the_repository_without_a_cycle(tmp_path, monkeypatch):
    """catkin_ws/src/sar/ holds a link per top-level entry, not catkin_ws/, runs/ or hidden ones
    (a link to the repository itself made roslib's resource search walk it 40 levels deep)."""
    for d in ("cpp_nodes", "py_nodes", "runs", ".venv", "catkin_ws/src"):
        (tmp_path / d).mkdir(parents=True)
    (tmp_path / "package.xml").write_text("<package/>\n")
    pkg = tmp_path / "catkin_ws" / "src" / "sar"
    pkg.symlink_to(os.path.join("..", ".."))               # the old layout: a cycle
    monkeypatch.setattr(sar_setup, "REPO", tmp_path)
    monkeypatch.setattr(sar_setup, "PACKAGE_DIR", pkg)
    assert sar_setup.ensure_package_dir()
    assert not pkg.is_symlink() and sorted(p.name for p in pkg.iterdir()) == ["cpp_nodes", "package.xml",
                                                                               "py_nodes"]
    assert (pkg / "package.xml").read_text() == "<package/>\n"
    assert not sar_setup.ensure_package_dir()              # up to date: nothing changed
    (tmp_path / "py_nodes").rmdir()
    (tmp_path / "sim").mkdir()
    assert sar_setup.ensure_package_dir()
    assert sorted(p.name for p in pkg.iterdir()) == ["cpp_nodes", "package.xml", "sim"]
    walked = [d for d, _, _ in os.walk(pkg, followlinks=True)]
    assert len(walked) == 3                                # the folder and its two folders, once
    (pkg / "stray.txt").write_text("")
    with pytest.raises(sar_setup.SetupError, match="not a link"):
        sar_setup.ensure_package_dir()
