"""MAVROS-style `fcu_url` → how to open the link with pymavlink (no rospy).

Forms (MAVROS' mavconn URL syntax, libmavconn/src/interface.cpp):

- `udp://[bind_host][:bind_port]@[remote_host][:remote_port]`: bind, and send to the remote at once
  (PX4 SITL and the simulated FC: `udp://:14540@127.0.0.1:14580`);
- `udpin://[host]:port`: bind and answer whoever sends (pymavlink's `udpin`);
- `udpout://host:port`: send to host:port from an ephemeral port;
- `tcp://host:port`: TCP client; `tcp-l://[host]:port`: TCP server;
- `serial:///dev/ttyACM0[:baud]` or `/dev/ttyACM0:921600`: a serial port (default 57600 baud).

An optional query `?ids=SYSID,COMPID` sets our own system and component id (as MAVROS).
"""
from __future__ import annotations

from dataclasses import dataclass
from urllib.parse import parse_qs

DEFAULT_BIND_HOST = "0.0.0.0"
DEFAULT_BIND_PORT = 14555          # MAVROS' defaults for udp://
DEFAULT_REMOTE_PORT = 14550
DEFAULT_BAUD = 57600


class FcuUrlError(ValueError):
    pass


@dataclass(frozen=True)
class FcuUrl:
    kind: str                      # udp | udpin | udpout | tcp | tcpin | serial
    device: str                    # pymavlink's connection string
    baud: int = DEFAULT_BAUD
    remote: tuple[str, int] | None = None   # udp: where to send before anyone spoke
    ids: tuple[int, int] | None = None


def _host_port(text: str, default_host: str, default_port: int | None, what: str) -> tuple[str, int]:
    host, sep, port = text.rpartition(":")
    if not sep:
        host, port = text, ""
    host = host or default_host
    if port == "":
        if default_port is None:
            raise FcuUrlError(f"{what}: a port is needed in {text!r}")
        return host, default_port
    try:
        p = int(port)
    except ValueError as err:
        raise FcuUrlError(f"{what}: port {port!r} is not a number") from err
    if not 0 <= p <= 65535:
        raise FcuUrlError(f"{what}: port {p} out of range")
    return host, p


def parse_fcu_url(url: str) -> FcuUrl:
    """Parses a MAVROS fcu_url; raises FcuUrlError with the reason."""
    url = url.strip()
    if not url:
        raise FcuUrlError("fcu_url is empty")
    ids = None
    if "?" in url:
        url, _, query = url.partition("?")
        q = parse_qs(query)
        if "ids" in q:
            try:
                sysid, compid = (int(v) for v in q["ids"][0].split(","))
            except ValueError as err:
                raise FcuUrlError(f"ids: expected SYSID,COMPID, got {q['ids'][0]!r}") from err
            ids = (sysid, compid)
    scheme, sep, rest = url.partition("://")
    if not sep:                                   # a bare device path: /dev/ttyACM0:921600
        scheme, rest = "serial", url
    scheme = scheme.lower()
    if scheme in ("serial", "serial-hwfc"):
        dev, sep, baud = rest.rpartition(":")
        if not sep or not baud.isdigit():
            dev, baud = rest, str(DEFAULT_BAUD)
        if not dev.startswith("/"):
            raise FcuUrlError(f"serial: expected a device path, got {dev!r}")
        return FcuUrl("serial", dev, int(baud), ids=ids)
    if scheme == "udp":
        local, at, remote = rest.partition("@")
        bind = _host_port(local, DEFAULT_BIND_HOST, DEFAULT_BIND_PORT, "udp bind")
        rem = _host_port(remote, "127.0.0.1", DEFAULT_REMOTE_PORT, "udp remote") if at and remote else None
        return FcuUrl("udp", f"udpin:{bind[0]}:{bind[1]}", remote=rem, ids=ids)
    if scheme == "udpin":
        host, port = _host_port(rest, DEFAULT_BIND_HOST, None, "udpin")
        return FcuUrl("udpin", f"udpin:{host}:{port}", ids=ids)
    if scheme == "udpout":
        host, port = _host_port(rest, "127.0.0.1", None, "udpout")
        return FcuUrl("udpout", f"udpout:{host}:{port}", remote=(host, port), ids=ids)
    if scheme == "tcp":
        host, port = _host_port(rest, "127.0.0.1", 5760, "tcp")
        return FcuUrl("tcp", f"tcp:{host}:{port}", ids=ids)
    if scheme == "tcp-l":
        host, port = _host_port(rest, DEFAULT_BIND_HOST, 5760, "tcp-l")
        return FcuUrl("tcpin", f"tcpin:{host}:{port}", ids=ids)
    raise FcuUrlError(f"unknown scheme {scheme!r} (udp, udpin, udpout, tcp, tcp-l, serial)")
