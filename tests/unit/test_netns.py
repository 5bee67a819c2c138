"""tests/support/netns.py itself: the lossy namespace drops UDP sent inside it, sockets opened by
`sockets_in` live in the namespace (not in the test process's), and `exempt` lets a relay's own
hop through. A namespace losing 100 % makes every check certain; skips without root, ip, nft."""
import socket

import pytest

from tests.support import netns


def _udp_pair():
    socks = [socket.socket(socket.AF_INET, socket.SOCK_DGRAM) for _ in range(3)]
    for s in socks:
        s.bind(("127.0.0.1", 0))
    return socks


def _arrives(src, dst) -> bool:
    dst.settimeout(0.3)
    src.sendto(b"x", dst.getsockname())
    try:
        return dst.recv(16) == b"x"
    except TimeoutError:
        return False


def test_sockets_in_the_namespace_lose_what_they_send_unless_exempt():
    with netns.lossy_netns(100) as ns:
        a, b, sink = netns.sockets_in(ns, _udp_pair)
        try:
            assert not _arrives(a, sink) and not _arrives(b, sink)
            dropped = netns.dropped(ns)
            assert dropped >= 2
            netns.exempt(ns, [a.getsockname()[1]])
            assert _arrives(a, sink)
            assert not _arrives(b, sink)
            assert netns.dropped(ns) == dropped + 1
            # the namespace has its own loopback: a socket of the test process's is not reached
            host = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
            host.bind(("127.0.0.1", 0))
            assert not _arrives(a, host)
            host.close()
        finally:
            for s in (a, b, sink):
                s.close()


def test_an_error_in_the_namespace_thread_reaches_the_caller():
    with netns.lossy_netns(5) as ns:
        with pytest.raises(ZeroDivisionError):
            netns.sockets_in(ns, lambda: 1 / 0)
