"""px4log: replay PX4 flight logs (ULog) through landd and compare with PX4's own detector.

    ulog      reading a ULog: version, topics and fields across PX4's renames
    profiles  which spec vehicle (profile) and mapping a PX4 version needs
    inputs    the log's topics as landd input groups, on PX4's step grid
    frames    CAN frames of those groups (landtools.codec), python-can replay
    convert   the whole conversion; bus: the node on vcan0; synth, ulogwriter: test logs
    params    the detector's parameters taken from the log
    agreement our states against the log's vehicle_land_detected

Command lines: landtools ulog2can, landtools compare, landtools replay (landtools/commands/).
"""
