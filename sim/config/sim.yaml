# Parameters of sim/sim_node.py (and of sim.engine.Simulator, which reads the same schema).
world: {default: visionen, type: str, doc: "world name (sim/worlds/NAME.yaml) or path to a world file"}
seed: {default: -1, type: int, min: -1, doc: "seed of every noise and drift; -1 = the world's seed"}
rate: {default: 1.0, type: float, min: 0.0, doc: "sim seconds per wall second: 1 = real time, 0 = as fast as possible"}
physics_rate_hz: {default: 200.0, type: float, min: 50.0, max: 2000.0, doc: "fixed physics step = 1 / this"}
solver_iterations: {default: 20, type: int, min: 1, max: 200, doc: "Bullet constraint solver iterations per step"}
clock_rate_hz: {default: 100.0, type: float, min: 1.0, max: 2000.0, doc: "/clock publication rate in sim time (also before any message stamped later than the last /clock)"}
coarse_clock_rate_hz: {default: 20.0, type: float, min: 0.0, max: 1000.0, doc: "rate of /clock_coarse, the same clock for nodes that need it only coarsely (sar_common/simclock.py) [Hz of sim time]; 0 = not published"}
rtf_rate_hz: {default: 1.0, type: float, min: 0.1, max: 50.0, doc: "/sim/rtf publication rate in wall time"}
publish_batch_ms: {default: 0.0, type: float, min: 0.0, max: 100.0, doc: "running behind its rate (rate 0: always), the node sends the messages of several steps in one write per subscriber, at most this long [ms of wall time] after the first of them; each write wakes the subscriber (a system call and a cross-core wake-up, ~50-80 us here), batches cut that cost for both sides. Keeping its rate it sends every step at once. 0 = every step (the default: batches also deliver /clock in bursts, and a node that maps a device clock onto ROS time, as the Qualisys bridge does, then sees ROS time up to a batch late)"}
ground_truth_rate_hz: {default: 50.0, type: float, min: 1.0, max: 1000.0, doc: "/sim/ground_truth/<body> rate"}
camera_rate_hz: {default: 15.0, type: float, min: 0.1, max: 120.0, doc: "rover camera frame rate"}
camera_width: {default: 320, type: int, min: 16, max: 3280, doc: "rover camera image width [px]"}
camera_height: {default: 240, type: int, min: 12, max: 2464, doc: "rover camera image height [px]"}
camera_hfov_deg: {default: 62.2, type: float, min: 1.0, max: 170.0, doc: "horizontal field of view (RPi camera v2)"}
camera_vfov_deg: {default: 48.8, type: float, min: 1.0, max: 170.0, doc: "vertical field of view (RPi camera v2)"}
camera_pitch_deg: {default: 10.0, type: float, min: -45.0, max: 90.0, doc: "rover camera tilt down from horizontal"}
camera_ideal: {default: false, type: bool, doc: "every camera (rover's and plugins'): exact images, flat shading 0.6 + 0.4 n.l scaling R, G, B, no drift, blur or noise (tests that compare pixels); false = the photometric model below"}
camera_gain: {default: 0.85, type: float, min: 0.05, max: 4.0, doc: "nominal exposure gain on the shaded albedo (auto-exposure target: the white floor seen from above near 215 of 255, unclipped)"}
camera_ambient: {default: 0.5, type: float, min: 0.0, max: 1.0, doc: "share of diffuse indoor light from every direction; the rest is Lambertian from the ceiling light direction (0.35, 0.25, 1)"}
camera_highlight: {default: 0.2, type: float, min: 0.0, max: 1.0, doc: "white added to a face by the light, times (n.l)^8 [0..1 of full scale]: faces turned to the light get brighter and less saturated (top faces: saturation -10 %)"}
camera_exposure_ms: {default: 20.0, type: float, min: 0.0, max: 200.0, doc: "exposure time for the motion blur [ms]; the RPi camera v2's auto-exposure indoors (~300 lx) runs 10-30 ms; 0 = no blur"}
camera_read_noise_dn: {default: 1.0, type: float, min: 0.0, max: 50.0, doc: "read noise std per channel [DN of 0..255]; ~1 DN for a small CMOS sensor at moderate analog gain after the ISP"}
camera_shot_noise_dn: {default: 0.05, type: float, min: 0.0, max: 5.0, doc: "shot noise variance per DN of signal [DN], sigma^2 = this * I + read^2: 3.4 DN on the white floor (I = 215), 2.5 DN at I = 100: the order of an RPi camera v2's 8-bit output indoors (our estimate, not a measurement)"}
camera_exposure_drift: {default: 0.08, type: float, min: 0.0, max: 1.0, doc: "stationary std of the log exposure gain, a seeded Ornstein-Uhlenbeck walk (auto-exposure wandering: +-8 % brightness)"}
camera_wb_drift: {default: 0.03, type: float, min: 0.0, max: 0.5, doc: "stationary std of each colour channel's log gain, independent seeded walks (auto white balance wandering: +-3 % per channel)"}
camera_drift_tau_s: {default: 5.0, type: float, min: 0.0, max: 600.0, doc: "time constant of the exposure and white-balance walks [s] (a real AE/AWB settles over seconds); 0 = gains fixed at their first draw"}
camera_latency_ms: {default: 50.0, type: float, min: 0.0, max: 500.0, doc: "every camera: from a frame's capture (its stamp: the sim time of its pose) to its publication [ms of sim time]. A real camera delivers a frame after the exposure, the sensor's read-out, the ISP and the driver's buffers: tens of ms after mid-exposure (the RPi camera v2 reads a frame out over ~1/30 s in its 30 fps modes; 50 ms is our estimate in that range, not a measurement). It is also the time the camera worker (camera_process) has to render a frame while the simulation steps on. 0 = at once"}
camera_process: {default: true, type: bool, doc: "render every camera's frames in a worker process beside the simulation (sim/camera_worker.py), the same images bit for bit: the simulator steps on meanwhile and waits only if a frame is not ready when due (camera_latency_ms). false: in the simulator's process"}
lidar_rate_hz: {default: 10.0, type: float, min: 0.1, max: 100.0, doc: "LIDAR scan rate (RPLIDAR A2: 10 Hz)"}
lidar_beams: {default: 400, type: int, min: 8, max: 8000, doc: "beams per 360 deg scan"}
lidar_range_min_m: {default: 0.15, type: float, min: 0.0, doc: "minimum range"}
lidar_range_max_m: {default: 12.0, type: float, min: 0.5, doc: "maximum range"}
lidar_noise_std_m: {default: 0.01, type: float, min: 0.0, max: 1.0, doc: "Gaussian range noise std"}
odom_rate_hz: {default: 50.0, type: float, min: 1.0, max: 1000.0, doc: "wheel odometry publication rate"}
odom_scale_std: {default: 0.01, type: float, min: 0.0, max: 0.5, doc: "std of each track's scale error (drawn once from the seed)"}
odom_gauge_std: {default: 0.02, type: float, min: 0.0, max: 0.5, doc: "std of the relative error of the track gauge the odometry assumes"}
odom_speed_noise_mps: {default: 0.005, type: float, min: 0.0, max: 1.0, doc: "white noise on each measured track speed, per physics step"}
odom_cov_dist_per_m: {default: 0.001, type: float, min: 0.0, max: 1.0, doc: "published pose covariance: variance of the distance travelled per metre measured [m^2/m]; 3 cm std after 1 m, 10 cm after 10 m (straight driving drifts by the tracks' scale errors, 1 % each, and rolling-resistance slip, < 1 %)"}
odom_cov_yaw_per_m: {default: 0.003, type: float, min: 0.0, max: 1.0, doc: "published pose covariance: yaw variance per metre measured [rad^2/m]; a 1.4 % scale difference between the tracks over the 0.25 m gauge turns the odometry by 0.057 rad per metre, squared"}
odom_cov_yaw_per_rad: {default: 0.25, type: float, min: 0.0, max: 10.0, doc: "published pose covariance: yaw variance per radian of measured rotation [rad^2/rad]; turning in place the odometry overestimates rotation by B_eff/gauge - 1 = 68 % (docs/sim.md), which this matches at a quarter turn (0.6 rad std after 1.57 rad; the true rotation is 1/1.68 of the measured, an error of 0.64 rad)"}
odom_twist_v_rel_std: {default: 0.02, type: float, min: 0.0, max: 1.0, doc: "published twist covariance: relative std of the measured forward speed (scale errors and slip driving straight, ~2 %), on top of the encoder noise"}
odom_twist_w_rel_std: {default: 0.4, type: float, min: 0.0, max: 2.0, doc: "published twist covariance: relative std of the measured yaw rate; the odometry's nominal gauge measures skid-steer rotation up to B_eff/gauge = 1.68 times too high, i.e. 40 % of the measured rate too much"}
rover_mu: {default: 0.8, type: float, min: 0.05, max: 2.0, doc: "track/floor Coulomb friction coefficient, isotropic (longitudinal and sideways); rubber on a smooth hard floor 0.6-0.9 (Wong, Theory of Ground Vehicles); sets traction (mu m g / 2 per track) and the turning resistance mu m g L / 4"}
rover_rolling_resistance: {default: 0.03, type: float, min: 0.0, max: 0.5, doc: "rolling resistance coefficient per track (force / normal load); rubber tracks on a hard floor 0.02-0.05 (Wong); makes the tracks slip ~0.02 % driving straight and costs 1.7 % of top speed"}
rover_stall_force_n: {default: 25.4, type: float, min: 0.1, max: 500.0, doc: "track pull of each gear-motor at stall at full command (u = 1) [N]; chosen so that turning in place from rest needs a command above 0.37 per track (TR 5.3.2: turning in place has a dead-zone well above the motor's) and so that it exceeds traction (11.8 N): a blocked track spins"}
rover_no_load_speed_mps: {default: 0.40, type: float, min: 0.01, max: 5.0, doc: "track surface speed of an unloaded track at u = 1 [m/s]; the top speed driving straight is 0.393 m/s (rolling resistance)"}
rover_motor_tau_s: {default: 0.08, type: float, min: 0.001, max: 2.0, doc: "no-load time constant of motor, gearbox and track [s] (small DC gear-motors: tens of ms); gives the track's reflected inertia tau * stall_force / no_load_speed = 5.1 kg"}
rover_deadzone: {default: 0.08, type: float, min: 0.0, max: 0.9, doc: "command magnitude up to which a motor gives no torque and its gearbox holds the track; above it the command is rescaled so that 1 stays 1"}
rover_slip_speed_mps: {default: 0.001, type: float, min: 0.0001, max: 0.2, doc: "slip speed that regularises Coulomb sticking of the tracks [m/s]: below breakaway a stalled track creeps at a fraction of this (numerical, not physical; small = stiffer, solved implicitly)"}
rover_turn_radius_coeff: {default: 0.15, type: float, min: 0.0, max: 2.0, doc: "how the turning resistance falls with the turning radius R = |v| / |yaw rate| while driving: the resistance moment is the Coulomb one times 1 / (1 + k R / gauge); Nikitin's empirical coefficient of lateral resistance of tracked vehicles, mu_t = mu_max / (0.925 + 0.15 R / B) (Wong, Theory of Ground Vehicles, 7.2), gives k = 0.15: a gentle turn at speed needs a small differential, turning in place the full one; 0 = the Coulomb model at every radius"}
imu_rate_hz: {default: 100.0, type: float, min: 1.0, max: 1000.0, doc: "IMU rate"}
imu_gyro_noise: {default: 0.002, type: float, min: 0.0, doc: "gyro white noise std [rad/s]"}
imu_gyro_bias_std: {default: 0.002, type: float, min: 0.0, doc: "std of the constant gyro bias drawn from the seed [rad/s]"}
imu_accel_noise: {default: 0.05, type: float, min: 0.0, doc: "accelerometer white noise std [m/s^2]"}
imu_accel_bias_std: {default: 0.02, type: float, min: 0.0, doc: "std of the constant accelerometer bias [m/s^2]"}
motor_timeout_s: {default: 0.5, type: float, min: 0.0, doc: "tracks stop when no motor_cmd came for this long (sim time); 0 = never"}
person_driver: {default: internal, type: str, choices: [internal, external], doc: "internal: the world's person motions are driven in-process; external: persons obey /sim/<person>/cmd_vel (e.g. from sim/person_driver_node.py)"}
plugins: {default: [], type: list, doc: "plugins to load, as 'module:Class' (e.g. sim.uav.plugin:UavPlugin)"}
plugin_params: {default: {}, type: dict, doc: "keyword arguments per plugin: {'module:Class': {name: value}}"}
