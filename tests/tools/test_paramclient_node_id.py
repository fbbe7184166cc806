"""landparam and the node's own setting CANNODE_NODE_ID: after the spec's parameters (index
= their count, as runtime/node/param_blob.h's PARAM_BLOB_NODE_ID_INDEX), asked with its
name's CRC as the node checks it, explained with its range when refused; list shows it,
save leaves it out of the vehicle's file. A fake node answers from the spec's layout."""
import zlib

from param_replies import reply_to, request_of  # tests/common

from landtools import paramclient
from landtools.commands import param as param_command


class Node:
    """Answers every request with value 42, or a set with `status`; keeps the requests."""

    def __init__(self, client, status="ok"):
        self.client, self.status, self.requests, self.pending = client, status, [], []

    def send(self, m):
        import can
        v = request_of(self.client, m)
        if v is None:
            return
        self.requests.append(v)
        status = "ok" if int(v["op"]) != self.client._op("set") else self.status
        self.pending.append(can.Message(arbitration_id=self.client.rep.frame_id, is_extended_id=False,
                                        data=reply_to(self.client, v, status, 42.0)))

    def recv(self, timeout=None):
        return self.pending.pop(0) if self.pending else None

    def shutdown(self):
        pass


def client(**kw):
    c = paramclient.Client(None, reply_timeout=0.2, **kw)
    c.bus = Node(c)
    return c


def test_the_node_id_comes_after_the_parameters():
    c = client()
    n = len(c.detector)
    assert n == len(c.params) - 1 and c.names[n] == "CANNODE_NODE_ID" and c.resolve("CANNODE_NODE_ID") == n
    r = c.get(str(n))
    (q,) = c.bus.requests
    assert int(q["index"]) == n and int(q["check"]) == zlib.crc32(b"CANNODE_NODE_ID") & 0xFF
    assert r.name == "CANNODE_NODE_ID" and r.value == 42.0
    c.get("CANNODE_NODE_ID")
    assert int(c.bus.requests[-1]["name_crc"]) == 0x5851E813      # the node's param_proto_name_crc


def test_a_refused_node_id_is_explained_with_its_range():
    c = client()
    c.bus.status = "out_of_range"
    c.check_can_set = lambda: None          # the fake node signs nothing: the refusal is what is tested
    r = c.set("CANNODE_NODE_ID", 128)
    assert "CANNODE_NODE_ID=128 refused: out of range (0 to 127" in c.explain(r, 128)


def test_list_shows_it_and_save_leaves_it_out(monkeypatch, capsys, tmp_path):
    real = paramclient.Client

    def fake_client(bus, spec=None, key_file=None, reply_timeout=None):
        c = real(None, spec, reply_timeout=0.2)
        c.bus = Node(c)
        return c
    monkeypatch.setattr(param_command.canbus, "open_bus", lambda a: Node.__new__(Node))
    monkeypatch.setattr(param_command.paramclient, "Client", fake_client)
    assert param_command.main(["--iface", "vcan0", "list"]) == 0
    out = capsys.readouterr().out
    assert "CANNODE_NODE_ID" in out.splitlines()[-1]
    f = tmp_path / "v.params"
    assert param_command.main(["--iface", "vcan0", "save", str(f)]) == 0
    assert "COM_DISARM_LAND" in f.read_text() and "CANNODE_NODE_ID" not in f.read_text()
