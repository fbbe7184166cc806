"""landmon's decoding (landtools/monitor.py) against frames packed by the generated C
codecs (build/tests/codec_tool): states, the conditions bitmask by name, time in state, the
disarm countdown, counters and input freshness. No bus; tests/vcan/test_tools.py runs the
real thing on vcan."""
import os
import subprocess

import pytest

from landtools import monitor, spec as landspec

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

import paths  # tests/common: the checkout's gen/ and build/, or an edited copy's

CODEC_TOOL = str(paths.BUILD / "tests" / "codec_tool")
SPEC = landspec.load()
IDS = SPEC.frame_ids


@pytest.fixture(scope="module")
def pack():
    if not os.path.exists(CODEC_TOOL):
        assert subprocess.run(["make", "-s", "-C", ROOT, *paths.make_vars(), paths.make_target("tests/codec_tool")]).returncode == 0

    def _pack(frame, **values):
        args = [f"{k}={v}" for k, v in values.items()]
        out = subprocess.run([CODEC_TOOL, "pack", frame, *args], capture_output=True, text=True, check=True).stdout
        status, payload = out.split()
        assert status == "ok", out
        return bytes.fromhex(payload)
    return _pack


STATUS_IN = dict(climb_rate_control=1, vz_setpoint_valid=1, in_transition=0, airspeed_valid=0,
                 takeoff_state=0, vehicle_type=2, vz_setpoint=0.5, airspeed="nan")


def land_state(pack, counter, conditions=0, lost=0, **states):
    return pack("land_state", conditions=conditions, lost_groups=lost, counter=counter, **states)


def test_states_conditions_and_lost_groups_by_name(pack):
    m = monitor.Monitor(SPEC)
    bit = {c: 1 << i for i, c in enumerate(SPEC.conditions)}
    conds = bit["low_thrust"] | bit["no_horizontal_movement"]
    lost = 1 << SPEC.groups.index("distance")
    assert m.feed(3.0, IDS["land_state"], land_state(pack, 1, conds, lost, maybe_landed=1, landed=1)) == "land_state"
    v = m.view(3.0)
    assert [s for s, on in v.states.items() if on] == ["maybe_landed", "landed"]
    assert [c for c, on in v.conditions.items() if on] == ["low_thrust", "no_horizontal_movement"]
    assert v.lost_groups == ["distance"]
    assert v.since["landed"] is None               # held since before we listened
    text = monitor.render(v)
    assert "conditions holding: low_thrust no_horizontal_movement" in text
    assert "=> maybe_landed, landed" in text
    assert "lost (as landd sees them): distance" in text


def test_disarm_waits_names_the_groups_auto_disarm_waits_for(pack):
    """land_state.disarm_waits (bytes 5-6, packed by the generated C): the required groups
    never received since the node started, by the spec's names, in bit order."""
    m = monitor.Monitor(SPEC)
    assert "auto-disarm waits" not in monitor.render(m.view(0.0))          # no land_state: nothing known
    first, last = SPEC.groups[0], SPEC.groups[-1]
    waits = 1 << 0 | 1 << (len(SPEC.groups) - 1)
    m.feed(1.0, IDS["land_state"], pack("land_state", counter=1, disarm_waits=waits))
    v = m.view(1.0)
    assert v.disarm_waits == [first, last]
    assert f"auto-disarm waits for: {first} {last} (required, never received" in monitor.render(v)
    m.feed(2.0, IDS["land_state"], pack("land_state", counter=2, disarm_waits=0))
    v = m.view(2.0)
    assert v.disarm_waits == []
    assert "auto-disarm waits for: - (every required input group received)" in monitor.render(v)


def test_time_in_state_and_disarm_countdown(pack):
    m = monitor.Monitor(SPEC, disarm_after=2.0)
    m.feed(0.0, IDS["vehicle_status"], pack("vehicle_status", armed=1, **STATUS_IN))
    m.feed(0.0, IDS["land_state"], land_state(pack, 10))                       # in air
    m.feed(1.0, IDS["land_state"], land_state(pack, 11, ground_contact=1))
    m.feed(4.0, IDS["land_state"], land_state(pack, 12, ground_contact=1, maybe_landed=1, landed=1))
    v = m.view(4.5)
    assert v.armed is True
    assert v.since["ground_contact"] == pytest.approx(3.5)
    assert v.since["landed"] == pytest.approx(0.5)
    assert v.disarm_in == pytest.approx(1.5)
    assert "disarm in 1.5 s" in monitor.render(v)
    assert m.view(9.0).disarm_in == 0.0                                         # due, not negative
    m.feed(9.1, IDS["vehicle_status"], pack("vehicle_status", armed=0, **STATUS_IN))
    assert m.view(9.2).disarm_in is None                                       # disarmed: no countdown
    m.feed(9.0, IDS["disarm"], pack("disarm", reason=1, counter=0))
    assert "disarm frames seen: 1" in monitor.render(m.view(9.2))


def test_no_countdown_when_auto_disarm_is_off(pack):
    m = monitor.Monitor(SPEC, disarm_after=-1)
    m.feed(0.0, IDS["vehicle_status"], pack("vehicle_status", armed=1, **STATUS_IN))
    m.feed(0.0, IDS["land_state"], land_state(pack, 0))
    m.feed(1.0, IDS["land_state"], land_state(pack, 1, landed=1))
    v = m.view(1.5)
    assert v.disarm_in is None and "(off)" in monitor.render(v)


def test_counter_gaps_count_missed_land_state_frames(pack):
    m = monitor.Monitor(SPEC)
    for t, c in ((0, 254), (1, 255), (2, 2)):          # 0 and 1 missed, across the wrap
        m.feed(t, IDS["land_state"], land_state(pack, c))
    assert m.view(2).land_state_missed == 2


def test_node_status_and_health_counters(pack):
    m = monitor.Monitor(SPEC)
    m.feed(1.0, IDS["node_status"], pack("node_status", rx_frames=4321, rejected_dlc=3, rejected_unknown=2,
                                         rejected_rtr=1, rejected_error=0, rejected_range=7, rejected_invalid=9))
    m.feed(1.0, IDS["node_health"], pack("node_health", uptime=3600, lost_groups=0, bus_errors=5, time_faults=1))
    v = m.view(1.0)
    assert v.status == dict(rx_frames=4321, rejected_dlc=3, rejected_unknown=2, rejected_rtr=1, rejected_error=0,
                            rejected_range=7, rejected_invalid=9)
    assert v.health == dict(uptime=3600, bus_errors=5, time_faults=1)
    assert "node_status: rx_frames=4321 rejected_dlc=3" in monitor.render(v)


def test_node_e2e_counters_shown_once_any_is_nonzero(pack):
    m = monitor.Monitor(SPEC)
    zero = dict(e2e_accepted=0, e2e_lost=0, rejected_e2e_crc=0, rejected_e2e_repeated=0, rejected_e2e_sequence=0,
                rejected_e2e_counter=0)
    m.feed(1.0, IDS["node_e2e"], pack("node_e2e", **zero))
    assert "node_e2e" not in monitor.render(m.view(1.0))      # nothing protected: nothing to say
    m.feed(2.0, IDS["node_e2e"], pack("node_e2e", **dict(zero, e2e_accepted=900, e2e_lost=3, rejected_e2e_crc=2)))
    v = m.view(2.0)
    assert v.e2e == dict(zero, e2e_accepted=900, e2e_lost=3, rejected_e2e_crc=2)
    assert "node_e2e:    e2e_accepted=900 e2e_lost=3 rejected_e2e_crc=2 rejected_e2e_repeated=0" in monitor.render(v)


def test_input_freshness_uses_each_groups_timeout(pack):
    m = monitor.Monitor(SPEC)
    m.feed(0.0, IDS["vehicle_status"], pack("vehicle_status", armed=0, **STATUS_IN))
    m.feed(0.0, IDS["angular_rate"], pack("angular_rate", wx=0, wy=0, wz=0))
    by = {i.group: i for i in m.view(0.7).inputs}
    assert by["vehicle_status"].status == "fresh"          # timeout 1.0 s
    assert by["angular_rate"].status == "LOST"             # timeout 0.5 s
    assert by["local_velocity"].status == "never"
    assert by["vehicle_status"].frames == 1
    assert "no land_state frame from landd yet" in monitor.render(m.view(0.7))


def test_a_parameter_reply_gives_the_nodes_disarm_time(pack):
    import struct
    m = monitor.Monitor(SPEC)
    rep = SPEC.params_db.get_message_by_name("param_reply")
    index = list(SPEC.params).index("COM_DISARM_LAND")
    m.feed(0.0, rep.frame_id, bytes([2, 0, index, 0]) + struct.pack("<f", 5.0))
    v = m.view(0.0)
    assert v.disarm_after == 5.0 and "after 5 s landed (the node says)" in monitor.render(v)
    m.feed(0.1, rep.frame_id, bytes([3, 0, index, 5]) + struct.pack("<f", 7.0))     # a refusal: ignored
    assert m.view(0.1).disarm_after == 5.0
