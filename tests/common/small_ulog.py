"""A small ULog written by the tests themselves (landtools/px4log/ulogwriter.py): a PX4
release, some info and parameters, and topics given as rows. Shared by the converter's
tests so that each states only the topics it is about."""
from landtools.px4log.ulogwriter import ULogWriter


def small_log(path, release=0x010E00FF, topics=(), params_=None, info=None):
    """topics: [(name, fields, [rows])]; returns the file's path."""
    w = ULogWriter(1_000_000)
    w.info("ver_sw_release", release, "uint32_t")
    w.info("sys_name", "PX4")
    for k, v in (info or {}).items():
        w.info(k, v)
    for k, v in (params_ or {}).items():
        w.param(k, v)
    for name, fields, rows in topics:
        w.topic(name, fields)
        for r in rows:
            w.data(name, r)
    return w.save(str(path))
