"""Test support only: stands in for the Rover's dp_tracker while the Rover tracks the persons (TR
§6.10: the UAV delivers to the Rover's estimate): publishes /rover1/dp_state from the simulator's
ground truth of every person, with seeded Gaussian position noise, at the camera's rate. Autonomy
never runs this; it reads ground truth.

    rover_dp_standin_node.py _colors:=blue,yellow _rate_hz:=15 _noise_m:=0.03 _seed:=1
"""
import random
import threading

import rospy
from nav_msgs.msg import Odometry
from sar_msgs.msg import DistressedPerson, DistressedPersonArray


def main() -> None:
    rospy.init_node("rover_dp_standin")
    colors = [c for c in str(rospy.get_param("~colors", "blue,yellow")).split(",") if c]
    rate_hz = float(rospy.get_param("~rate_hz", 15.0))
    noise = float(rospy.get_param("~noise_m", 0.03))
    rng = random.Random(int(rospy.get_param("~seed", 1)))
    truth, lock = {}, threading.Lock()

    def on_truth(color, msg):
        with lock:
            truth[color] = msg

    for c in colors:
        rospy.Subscriber(f"/sim/ground_truth/person_{c}", Odometry, lambda m, c=c: on_truth(c, m),
                         queue_size=5)
    pub = rospy.Publisher("/rover1/dp_state", DistressedPersonArray, queue_size=5)

    def tick(_event):
        out = DistressedPersonArray()
        out.header.stamp, out.header.frame_id = rospy.Time.now(), "map"
        with lock:
            items = list(truth.items())
        for color, m in items:
            d = DistressedPerson()
            d.header = out.header
            d.color, d.agent, d.visible = color, "rover1", True
            p, v = m.pose.pose.position, m.twist.twist.linear   # ground truth twist is in map
            # the estimate at the message's stamp, predicted from the truth's own stamp
            dt = (out.header.stamp - m.header.stamp).to_sec()
            d.position.x = p.x + v.x * dt + rng.gauss(0.0, noise)
            d.position.y = p.y + v.y * dt + rng.gauss(0.0, noise)
            d.velocity.x, d.velocity.y = v.x, v.y
            d.covariance[0] = d.covariance[6] = noise ** 2
            out.persons.append(d)
        pub.publish(out)

    rospy.Timer(rospy.Duration(1.0 / rate_hz), tick)
    rospy.spin()


if __name__ == "__main__":
    main()
