"""Hardware building blocks of the hw_base, hw_rover and hw_uav profiles: the same autonomy as the
simulated mission, with device drivers (given as commands) in place of the simulator. Each device
is a swap point with a topic contract, checked by its readiness (the launch fails with the
device's name when its topic never appears); README "Hardware" lists them."""
import shlex

from launch_py.model import Arg, Node, ProfileError, topic

# The mounts the simulator uses (sim/config/sim.yaml, sim/rover.py); measure them on the robot.
ROVER_FRAMES = ("rover1/base_link rover1/laser 0.0 0.0 0.18 0 0 0; "
                "rover1/base_link rover1/camera 0.12 0.0 0.12 0 0.1745 0")
UAV_FRAMES = "uav1/base_link uav1/camera 0.0 0.0 -0.05 0 1.5708 0"

DEVICE_ARGS = {
    "lidar_cmd": Arg("lidar_cmd", "rplidarNode _serial_port:=/dev/ttyUSB0 _frame_id:=rover1/laser "
                     "scan:=/rover1/scan",
                     "the Rover's LIDAR driver (TR 5.1: RPLIDAR A2, rplidar_ros); must publish "
                     "sensor_msgs/LaserScan on /rover1/scan in frame rover1/laser"),
    "rover_camera_cmd": Arg("rover_camera_cmd", "cv_camera_node _device_id:=0 _frame_id:=rover1/camera "
                            "_image_width:=320 _image_height:=240 _rate:=15 __ns:=/rover1/camera",
                            "the Rover's camera driver (RPi camera); must publish /rover1/camera/image_raw "
                            "(sensor_msgs/Image, rgb8/bgr8) and /rover1/camera/camera_info (calibrated)"),
    "arduino_cmd": Arg("arduino_cmd",
                       "rosrun rosserial_python serial_node.py _port:=/dev/ttyACM0 _baud:=115200",
                       "the link to the Rover's Arduino (tracks, encoders, IMU); must subscribe "
                       "/rover1/motor_cmd (std_msgs/Float64MultiArray [left, right] in [-1, 1]) and publish "
                       "/rover1/wheel_odom (nav_msgs/Odometry rover1/odom -> rover1/base_link, twist with "
                       "covariance) and /rover1/imu (sensor_msgs/Imu, gyro z with covariance)"),
    "uav_camera_cmd": Arg("uav_camera_cmd", "cv_camera_node _device_id:=0 _frame_id:=uav1/camera "
                          "_image_width:=320 _image_height:=240 _rate:=15 __ns:=/uav1/camera",
                          "the UAV's downward camera driver; must publish /uav1/camera/image_raw and "
                          "/uav1/camera/camera_info"),
    "rover_frames": Arg("rover_frames", ROVER_FRAMES, "the Rover's sensor mounts, 'parent child x y z yaw "
                        "pitch roll' separated by ';' [m, rad], published on /tf_static"),
    "uav_frames": Arg("uav_frames", UAV_FRAMES, "the UAV's camera mount, as rover_frames"),
}


def frames(text: str, name: str) -> list:
    out = []
    for part in filter(None, (p.strip() for p in text.split(";"))):
        f = part.split()
        try:
            out.append(f[:2] + [float(v) for v in f[2:]])
        except ValueError as err:
            raise ProfileError(f"argument {name}: {part!r}: {err}") from err
        if len(f) != 8:
            raise ProfileError(f"argument {name}: {part!r} is not 'parent child x y z yaw pitch roll'")
    return out


def device(name: str, cmd_text: str, machine: str, ready_topics: list[str], timeout_s: float = 30.0) -> Node:
    """A device driver run as a command (not started by name: a program of its own package); ready
    when the topics of its contract are advertised."""
    argv = shlex.split(cmd_text)
    if not argv:
        raise ProfileError(f"device {name}: empty command")
    return Node(name, cmd=argv, machine=machine, ready=[topic(t) for t in ready_topics],
                ready_timeout_s=timeout_s, respawn=True, respawn_delay_s=2.0)


def static_tf(name: str, text: str, arg: str, machine: str) -> Node:
    return Node(name, py="py_nodes/static_tf_node.py", ns="/", machine=machine,
                schema="py_nodes/config/static_tf.yaml", params={"frames": frames(text, arg)},
                ready=[topic("/tf_static")])
