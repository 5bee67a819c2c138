# Parameters of py_nodes/static_tf_node.py: fixed sensor mounts published on /tf_static (hardware profiles; the simulator publishes its own).
frames: {default: [], type: list, doc: "one entry per mount: [parent, child, x, y, z, yaw, pitch, roll] in [m] and [rad] (REP-103: x forward, z up; yaw about z, then pitch about y, then roll about x); measure them on the robot"}
