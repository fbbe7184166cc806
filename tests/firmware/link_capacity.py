#!/usr/bin/env python3
"""How many frames a second the firmware's SLCAN link in QEMU takes without falling behind,
on this machine as loaded as it is: the normal flight played at the firmware with every
input's period floored at each MIN_PERIOD given (default 0.01 = the full rates, 0.02, 0.03,
0.04), through the live tests' harness (test_live.py). For each: frames/s sent, the link's
lag at each node_status (test_live.link_lags), and the most the node counted in one
node_status interval (what the link delivered while it was behind: its capacity).

    make firmware-link-capacity [PERIODS="0.01 0.02"]
    (= PYTHONPATH=.:tests/firmware:tests/common python3 tests/firmware/link_capacity.py ...)

Not a test (nothing is asserted): the numbers behind test_live.MIN_PERIOD and LAG_MAX,
quoted in firmware/README.md.
"""
import sys

from test_live import Codec, Live


def main(argv):
    periods = [float(a) for a in argv] or [0.01, 0.02, 0.03, 0.04]
    codec = Codec()
    fid = codec.frame_id("node_status")
    for mp in periods:
        lv = Live(codec)
        try:
            run = lv.fly("normal", min_period=mp)
        finally:
            lv.stop()
        sent = sum(run.res.sent.values())
        dur = run.res.end - run.res.t0
        st = [f for f in run.frames if f.id == fid and run.res.t0 < f.t]
        rates = [((b.sig["rx_frames"] - a.sig["rx_frames"]) % (1 << 16)) / (b.t - a.t) for a, b in zip(st, st[1:])]
        lags = run.lags
        print(f"min_period {mp:.2f} s: {sent} frames in {dur:.1f} s = {sent / dur:.0f} frames/s; "
              f"lag max {max(lags):.3f} s, mean {sum(lags) / len(lags):.3f} s; "
              f"node counted at most {max(rates):.0f} frames/s; all counted {run.caught_up} s after the end; "
              f"status {run.status}", flush=True)


if __name__ == "__main__":
    main(sys.argv[1:])
