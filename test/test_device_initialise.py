"""A device's own /<device>/initialise solves that device's steady state only (not all n of its
host, which made a park's per-device calls O(n^2)), and answers what the host's array call
/<host>/_initialise_devices answers for it; a commit changes that device's states only. The
start-up calls the grid makes again when unanswered (a lossy link) change nothing twice: a copy
of the commit once the host steps, a scenario event forwarded again.

The host is built in this process on a ROS context of its own; its service handlers are called
directly (no transport: what is checked is the answer).
"""
import os
from pathlib import Path

import numpy as np
import pytest
import rclpy
from rclpy.node import Node
from rclpy.parameter import Parameter

from wind_emulator.model import wind_generator as wg
from wind_emulator.nodes.device_host import DeviceHost, DeviceNode
from wind_emulator_interfaces.srv import Initialise, InitialiseDevices

ROOT = Path(__file__).resolve().parents[1]
WINDS_MPS = (9.0, 12.0, 14.0)
V_OFFERED = np.array([1.0 + 0.0j, 0.97 + 0.06j, 1.02 - 0.03j])


@pytest.fixture
def host(monkeypatch):
    monkeypatch.setenv("ROS_DOMAIN_ID", str(1 + os.getpid() % 101))
    context = rclpy.Context()
    rclpy.init(context=context)
    data = dict(bus="1", turbine_file=str(ROOT / "config/turbines/windpact_break50.yaml"),
                generator_file=str(ROOT / "config/generators/ig_1p68.yaml"))
    nodes = [DeviceNode(f"wt{j + 1:02d}", context=context, start_parameter_services=False, enable_rosout=False,
                        parameter_overrides=[Parameter(k, value=v) for k, v in {**data, "wind_mps": w}.items()])
             for j, w in enumerate(WINDS_MPS)]
    park = Node("park", context=context, start_parameter_services=False)
    try:
        yield DeviceHost(park, nodes)
    finally:
        for n in (*nodes, park):
            n.destroy_node()
        rclpy.try_shutdown(context=context)


def test_one_device_is_initialised_alone_with_the_answer_of_the_array_call(host):
    everyone = host.initialise_all(InitialiseDevices.Request(v_re_pu=V_OFFERED.real, v_im_pu=V_OFFERED.imag),
                                   InitialiseDevices.Response())
    assert everyone.success, everyone.message
    x_before = host.half.x.copy()
    j = 1
    one = host.initialise_one(j, Initialise.Request(v_re_pu=V_OFFERED[j].real, v_im_pu=V_OFFERED[j].imag, commit=True),
                              Initialise.Response())
    assert one.success, one.message
    assert host._device_params(j).n == 1                      # its own parameters, not the host's three
    for field in ("p_pu", "q_pu", "i_re_pu", "i_im_pu", "y_re_pu", "y_im_pu"):
        assert getattr(one, field) == pytest.approx(getattr(everyone, field)[j], rel=1e-12, abs=1e-15), field
    assert one.max_derivative < 1e-9
    # the commit set device j to the steady state at its offered voltage and left the others alone
    x_j, _ = wg.initial_state(V_OFFERED[j:j + 1], wg.aerodynamic_power_pu(np.array([WINDS_MPS[j]]),
                                                                          host._device_params(j)),
                              host._device_params(j))
    np.testing.assert_allclose(host.half.x[:, j], x_j[:, 0], rtol=1e-13, atol=1e-15)
    others = [k for k in range(len(WINDS_MPS)) if k != j]
    assert np.array_equal(host.half.x[:, others], x_before[:, others])
    # more wind, more power: the three devices' answers are not one device's repeated
    assert everyone.p_pu[0] < everyone.p_pu[1] < everyone.p_pu[2]


def test_a_commit_repeated_once_the_run_steps_changes_nothing(host):
    """The grid makes an unanswered start-up call again (grid_bus.node call_all); a copy of the
    commit that arrives after the first exchange is refused and leaves the states alone."""
    req = InitialiseDevices.Request(v_re_pu=V_OFFERED.real, v_im_pu=V_OFFERED.imag, commit=True, step_offset=0,
                                    last_step=100)
    assert host.initialise_all(req, InitialiseDevices.Response()).success
    host._last = (0, 0, b"")                                  # the host has answered the exchange of step 0
    host.half.x[1] += 0.01                                    # and its devices have moved on
    moved = host.half.x.copy()
    again = host.initialise_all(req, InitialiseDevices.Response())
    assert not again.success and "already committed" in again.message
    assert np.array_equal(host.half.x, moved)


def test_a_scenario_event_forwarded_again_is_answered_again_and_scheduled_once(host):
    """The grid forwards the scenario's device events at start-up and makes an unanswered call
    again; the copy gets the first answer and schedules nothing more. A client's own requests
    are each scheduled, as before."""
    from wind_emulator_interfaces.srv import BrakePulse
    host.h = 1.0 / 240.0
    device = host.devices[0]
    forwarded = BrakePulse.Request(torque_pu=0.5, duration_s=0.25, at_time_s=1.0, requester="scenario")
    first = device._brake_pulse(forwarded, BrakePulse.Response())
    again = device._brake_pulse(forwarded, BrakePulse.Response())
    assert first.success and (again.success, again.message, again.applied_at_s) == (True, first.message, 1.0)
    assert len(host.half.brakes) == 1
    own = BrakePulse.Request(torque_pu=0.5, duration_s=0.25, at_time_s=1.0, requester="dashboard")
    assert device._brake_pulse(own, BrakePulse.Response()).success
    assert device._brake_pulse(own, BrakePulse.Response()).success
    assert len(host.half.brakes) == 3


def test_a_large_park_reads_its_devices_parameters_once_from_the_run_file(tmp_path):
    """nodes/park.device_overrides: each device's section of a file laid out as `wind-emulator run`
    writes it (`/**/<node>`, with `/**` for every node), or None (the usual per-node lookup) for
    anything else: two files, a `-p` override, another section form, no file."""
    from wind_emulator.nodes.park import device_overrides
    f = tmp_path / "params.yaml"
    f.write_text("/**:\n  ros__parameters: {use_sim_time: false}\n"
                 "/**/wt01:\n  ros__parameters: {bus: '5', wind_mps: 11.0, n_turbines: 2}\n"
                 "/**/park:\n  ros__parameters: {devices: [wt01]}\n")
    got = device_overrides(["park", "--ros-args", "--params-file", str(f), "-r", "__ns:=/a"], ["wt01"])
    assert {p.name: p.value for p in got["wt01"]} == {"use_sim_time": False, "bus": "5", "wind_mps": 11.0,
                                                       "n_turbines": 2}
    other = tmp_path / "other.yaml"
    other.write_text("/park/wt01:\n  ros__parameters: {bus: '5'}\n")
    for argv in (["park", "--ros-args", "--params-file", str(f), "--params-file", str(f)],
                 ["park", "--ros-args", "--params-file", str(f), "-p", "wind_mps:=9.0"],
                 ["park", "--ros-args", "--params-file", str(other)], ["park"]):
        assert device_overrides(argv, ["wt01"]) is None, argv


def test_a_park_takes_its_devices_inputs_by_name_and_refuses_a_stranger(host):
    """/<host>/set_wind and /<host>/brake_pulse (DeviceHost._for_device, the only ones of a large
    park) schedule the named device's input exactly as its own service would; a name the park
    does not host, or a device service asked for another device, fails naming it and changes
    nothing. The step h comes with the commit, so the scenario's events forwarded before step 0
    are accepted (they were refused as 'the run has not started' before)."""
    from wind_emulator_interfaces.srv import BrakePulse, SetWind
    commit = InitialiseDevices.Request(v_re_pu=V_OFFERED.real, v_im_pu=V_OFFERED.imag, commit=True, step_offset=0,
                                       last_step=2400, step_s=1.0 / 240.0)
    assert host.initialise_all(commit, InitialiseDevices.Response()).success
    ok = host._for_device(SetWind.Request(wind_mps=10.0, ramp_s=0.0, at_time_s=0.5, device="wt02"),
                          SetWind.Response(), "set_wind")
    assert ok.success and ok.applied_at_s == pytest.approx(0.5), ok.message
    assert [(r.device, r.start_step, r.target_mps) for r in host.half.ramps] == [(1, 120, 10.0)]
    stranger = host._for_device(BrakePulse.Request(torque_pu=0.1, duration_s=0.1, at_time_s=1.0, device="wt09"),
                                BrakePulse.Response(), "brake_pulse")
    assert not stranger.success and "'wt09' is not one of its 3 devices (wt01, wt02, wt03)" in stranger.message
    crossed = host.devices[0]._set_wind(SetWind.Request(wind_mps=10.0, at_time_s=1.0, device="wt02"),
                                        SetWind.Response())
    assert not crossed.success and "device = 'wt02' is not this device" in crossed.message
    assert len(host.half.ramps) == 1 and not host.half.brakes
