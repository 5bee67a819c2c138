"""static_tf: publishes fixed sensor mounts (base_link -> laser, camera) once on /tf_static (latched),
as tf2_ros' static_transform_publisher does; used by the hardware profiles, where no simulator
publishes them."""
import math

import rospy
from geometry_msgs.msg import TransformStamped
from tf2_msgs.msg import TFMessage

from sar_common.rosparams import read_node_params
from sar_common.simclock import init_node

SCHEMA = __file__.rsplit("/", 1)[0] + "/config/static_tf.yaml"


def quat_from_euler(yaw: float, pitch: float, roll: float) -> tuple[float, float, float, float]:
    """(x, y, z, w) of R = Rz(yaw) Ry(pitch) Rx(roll)."""
    cy, sy = math.cos(yaw / 2), math.sin(yaw / 2)
    cp, sp = math.cos(pitch / 2), math.sin(pitch / 2)
    cr, sr = math.cos(roll / 2), math.sin(roll / 2)
    return (sr * cp * cy - cr * sp * sy, cr * sp * cy + sr * cp * sy, cr * cp * sy - sr * sp * cy,
            cr * cp * cy + sr * sp * sy)


def transforms(frames: list) -> list[TransformStamped]:
    out = []
    for f in frames:
        if len(f) != 8:
            raise ValueError(f"frames entry {f!r}: expected [parent, child, x, y, z, yaw, pitch, roll]")
        t = TransformStamped()
        t.header.stamp = rospy.Time.now()
        t.header.frame_id, t.child_frame_id = str(f[0]), str(f[1])
        t.transform.translation.x, t.transform.translation.y, t.transform.translation.z = map(float, f[2:5])
        q = quat_from_euler(*map(float, f[5:8]))
        t.transform.rotation.x, t.transform.rotation.y, t.transform.rotation.z, t.transform.rotation.w = q
        out.append(t)
    return out


def main() -> None:
    init_node("static_tf")
    p = read_node_params(SCHEMA)
    pub = rospy.Publisher("/tf_static", TFMessage, queue_size=1, latch=True)
    pub.publish(TFMessage(transforms(p.frames)))
    rospy.loginfo(f"static_tf: {len(p.frames)} fixed frames on /tf_static")
    rospy.spin()


if __name__ == "__main__":
    main()
