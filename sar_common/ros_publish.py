"""Publication without ever waiting for a subscriber: the simulator's sensor messages
(`FastPublisher`) and the nodes' high-rate streams (`StreamPublisher`).

rospy's `Publisher.publish` with `queue_size=None` writes each message with a blocking `sendall`
on the simulator's thread: a subscriber that stops reading (stopped, swapped out, debugging) fills
its socket buffers and then stalls the simulation. With a `queue_size`, each message costs a
wake-up of the connection's writer thread instead (measured as much as the rest of the
publication). `FastPublisher` does neither: it serialises a message once and writes it to every
subscriber's socket without blocking (MSG_DONTWAIT). What a full socket does not take is kept
(at most the rest of one message per subscriber, so the byte stream stays whole) and sent first
on the next write or `flush_pending()`; while a rest is waiting, that subscriber's new messages
are dropped (as with rospy's queue_size, a slow subscriber loses messages, never the simulator
its time; rospy's full queue drops its oldest, this drops the newest). Images are written from their pixel
buffer (`publish_image`): the serialised header and the bgr bytes go out in one `sendmsg`, with
no copy of the pixels.

Batches: `publish` only serialises and appends the message to the publisher's batch; `send()`
writes the whole batch to each subscriber in one `sendmsg`. Each write on a loopback socket is a
system call that also wakes the subscriber's reader (on another core: an inter-processor
interrupt, costly in a virtual machine), so a simulator that runs faster than real time sends the
messages of several of its steps at once (sim_node: `publish_batch_ms`), and the subscriber reads
them with one wake-up. The byte stream is the same as with one write per message.

Nodes: `StreamPublisher` is a FastPublisher that sends each message at once and may be called from
several threads (rospy runs each subscription's callbacks on a thread of its own). A queued rospy
publisher wakes one writer thread per subscriber for every message: /tf at 50 Hz to the mission's
~15 TF listeners is 750 thread wake-ups a sim second in the publishing node. Measured
(2026-12-24, a TFMessage at 100 Hz to 10 subscribers): 9.6 % of a core queued, 3.6 % here. For
continuous streams only: a rest a full socket did not take goes out with the next message.
"""
from __future__ import annotations

import errno
import socket
import struct
import threading
import warnings
from io import BytesIO

import rospy
from rospy.msg import serialize_message

_DONTWAIT = socket.MSG_DONTWAIT
_U32 = struct.Struct("<I")


class _Writer:
    """One subscriber connection: the rest of a message its socket did not take yet."""

    __slots__ = ("conn", "rest", "dropped")

    def __init__(self, conn):
        self.conn = conn
        self.rest: bytes | None = None
        self.dropped = 0
        try:   # every write is whole messages: Nagle's algorithm would only hold the next one back
            conn.socket.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
        except (OSError, AttributeError):
            pass

    def _send(self, parts) -> int:
        try:
            return self.conn.socket.sendmsg(parts, (), _DONTWAIT)
        except (BlockingIOError, InterruptedError):
            return 0

    def flush(self) -> bool:
        """Sends what is left of the last message; True if nothing is left."""
        if self.rest is None:
            return True
        n = self._send([self.rest])
        self.rest = self.rest[n:] if n < len(self.rest) else None
        return self.rest is None

    def write(self, parts: list, size: int) -> None:
        """Writes one message (the buffers `parts`, `size` bytes in all) or drops it."""
        if not self.flush():
            self.dropped += 1
            return
        n = self._send(parts)
        if n == 0:
            self.dropped += 1
            return
        if n < size:   # keep the rest: the subscriber's stream must stay a sequence of whole messages
            self.rest = b"".join(bytes(p) for p in parts)[n:]
        conn = self.conn
        conn.stat_bytes += size
        conn.stat_num_msg += 1


class FastPublisher:
    """A rospy publisher (`queue_size=None`) whose messages are written by the simulator's
    thread without blocking (module docstring). Not for latched topics."""

    def __init__(self, topic: str, msg_type):
        with warnings.catch_warnings():   # rospy warns that queue_size None publishes synchronously:
            warnings.simplefilter("ignore", SyntaxWarning)   # these writes never block (above)
            self.pub = rospy.Publisher(topic, msg_type, queue_size=None)
        self.impl = self.pub.impl
        self._writers: dict[int, _Writer] = {}   # by id of the connection (each kept alive here)
        self._conns: list | None = None
        self._list: list[_Writer] = []
        self._buff = BytesIO()
        self._seq = 0
        self._parts: list = []   # the batch: serialised messages (and image pixel buffers) not sent yet
        self._size = 0
        self.waiting = False   # some subscriber has the rest of a message waiting (flush_pending)

    @property
    def dropped(self) -> int:
        """Messages dropped so far for subscribers whose socket was full."""
        return sum(w.dropped for w in self._writers.values())

    def _connections(self) -> list[_Writer]:
        conns = self.impl.connections   # replaced (not mutated) by rospy when a subscriber comes or goes
        if conns is not self._conns:
            writers = self._writers
            self._writers = {id(c): writers.get(id(c)) or _Writer(c) for c in conns}
            self._conns = conns
            self._list = list(self._writers.values())
        return self._list

    def _serialise(self, msg) -> bytes | None:
        """The message as it goes on the wire, None without subscribers."""
        if not self._connections():
            return None
        b = self._buff
        b.seek(0)
        b.truncate(0)
        self._seq += 1
        serialize_message(b, self._seq, msg)
        return b.getvalue()

    def publish(self, msg) -> None:
        data = self._serialise(msg)
        if data is not None:
            self._parts.append(data)
            self._size += len(data)

    def publish_image(self, msg, pixels) -> None:
        """An Image whose `data` is empty, sent with `pixels` (a C-contiguous buffer, e.g. the bgr
        array) as its data: the same bytes on the wire as `publish` of the full message."""
        msg.data = b""
        data = self._serialise(msg)   # length, ..., step, len(data) = 0
        if data is None:
            return
        head = bytearray(data)
        view = memoryview(pixels).cast("B")
        n = len(view)
        _U32.pack_into(head, 0, len(head) - 4 + n)   # the message's length
        _U32.pack_into(head, len(head) - 4, n)       # the data's length
        self._parts += (head, view)   # the view keeps `pixels` alive until sent
        self._size += len(head) + n

    @property
    def batched(self) -> bool:
        """Some message waits in the batch for `send()`."""
        return bool(self._parts)

    def send(self) -> None:
        """Writes the batch (every message published since the last send) to each subscriber."""
        if not self._parts:
            return
        parts, size = self._parts, self._size
        self._parts, self._size = [], 0
        writers = self._connections()
        if writers:
            self._write(writers, parts, size)

    def _write(self, writers: list[_Writer], parts: list, size: int) -> None:
        waiting = False
        for w in writers:
            try:
                w.write(parts, size)
            except OSError as err:   # the subscriber went away: rospy's own handling
                if err.errno not in (errno.EPIPE, errno.ECONNRESET, errno.EBADF, errno.ENOTCONN):
                    rospy.logwarn_throttle(10.0, f"{self.impl.resolved_name}: {err}")
                self._drop(w)
            except AttributeError:   # closed meanwhile (socket None)
                self._drop(w)
            waiting = waiting or w.rest is not None
        self.waiting = waiting

    def _drop(self, w: _Writer) -> None:
        self._writers.pop(id(w.conn), None)
        self._list = [x for x in self._list if x is not w]
        try:
            self.impl.remove_connection(w.conn)
            w.conn.close()
        except Exception:  # noqa: BLE001 - already closed by rospy
            pass

    def flush_pending(self) -> bool:
        """Tries to send every subscriber's waiting rest; True if none is left."""
        done = True
        for w in list(self._writers.values()):
            if w.rest is not None:
                try:
                    done = w.flush() and done
                except OSError:
                    self._drop(w)
        self.waiting = not done
        return done

    def get_num_connections(self) -> int:
        return self.pub.get_num_connections()


class StreamPublisher:
    """`rospy.Publisher`'s `publish` for a node's continuous high-rate stream (module docstring):
    serialised once, written to every subscriber without blocking, from any thread."""

    def __init__(self, topic: str, msg_type):
        self._fast = FastPublisher(topic, msg_type)
        self._lock = threading.Lock()

    def publish(self, msg) -> None:
        with self._lock:   # a rest a full socket did not take goes out first with the next message
            self._fast.publish(msg)
            self._fast.send()

    def get_num_connections(self) -> int:
        return self._fast.get_num_connections()

    @property
    def dropped(self) -> int:
        return self._fast.dropped
