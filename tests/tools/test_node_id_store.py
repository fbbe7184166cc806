"""landd's DroneCAN node ID at start (docs/dronecan.md "The node ID"): without --node-id the
CANNODE_NODE_ID of --param-store (0 or none: the classic node), --node-id over it for that
run, a stored value out of range refused with the store, said. The start-up lines come
before the bus is opened, so no CAN interface is needed (nosuch0 fails after them)."""
import struct
import subprocess
import zlib

import pytest

import paths  # tests/common

LANDD = str(paths.BUILD / "landd")


@pytest.fixture(scope="module", autouse=True)
def node():
    paths.built("landd")


def blob(entries):
    """A store blob as runtime/node/param_blob.h lays it out: magic, version 1, count, the
    (name, float32) entries, CRC-32."""
    b = b"LDPS" + struct.pack("<HH", 1, len(entries))
    for name, value in entries:
        b += name.encode().ljust(16, b"\0") + struct.pack("<f", value)
    return b + struct.pack("<I", zlib.crc32(b))


def start(tmp_path, entries, *args):
    store = tmp_path / "landd.store"
    store.write_bytes(blob(entries))
    r = subprocess.run([LANDD, "--iface", "nosuch0", "--param-store", str(store), *args],
                       capture_output=True, text=True, timeout=30)
    return r.stderr, str(store)


def test_the_stored_node_id_is_used_without_node_id(tmp_path):
    err, store = start(tmp_path, [("COM_DISARM_LAND", 3.0), ("CANNODE_NODE_ID", 43.0)])
    assert f"{store}: 2 parameters from the store" in err, err
    assert f"landd: DroneCAN node 43 (CANNODE_NODE_ID in {store})" in err, err


def test_node_id_overrides_the_stored_one_for_that_run(tmp_path):
    err, store = start(tmp_path, [("CANNODE_NODE_ID", 43.0)], "--node-id", "5")
    assert f"landd: DroneCAN node 5 (--node-id, over CANNODE_NODE_ID 43 in {store})" in err, err
    assert "DroneCAN node 43" not in err


@pytest.mark.parametrize("entries", [[], [("COM_DISARM_LAND", 3.0)], [("CANNODE_NODE_ID", 0.0)]])
def test_none_or_zero_stored_is_the_classic_node(tmp_path, entries):
    err, _ = start(tmp_path, entries)
    assert "DroneCAN node" not in err, err


@pytest.mark.parametrize("bad", [128.0, -1.0, 42.5, float("nan")])
def test_a_stored_node_id_out_of_range_is_refused_with_the_store(tmp_path, bad):
    err, store = start(tmp_path, [("COM_DISARM_LAND", 3.0), ("CANNODE_NODE_ID", bad)])
    assert (f"landd: {store}: parameter store ignored, CANNODE_NODE_ID out of range (a whole number 0..127)"
            in err), err
    assert "DroneCAN node" not in err and "from the store" not in err, err
