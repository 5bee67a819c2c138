"""Subscription without rospy's receive path, for the nodes' high-rate streams (`StreamSubscriber`)
and sim time (`sar_common.simclock.clock_stream`).

rospy receives each message through a generic path (its receive loop's buffers, the handshake's
checks, deserialisation into a queue, statistics, the subscriber's locks and callback dispatch):
~90 us of Python per message on the 2-core machine, on top of the ~80 us the wake-up itself costs
(an idle node receiving /clock at 130 Hz: 180 us a message through rospy, 87 us through this).
The mission's Python nodes receive ~1,200 such messages a sim second (/tf, motion capture, IMU and
odometry at 50-100 Hz). A `TopicStream` speaks TCPROS itself: it registers with the master as the
node's subscriber (rostopic and the master list it), connects to every publisher the master names
and follows the master's publisher updates, and per connection reads the length-prefixed messages
straight off the socket, one recv per arrival. A read that brings several messages hands on only
the newest `queue_size` (rospy's queue semantics: a backlog is dropped, not delivered late).

The messages are rospy's: `StreamSubscriber(topic, msg_class, callback)` deserialises each with
the generated class and calls `callback(msg)` on the connection's thread, as rospy.Subscriber does.
"""
from __future__ import annotations

import io
import socket
import struct
import threading
import time
import xmlrpc.client

_LENGTH = struct.Struct("<I")


class HandshakeRefused(OSError):
    """A publisher refused the connection or publishes another type: not tried again."""
_streams: dict[str, list[TopicStream]] = {}   # resolved topic -> this process's streams
_streams_lock = threading.Lock()
_hooked = False


def _hook_publisher_updates() -> None:
    """The master tells a node of a topic's new publisher list through the node's publisherUpdate
    (rospy's XML-RPC server, which hands it to its registration manager): pass it on to the
    streams of that topic as well."""
    global _hooked
    if _hooked:
        return
    from rospy.impl.registration import RegManager
    original = RegManager.publisher_update

    def publisher_update(self, resolved_name, uris):
        with _streams_lock:
            streams = list(_streams.get(resolved_name, ()))
        for s in streams:
            s.update(uris)
        return original(self, resolved_name, uris)
    RegManager.publisher_update = publisher_update
    _hooked = True


class TopicStream:
    """The TCPROS subscription of one topic, without a message class's work: `deliver(payloads)`
    gets each read's newest `queue_size` serialised messages (bytes) on the connection's thread."""

    def __init__(self, topic: str, msg_class, deliver, queue_size: int = 1, retry_s: float = 0.2):
        import rospy
        self.topic = rospy.names.resolve_name(topic)
        self.msg_class, self.deliver = msg_class, deliver
        self.queue_size, self.retry_s = max(1, int(queue_size)), retry_s
        self._uris: set[str] = set()
        self._socks: dict[str, socket.socket] = {}
        self._lock = threading.Lock()
        self._done = False
        self._warned: set[str] = set()
        _hook_publisher_updates()
        with _streams_lock:
            _streams.setdefault(self.topic, []).append(self)
        rospy.on_shutdown(self.unregister)
        threading.Thread(target=self._register, name=f"{self.topic} (register)", daemon=True).start()

    # the master and the publishers ----------------------------------------------------------
    @staticmethod
    def _ids() -> tuple[str, str]:
        import rospy
        import rospy.core
        return rospy.get_caller_id(), rospy.core.get_node_uri()

    @staticmethod
    def _master():
        import rosgraph
        import rospy.core
        return rospy.core.xmlrpcapi(rosgraph.get_master_uri())

    def _register(self) -> None:
        while not self._done:
            try:
                caller_id, node_uri = self._ids()
                code, msg, uris = self._master().registerSubscriber(caller_id, self.topic,
                                                                    self.msg_class._type, node_uri)
                if code == 1:
                    self.update(uris)
                    return
                self._warn_once(RuntimeError(msg))
            except Exception as err:   # noqa: BLE001 (the master not up yet: ask again)
                self._warn_once(err)
            time.sleep(self.retry_s)

    def unregister(self) -> None:
        self._done = True
        with _streams_lock:
            if self in _streams.get(self.topic, ()):
                _streams[self.topic].remove(self)
        with self._lock:
            self._uris.clear()
            socks = list(self._socks.values())
        for s in socks:
            try:
                s.shutdown(socket.SHUT_RDWR)
            except OSError:
                pass
        try:
            caller_id, node_uri = self._ids()
            self._master().unregisterSubscriber(caller_id, self.topic, node_uri)
        except Exception:   # noqa: BLE001 (the master may be gone at shutdown)
            pass

    def update(self, uris) -> None:
        """The topic's publishers are now `uris`: connects to the new ones; a connection to one
        that left ends with its socket."""
        new = set(uris)
        with self._lock:
            if self._done:
                return
            start = new - self._uris
            gone = [self._socks[u] for u in self._uris - new if u in self._socks]
            self._uris = new
        for s in gone:
            try:
                s.shutdown(socket.SHUT_RDWR)
            except OSError:
                pass
        for uri in start:
            threading.Thread(target=self._connection, args=(uri,), name=f"{self.topic} (stream)",
                             daemon=True).start()

    def _wanted(self, uri: str) -> bool:
        with self._lock:
            return not self._done and uri in self._uris

    def _connection(self, uri: str) -> None:
        """Connects to the publisher at `uri` and streams from it, again after a failure, as long
        as the master lists it."""
        while self._wanted(uri):
            try:
                got = self._connect(uri)
                if got is not None:
                    sock, pending = got
                    with self._lock:
                        self._socks[uri] = sock
                    try:
                        if self._wanted(uri):
                            self._stream(sock, pending)
                    finally:
                        with self._lock:
                            self._socks.pop(uri, None)
                        sock.close()
            except HandshakeRefused as err:   # another type: the same again at every try
                self._warn_once(err)
                return
            except Exception as err:   # noqa: BLE001 (a publisher going away: the master will say)
                self._warn_once(err)
            if self._wanted(uri):
                time.sleep(self.retry_s)

    def _connect(self, uri: str) -> tuple[socket.socket, bytes] | None:
        import rosgraph.network as net
        caller_id, _ = self._ids()
        code, _msg, proto = xmlrpc.client.ServerProxy(uri).requestTopic(caller_id, self.topic, [["TCPROS"]])
        if code != 1 or not proto or proto[0] != "TCPROS":
            return None
        sock = socket.create_connection((proto[1], int(proto[2])), timeout=5.0)
        try:
            sock.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
            md5 = self.msg_class._md5sum
            net.write_ros_handshake_header(sock, {"callerid": caller_id, "topic": self.topic, "md5sum": md5,
                                                  "type": self.msg_class._type, "tcp_nodelay": "1"})
            b = io.BytesIO()
            header = net.read_ros_handshake_header(sock, b, 65536)
            if "error" in header:
                raise HandshakeRefused(f"{uri}: {header['error']}")
            if header.get("md5sum", md5) not in (md5, "*"):
                raise HandshakeRefused(f"{uri}: publishes {header.get('type')} ({header.get('md5sum')}), "
                              f"not {self.msg_class._type} ({md5})")
            sock.settimeout(None)
            return sock, b.getvalue()
        except BaseException:
            sock.close()
            raise

    def _stream(self, sock: socket.socket, pending: bytes) -> None:
        buf = bytearray(pending)
        unpack, q = _LENGTH.unpack_from, self.queue_size
        while not self._done:
            payloads, pos, n = [], 0, len(buf)
            while n - pos >= 4:
                (length,) = unpack(buf, pos)
                end = pos + 4 + length
                if end > n:
                    break
                payloads.append(bytes(buf[pos + 4:end]))
                pos = end
            if pos:
                del buf[:pos]
            if payloads:
                self.deliver(payloads[-q:])
            data = sock.recv(65536)
            if not data:
                return
            buf += data

    def _warn_once(self, err: Exception) -> None:
        if isinstance(err, (ConnectionError, socket.timeout)) or self._done:
            return   # a publisher that went away or is not up yet
        text = f"{type(err).__name__}: {err}"
        if text not in self._warned:
            self._warned.add(text)
            import rospy
            again = ("not tried again" if isinstance(err, HandshakeRefused)
                     else f"trying again every {self.retry_s} s")
            rospy.logwarn(f"{self.topic}: {text}; {again}")


class StreamSubscriber(TopicStream):
    """rospy.Subscriber(topic, msg_class, callback, queue_size) for a high-rate stream: `callback(msg)`
    on the connection's thread, for each read's newest `queue_size` messages."""

    def __init__(self, topic: str, msg_class, callback, queue_size: int = 1):
        self.callback = callback
        super().__init__(topic, msg_class, self._deserialise, queue_size)

    def _deserialise(self, payloads: list[bytes]) -> None:
        for data in payloads:
            msg = self.msg_class()
            msg.deserialize(data)
            self.callback(msg)


class StreamTransformListener:
    """tf2_ros.TransformListener(buffer) with /tf through a StreamSubscriber (/tf_static, latched
    and rare, through rospy)."""

    def __init__(self, buffer, queue_size: int = 100):
        import rospy
        from tf2_msgs.msg import TFMessage
        self.buffer = buffer
        self.tf = StreamSubscriber("/tf", TFMessage, self._on_tf, queue_size=queue_size)
        self.tf_static = rospy.Subscriber("/tf_static", TFMessage, self._on_tf_static, queue_size=100)

    def _on_tf(self, msg) -> None:
        for t in msg.transforms:
            self.buffer.set_transform(t, "default_authority")

    def _on_tf_static(self, msg) -> None:
        for t in msg.transforms:
            self.buffer.set_transform_static(t, "default_authority")
