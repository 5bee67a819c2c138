"""qualisys_bridge: streams 6D bodies from a QTM host (the simulator's QTM server or a real QTM;
only the address differs) with the official qtm-rt SDK and publishes every frame as
sar_msgs/MocapFrame. Reconnects when the link drops, and logs it. header.stamp is by default QTM's
capture time mapped onto the ROS clock (py_nodes/qualisys/clock_sync.py). With `split: true` it
also routes the bodies to the agents, as qualisys_data_split does (py_nodes/qualisys/split_ros.py,
its parameters in `split_params`): the launch profiles' way, one process and no 100 Hz hop."""
import logging

import genpy
import rospy
from geometry_msgs.msg import Point, Quaternion
from sar_msgs.msg import MocapBody, MocapFrame

from py_nodes.qualisys.client import ClientConfig, FrameSample, QtmStreamClient
from py_nodes.qualisys.clock_sync import ClockSync, ClockSyncConfig
from py_nodes.qualisys.split_ros import SplitOutput, split_params
from sar_common.ros_publish import StreamPublisher
from sar_common.rosparams import read_node_params
from sar_common.simclock import init_node

SCHEMA = __file__.rsplit("/", 1)[0] + "/config/qualisys_bridge.yaml"
_LOG = {logging.DEBUG: rospy.logdebug, logging.INFO: rospy.loginfo, logging.WARNING: rospy.logwarn,
        logging.ERROR: rospy.logerr}


def to_msg(frame: FrameSample, stamp: rospy.Time, frame_id: str) -> MocapFrame:
    msg = MocapFrame(frame_number=frame.frame_number, capture_timestamp_us=max(frame.timestamp_us, 0))
    msg.header.stamp = stamp
    msg.header.frame_id = frame_id
    for b in frame.bodies:
        x, y, z, w = b.orientation
        msg.bodies.append(MocapBody(name=b.name, tracked=b.tracked, position_mm=Point(*b.position_mm),
                                    orientation=Quaternion(x, y, z, w)))
    return msg


def main() -> None:
    init_node("qualisys_bridge")
    p = read_node_params(SCHEMA)
    try:
        if p.stream_rate_hz > 0 and p.sync_reset_jump_s <= 2.0 / p.stream_rate_hz:
            raise ValueError(f"sync_reset_jump_s ({p.sync_reset_jump_s:g} s) must exceed two frame periods "
                             f"of stream_rate_hz ({p.stream_rate_hz:g} Hz)")
        sync = ClockSync(ClockSyncConfig(window_s=p.sync_window_s, envelope_quantile=p.sync_envelope_quantile,
                                         reset_jump_s=p.sync_reset_jump_s,
                                         capture_latency_s=p.capture_latency_s))
        split = SplitOutput(split_params(p.split_params)) if p.split else None
    except ValueError as err:
        rospy.logfatal(f"bad parameters: {err}")
        raise SystemExit(2) from err
    pub = StreamPublisher(p.frame_topic, MocapFrame)   # 100 Hz: sar_common/ros_publish.py
    reported = [False]

    def on_frame(frame: FrameSample) -> None:
        received = rospy.Time.now()
        if received.is_zero():  # use_sim_time and no /clock yet: no ROS time to map onto
            return
        mapped = sync.update(frame.timestamp_us, received.to_nsec())
        if mapped.reset:
            rospy.logwarn(f"QTM clock: {mapped.reset}; the clock offset estimate starts over")
            reported[0] = False
        if not reported[0] and sync.samples >= 100:
            reported[0] = True
            rospy.loginfo(f"QTM clock: ROS time - QTM time = {mapped.offset_s:.6f} s")
        if p.stamp == "mapped":
            ns = max(mapped.stamp_ns, 0)
            stamp = rospy.Time(ns // 1_000_000_000, ns % 1_000_000_000)
        elif p.stamp == "capture":
            us = max(frame.timestamp_us, 0)
            stamp = genpy.Time(us // 1_000_000, (us % 1_000_000) * 1000)
        else:
            stamp = received
        if split is not None:
            split.publish(frame.bodies, stamp, frame.frame_number)
        if split is None or pub.get_num_connections():   # the frame itself only for a listener
            pub.publish(to_msg(frame, stamp, p.frame_id))

    config = ClientConfig(host=p.host, port=p.port, version=p.version, stream_rate_hz=p.stream_rate_hz,
                          connect_timeout_s=p.connect_timeout_s, reconnect_delay_s=p.reconnect_delay_s,
                          stall_timeout_s=p.stall_timeout_s)
    client = QtmStreamClient(config, on_frame, log=lambda level, text: _LOG.get(level, rospy.loginfo)(text))
    rospy.loginfo(f"qualisys_bridge: QTM at {p.host}:{p.port} -> {p.frame_topic}"
                  + (f", split: {split.describe()}" if split else ""))
    client.start()
    rospy.on_shutdown(client.stop)
    rospy.spin()


if __name__ == "__main__":
    main()
