"""The real UAV (machine uav): its camera driver and mount in place of the simulated camera, the
Pixhawk over its serial link (fcu_url, e.g. /dev/ttyAMA0:921600 on the RPi's UART to TELEM2), then
the uav profile's nodes (offboard, tracker, costmap, planner, agent). Join the Base Station's master:
    ROS_IP=<uav ip> ROS_MASTER_URI=http://<base ip>:11311 \
        ./sar launch hw_uav fcu_url:=/dev/ttyAMA0:921600 --machine uav"""
from launch_py.model import Profile
from launch_py.profiles import uav as uav_profile
from launch_py.profiles._hardware import DEVICE_ARGS, device, static_tf


def build(a) -> list:
    nodes = [static_tf("uav_static_tf", a.uav_frames, "uav_frames", "uav"),
             device("uav_camera", a.uav_camera_cmd, "uav", ["/uav1/camera/image_raw"])]
    for n in uav_profile.PROFILE.build(a):
        if not n.after:
            n.after = ["uav_camera", "uav_static_tf"]
        nodes.append(n)
    return nodes


PROFILE = Profile(name="hw_uav", doc="the real UAV: camera driver + Pixhawk link (fcu_url) + the uav profile",
                  build=build, use_sim_time=False,
                  args=[DEVICE_ARGS[k] for k in ("uav_camera_cmd", "uav_frames")] + uav_profile.PROFILE.args)
