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

On demand (`poll_s`): a stream that is only read when its newest state is wanted — /tf into a
tf2 buffer that a node looks up at 1-10 Hz while the transforms arrive at ~80 Hz — need not wake
for every message. The kernel keeps the bytes in the socket; `drain()` reads what is there and
hands it on, on the caller's thread, and each connection's thread does so every `poll_s` so the
socket never fills. `StreamTransformListener` drains before every lookup of its buffer: a lookup
sees what it would have seen with a wake-up per message.
"""
from __future__ import annotations

import io
import socket
import struct
import threading
import time
import xmlrpc.client

_LENGTH = struct.Struct("<I")
ON_DEMAND_POLL_S = 0.2   # [s of wall time] an on-demand stream's own reads: its socket never fills
_DONTWAIT = socket.MSG_DONTWAIT


class HandshakeRefused(OSError):
    """A publisher refused the connection or publishes another type: not tried again."""


class _Conn:
    """One publisher's connection: its socket and the bytes read that do not make a message yet."""

    __slots__ = ("sock", "buf", "lock")

    def __init__(self, sock: socket.socket, pending: bytes):
        self.sock, self.buf, self.lock = sock, bytearray(pending), threading.Lock()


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
    gets each read's newest `queue_size` serialised messages (bytes) on the connection's thread, or
    with `poll_s` on demand: on `drain()`'s caller's thread, and every `poll_s` on the
    connection's."""

    def __init__(self, topic: str, msg_class, deliver, queue_size: int = 1, retry_s: float = 0.2,
                 poll_s: float | None = None):
        import rospy
        self.topic = rospy.names.resolve_name(topic)
        self.msg_class, self.deliver = msg_class, deliver
        self.queue_size, self.retry_s = max(1, int(queue_size)), retry_s
        self.poll_s = poll_s
        self._uris: set[str] = set()
        self._conns: dict[str, _Conn] = {}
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
            socks = [c.sock for c in self._conns.values()]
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
            gone = [self._conns[u].sock for u in self._uris - new if u in self._conns]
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
                    conn = _Conn(*got)
                    with self._lock:
                        self._conns[uri] = conn
                    try:
                        if self._wanted(uri):
                            (self._stream if self.poll_s is None else self._poll)(conn)
                    finally:
                        with self._lock:
                            self._conns.pop(uri, None)
                        conn.sock.close()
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

    def _deliver_whole(self, buf: bytearray) -> None:
        """Hands on the newest `queue_size` of the whole messages at the start of `buf`, and
        leaves the rest there."""
        payloads, pos, n, unpack = [], 0, len(buf), _LENGTH.unpack_from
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
            self.deliver(payloads[-self.queue_size:])

    def _stream(self, conn: _Conn) -> None:
        """Reads as the bytes arrive."""
        while not self._done:
            self._deliver_whole(conn.buf)
            data = conn.sock.recv(65536)
            if not data:
                return
            conn.buf += data

    def _read_available(self, conn: _Conn) -> bool:
        """Reads what the socket holds and hands it on; False when the publisher closed it."""
        with conn.lock:
            while True:
                try:
                    data = conn.sock.recv(65536, _DONTWAIT)
                except BlockingIOError:
                    break
                if not data:
                    return False
                conn.buf += data
            self._deliver_whole(conn.buf)
        return True

    def _poll(self, conn: _Conn) -> None:
        """On demand: reads every `poll_s` (and on `drain()`) what has arrived."""
        while not self._done and self._read_available(conn):
            time.sleep(self.poll_s)

    def drain(self) -> None:
        """Hands on, on this thread, what the publishers have sent and was not handed on yet (a
        stream read on demand; one read as the bytes arrive has nothing waiting)."""
        if self.poll_s is None:
            return
        with self._lock:
            conns = list(self._conns.values())
        for conn in conns:
            try:
                self._read_available(conn)
            except OSError:   # the connection's own thread sees it too, and reconnects
                pass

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
    on the connection's thread, for each read's newest `queue_size` messages (with `poll_s`, on
    demand: TopicStream)."""

    def __init__(self, topic: str, msg_class, callback, queue_size: int = 1, poll_s: float | None = None):
        self.callback = callback
        super().__init__(topic, msg_class, self._deserialise, queue_size, poll_s=poll_s)

    def _deserialise(self, payloads: list[bytes]) -> None:
        for data in payloads:
            msg = self.msg_class()
            msg.deserialize(data)
            self.callback(msg)


# tf2_ros.Buffer answers every lookup and wait through these BufferCore methods
_BUFFER_QUERIES = ("can_transform_core", "can_transform_full_core",
                   "lookup_transform_core", "lookup_transform_full_core")


class StreamTransformListener:
    """tf2_ros.TransformListener(buffer) with /tf through a StreamSubscriber read on demand: each
    of the buffer's lookups (also each poll of a lookup that waits) first takes in what has
    arrived, and every `poll_s` the stream's threads do. /tf_static, latched and rare, through
    rospy."""

    def __init__(self, buffer, queue_size: int = 1000, poll_s: float = ON_DEMAND_POLL_S):
        import rospy
        from tf2_msgs.msg import TFMessage
        self.buffer = buffer
        self.tf = StreamSubscriber("/tf", TFMessage, self._on_tf, queue_size=queue_size, poll_s=poll_s)
        self.tf_static = rospy.Subscriber("/tf_static", TFMessage, self._on_tf_static, queue_size=100)
        drain = self.tf.drain
        for name in _BUFFER_QUERIES:
            query = getattr(buffer, name)

            def fresh(*args, _query=query, **kwargs):
                drain()
                return _query(*args, **kwargs)
            setattr(buffer, name, fresh)

    def _on_tf(self, msg) -> None:
        for t in msg.transforms:
            self.buffer.set_transform(t, "default_authority")

    def _on_tf_static(self, msg) -> None:
        for t in msg.transforms:
            self.buffer.set_transform_static(t, "default_authority")
