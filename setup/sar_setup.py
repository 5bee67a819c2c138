"""`./sar setup`: installs and builds whatever is missing, and nothing else.

Three steps, each skipped when its stamp says it is up to date (and before them, "localhost" and
the host's own name made to resolve if they do not, which roslaunch needs):
  1. Debian packages listed in setup/debian-packages.txt (apt-get; `apt-get update` first when
     anything must be installed),
  2. the venv .venv (made with --system-site-packages so Debian's ROS stays visible) with the
     pinned PyPI extras of setup/requirements.txt,
  3. the catkin workspace catkin_ws/ (catkin_make), rebuilt when a source file changed. Its package
     `sar` is catkin_ws/src/sar/, a folder of links to the repository's top-level entries except
     catkin_ws/, runs/ and the hidden ones: a link to the repository itself made a cycle
     (catkin_ws/src/sar/catkin_ws/src/sar/...) that roslib's resource search (rostest, roslaunch,
     rosservice: os.walk with followlinks) walked 40 levels deep, runs/ included, each time.

Runs with Debian's /usr/bin/python3 and the standard library only: it must work before anything
else is installed. Exit status: 0 ready, 1 a step failed (the message says what and how to fix it).
"""
from __future__ import annotations

import argparse
import hashlib
import os
import shutil
import subprocess
import sys
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
DEB_LIST = REPO / "setup" / "debian-packages.txt"
REQUIREMENTS = REPO / "setup" / "requirements.txt"
# installed without their dependencies (those that matter are in requirements.txt): MAVProxy would
# pull numpy 2, OpenCV, matplotlib and VTK into the venv and hide Debian's numpy from ROS
REQUIREMENTS_NODEPS = REPO / "setup" / "requirements-nodeps.txt"
VENV = REPO / ".venv"
WS = REPO / "catkin_ws"
BUILD_STAMP = WS / ".sar-build-stamp"
VENV_STAMP = VENV / ".sar-requirements.sha256"
BUILD_LOCK = Path("/tmp/sar-build.lock")
SYSTEM_PYTHON = "/usr/bin/python3"
# What the catkin build depends on: a change in any of these files triggers catkin_make.
BUILD_INPUTS = ("CMakeLists.txt", "package.xml", "cpp_nodes", "catkin_ws/src/sar_msgs")
BUILD_SUFFIXES = {".cpp", ".cc", ".h", ".hpp", ".txt", ".xml", ".msg", ".srv", ".action", ".cmake"}


class SetupError(RuntimeError):
    """A step that cannot proceed; the message names what is missing and how to fix it."""


def say(msg: str) -> None:
    print(f"[setup] {msg}", flush=True)


# 1. Debian packages ---------------------------------------------------------------------------
def wanted_packages() -> list[str]:
    names = []
    for line in DEB_LIST.read_text().splitlines():
        line = line.split("#", 1)[0].strip()
        if line:
            names.append(line)
    return names


def missing_packages(names: list[str]) -> list[str]:
    if not shutil.which("dpkg-query"):
        raise SetupError("dpkg-query not found: sar's set-up needs Debian 12 (bookworm)")
    out = subprocess.run(["dpkg-query", "-W", "-f=${Package} ${db:Status-Abbrev}\n", *names],
                         capture_output=True, text=True).stdout
    installed = {ln.split()[0] for ln in out.splitlines() if len(ln.split()) > 1 and ln.split()[1] == "ii"}
    return [n for n in names if n not in installed]


def apt(args: list[str], what: str) -> None:
    env = dict(os.environ, DEBIAN_FRONTEND="noninteractive")
    log = REPO / "runs" / "setup" / "apt.log"
    log.parent.mkdir(parents=True, exist_ok=True)
    with open(log, "a") as f:
        f.write(f"\n$ apt-get {' '.join(args)}\n")
        f.flush()
        proc = subprocess.Popen(["apt-get", *args], stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                                text=True, env=env)
        last = time.monotonic()
        tail: list[str] = []
        for line in proc.stdout:
            f.write(line)
            tail = (tail + [line.rstrip()])[-15:]
            if time.monotonic() - last > 10 or line.startswith(("Setting up", "Unpacking")) and \
                    time.monotonic() - last > 3:
                say(f"  {what}: {line.strip()[:100]}")
                last = time.monotonic()
        rc = proc.wait()
    if rc != 0:
        hint = "\n    ".join(tail)
        raise SetupError(f"apt-get {args[0]} failed (exit {rc}); full log: {log}\n    {hint}\n"
                         "  Check that Debian's package registry is reachable, then run `./sar setup` again.")


def ensure_debian_packages() -> bool:
    names = wanted_packages()
    missing = missing_packages(names)
    if not missing:
        return False
    if os.geteuid() != 0:
        raise SetupError(f"{len(missing)} Debian package(s) missing: {' '.join(missing)}\n"
                         "  Install them as root:  sudo apt-get update && sudo apt-get install -y "
                         f"--no-install-recommends {' '.join(missing)}\n  or run `sudo ./sar setup`.")
    say(f"installing {len(missing)} Debian package(s): {' '.join(missing[:8])}"
        f"{' …' if len(missing) > 8 else ''}")
    apt(["update"], "apt-get update")
    apt(["install", "-y", "--no-install-recommends", *missing], "apt-get install")
    still = missing_packages(names)
    if still:
        raise SetupError(f"still missing after apt-get install: {' '.join(still)}")
    return True


# 2. venv -------------------------------------------------------------------------------------
def sha256(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def ensure_venv() -> bool:
    want = sha256(REQUIREMENTS) + sha256(REQUIREMENTS_NODEPS)
    python = VENV / "bin" / "python"
    if python.exists() and VENV_STAMP.exists() and VENV_STAMP.read_text().strip() == want:
        return False
    if not python.exists():
        say(f"creating the venv {VENV} (--system-site-packages)")
        rc = subprocess.run([SYSTEM_PYTHON, "-m", "venv", "--system-site-packages", str(VENV)]).returncode
        if rc != 0:
            raise SetupError("could not create the venv: is python3-venv installed? "
                             "(apt-get install python3-venv)")
    say("installing the PyPI extras of setup/requirements.txt into the venv")
    rc = subprocess.run([str(python), "-m", "pip", "install", "--disable-pip-version-check",
                         "--progress-bar", "off", "-q", "-r", str(REQUIREMENTS)]).returncode
    if rc != 0:
        raise SetupError("pip install -r setup/requirements.txt failed: check that PyPI is reachable, "
                         "then run `./sar setup` again")
    rc = subprocess.run([str(python), "-m", "pip", "install", "--disable-pip-version-check",
                         "--progress-bar", "off", "-q", "--no-deps", "-r",
                         str(REQUIREMENTS_NODEPS)]).returncode
    if rc != 0:
        raise SetupError("pip install --no-deps -r setup/requirements-nodeps.txt failed: check that PyPI is "
                         "reachable, then run `./sar setup` again")
    VENV_STAMP.write_text(want + "\n")
    return True


# 3. catkin workspace ---------------------------------------------------------------------------
def build_fingerprint() -> str:
    h = hashlib.sha256()
    for top in BUILD_INPUTS:
        root = REPO / top
        paths = [root] if root.is_file() else sorted(p for p in root.rglob("*") if p.is_file())
        for p in paths:
            if p.suffix in BUILD_SUFFIXES or p.name in ("CMakeLists.txt", "package.xml"):
                st = p.stat()
                h.update(f"{p.relative_to(REPO)} {st.st_size} {st.st_mtime_ns}\n".encode())
    return h.hexdigest()


def catkin_make(extra: list[str] | None = None, what: str = "catkin_make") -> None:
    log = REPO / "runs" / "setup" / "catkin_make.log"
    log.parent.mkdir(parents=True, exist_ok=True)
    cmd = ["catkin_make", "-C", str(WS), f"-DPYTHON_EXECUTABLE={SYSTEM_PYTHON}", "-DCMAKE_BUILD_TYPE=Release",
           f"-j{min(os.cpu_count() or 2, 4)}", *(extra or [])]
    # Debian's python, not whatever python3 comes first on PATH: catkin's tools need it.
    env = dict(os.environ, PATH="/usr/bin:/bin:/usr/sbin:/sbin")
    with open(log, "w") as f, open(BUILD_LOCK, "w") as lock:
        import fcntl

        fcntl.flock(lock, fcntl.LOCK_EX)
        proc = subprocess.Popen(cmd, cwd=WS, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                                text=True, env=env)
        last_pct, tail = -1, []
        for line in proc.stdout:
            f.write(line)
            tail = (tail + [line.rstrip()])[-25:]
            if line.startswith("[") and "%]" in line[:7]:
                pct = int(line[1:4].strip() or 0)
                if pct >= last_pct + 10:
                    say(f"  {what}: {pct}%")
                    last_pct = pct
        rc = proc.wait()
    if rc != 0:
        errors = [ln for ln in tail if "error" in ln.lower()] or tail
        raise SetupError(f"{what} failed (exit {rc}); full log: {log}\n    " + "\n    ".join(errors[-15:]))


PACKAGE_DIR = WS / "src" / "sar"
NOT_IN_PACKAGE = {"catkin_ws", "runs"}


def ensure_package_dir() -> bool:
    """catkin_ws/src/sar/: one relative link per top-level entry of the repository (not catkin_ws/,
    runs/, hidden entries); stale links removed, a link to the repository itself replaced."""
    changed = False
    if PACKAGE_DIR.is_symlink():
        PACKAGE_DIR.unlink()
        changed = True
    PACKAGE_DIR.mkdir(parents=True, exist_ok=True)
    wanted = {e.name for e in REPO.iterdir() if not e.name.startswith(".") and e.name not in NOT_IN_PACKAGE}
    for link in PACKAGE_DIR.iterdir():
        if link.name not in wanted:
            if not link.is_symlink():
                raise SetupError(f"{link} is not a link: {PACKAGE_DIR} holds only links into the repository "
                                 f"(move it out, then run `./sar setup` again)")
            link.unlink()
            changed = True
    for name in sorted(wanted):
        link, target = PACKAGE_DIR / name, Path("..", "..", "..", name)
        if link.is_symlink() and Path(os.readlink(link)) == target:
            continue
        if link.is_symlink():
            link.unlink()
        link.symlink_to(target)
        changed = True
    return changed


def ensure_build(force: bool = False) -> bool:
    ensure_package_dir()
    want = build_fingerprint()
    devel_ok = (WS / "devel" / "setup.bash").exists()
    if devel_ok and not force and BUILD_STAMP.exists() and BUILD_STAMP.read_text().strip() == want:
        return False
    say("building the catkin workspace (catkin_make)")
    catkin_make()
    BUILD_STAMP.write_text(want + "\n")
    return True


HOSTS = Path("/etc/hosts")


def ensure_localhost(hosts: Path = HOSTS) -> bool:
    """roslaunch (and so rostest) resolves "localhost" for its local machine and the host's own
    name for its server's URI; a minimal system (a debootstrap minbase chroot, some containers)
    may have no /etc/hosts, and then neither resolves. Adds the entries a Debian installation
    writes (127.0.0.1 localhost, 127.0.1.1 HOSTNAME) for the names that do not resolve."""
    import socket

    def resolves(name: str) -> bool:
        try:
            socket.getaddrinfo(name, 0)
            return True
        except (socket.gaierror, UnicodeError):
            return False

    host = socket.gethostname()
    missing, lines = [], []
    if not resolves("localhost"):
        missing.append("localhost")
        lines += ["127.0.0.1\tlocalhost", "::1\tlocalhost ip6-localhost ip6-loopback"]
    if host and host != "localhost" and not resolves(host):
        missing.append(host)
        lines.append(f"127.0.1.1\t{host}")
    if not lines:
        return False
    names = " and ".join(f'"{n}"' for n in missing)
    if os.geteuid() != 0:
        fix = "; ".join(ln.replace("\t", " ") for ln in lines)
        raise SetupError(f"{names} not resolved (roslaunch needs it): add {fix} to {hosts} as root")
    say(f"{names} not resolved: adding {len(lines)} line(s) to {hosts}")
    old = hosts.read_text() if hosts.exists() else ""
    sep = "" if not old or old.endswith("\n") else "\n"
    hosts.write_text(old + sep + "\n".join(lines) + "\n")
    return True


def run(force_build: bool = False, quiet_if_ready: bool = False) -> int:
    t0 = time.monotonic()
    try:
        did = [ensure_localhost(), ensure_debian_packages(), ensure_venv(), ensure_build(force_build)]
    except SetupError as err:
        print(f"[setup] error: {err}", file=sys.stderr, flush=True)
        return 1
    dt = time.monotonic() - t0
    if any(did):
        say(f"ready ({dt:.1f} s)")
    elif not quiet_if_ready:
        say(f"nothing to do: packages, venv and build are up to date ({dt:.1f} s)")
    return 0


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="sar setup", description=(
        "Install the Debian packages, create the venv and build the catkin workspace: whatever is "
        "missing. Idempotent: with nothing to do it finishes in seconds and says so."))
    ap.add_argument("--rebuild", action="store_true", help="run catkin_make even if nothing changed")
    ap.add_argument("--quiet-if-ready", action="store_true", help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    return run(force_build=args.rebuild, quiet_if_ready=args.quiet_if_ready)


if __name__ == "__main__":
    sys.exit(main())
