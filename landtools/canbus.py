"""The bus options every bus command takes, as python-can's own tools (can.logger,
can.player) spell them: -i/--interface, -c/--channel, -b/--bitrate. What is not given
comes from python-can's configuration (~/.canrc, ./can.ini, or CAN_INTERFACE, CAN_CHANNEL,
CAN_BITRATE; can.util.load_config), and the interface from neither is SocketCAN.
--bustype and --iface, the tools' older names, stay as aliases."""
import argparse


def add_args(ap, channel_required=False, channel_help="CAN channel (vcan0, can0, ...)", group=None):
    """-c/--channel goes into group when given (a command choosing a bus or a log)."""
    (group or ap).add_argument("-c", "--channel", "--iface", dest="channel", required=channel_required,
                               help=channel_help + "; default: python-can's configuration")
    ap.add_argument("-i", "--interface", "--bustype", dest="interface",
                    help="python-can interface (socketcan, pcan, kvaser, slcan, virtual, ...; default: "
                    "python-can's configuration, else socketcan)")
    ap.add_argument("-b", "--bitrate", type=int, help="bitrate in bit/s, for interfaces that set it")


def interface(a: argparse.Namespace) -> str:
    if a.interface:
        return a.interface
    import can.util
    try:
        return can.util.load_config().get("interface") or "socketcan"
    except Exception:               # nothing configured: python-can refuses to guess
        return "socketcan"


def open_bus(a: argparse.Namespace):
    import can
    kw = {"interface": interface(a)}
    if a.channel:
        kw["channel"] = a.channel
    if a.bitrate:
        kw["bitrate"] = a.bitrate
    return can.Bus(**kw)


def describe(a: argparse.Namespace) -> str:
    return a.channel or f"{interface(a)} (python-can configuration)"
