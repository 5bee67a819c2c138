"""`./sar teleop`'s keys → sticks and mode switch (launch_py/teleop.py), and the rover profile's
navigation nodes."""
from launch_py.teleop import TeleopState


def test_keys_step_the_sticks_within_range_and_toggle_the_switch():
    st = TeleopState()
    for _ in range(3):
        st.key("w")
    st.key("\x1b[D")  # left arrow = a: steer left (positive)
    assert (st.throttle, st.steering, st.mode) == (0.3, 0.1, "manual")
    for _ in range(15):
        st.key("s")
    assert st.throttle == -1.0  # clipped
    st.key("d")
    st.key("d")
    assert st.steering == -0.1
    st.key(" ")
    assert (st.throttle, st.steering) == (0.0, 0.0)
    st.key("m")
    assert st.mode == "autonomous"
    st.key("m")
    assert st.mode == "manual"
    st.key("x")  # unknown keys change nothing
    assert not st.quit
    st.key("q")
    assert st.quit
    assert "throttle +0.0 steering +0.0" in st.line("manual")


def test_rover_profile_runs_the_navigator_and_the_mux():
    from launch_py.profiles_index import load_profile

    profile = load_profile("rover")
    nodes = {n.name: n for n in profile.nodes(profile.parse_args([]))}
    assert {"rover_navigator", "mode_mux"} <= set(nodes)
    assert nodes["mode_mux"].params["rc_receiver"] is False
    nodes = {n.name: n for n in profile.nodes(profile.parse_args(["rc_receiver:=true"]))}
    assert nodes["mode_mux"].params["rc_receiver"] is True
    for name in ("rover_navigator", "mode_mux"):  # the profile's values pass the nodes' schemas
        assert nodes[name].resolved_params()
