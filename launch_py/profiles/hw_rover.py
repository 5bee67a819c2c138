"""The real Rover (machine rover): its LIDAR, camera and Arduino drivers and sensor mounts in place
of the simulator, then the rover profile's nodes (state estimation, SLAM, mapping, tracker,
navigation, explorer, agent). Join the Base Station's master:
    ROS_IP=<rover ip> ROS_MASTER_URI=http://<base ip>:11311 ./sar launch hw_rover --machine rover"""
from launch_py.model import Profile
from launch_py.profiles import rover as rover_profile
from launch_py.profiles._hardware import DEVICE_ARGS, device, static_tf

DEVICES = ["rover_static_tf", "lidar", "rover_camera", "arduino"]


def build(a) -> list:
    nodes = [static_tf("rover_static_tf", a.rover_frames, "rover_frames", "rover"),
             device("lidar", a.lidar_cmd, "rover", ["/rover1/scan"]),
             device("rover_camera", a.rover_camera_cmd, "rover", ["/rover1/camera/image_raw"]),
             device("arduino", a.arduino_cmd, "rover", ["/rover1/wheel_odom", "/rover1/imu"])]
    for n in rover_profile.PROFILE.build(a):
        if n.name == "state_estimator" and not n.after:
            n.after = ["arduino"]
        elif not n.after:
            n.after = ["lidar", "rover_camera", "arduino", "rover_static_tf"]
        nodes.append(n)
    return nodes


PROFILE = Profile(name="hw_rover", doc="the real Rover: LIDAR, camera, Arduino drivers + the rover profile",
                  build=build, use_sim_time=False,
                  args=[DEVICE_ARGS[k] for k in ("lidar_cmd", "rover_camera_cmd", "arduino_cmd",
                                                 "rover_frames")] + rover_profile.PROFILE.args)
