"""landparam's reply waits: a node stores a set before it answers (on flash after an erase:
two on the firmware with secured sets), so a set waits SET_REPLY_TIMEOUT_S for its reply
before it is sent again, a read REPLY_TIMEOUT_S, and --timeout sets both. A fake bus answers
each request after a delay, from the spec's own reply layout."""
import time

import pytest
from param_replies import reply_to, request_of  # tests/common

from landtools import paramclient, secure
from landtools.commands import param as param_command


class SlowNode:
    """A bus on which every request is answered `delay` s after it was sent; a set's reply
    signed with the client's key, as a node with secured sets signs it."""

    def __init__(self, client, delay, key=None):
        self.client, self.delay, self.key, self.requests, self.pending = client, delay, key, [], []
        self.fv = 0

    def send(self, m):
        v = request_of(self.client, m)
        if v is None:
            return
        self.requests.append(v)
        rep = self.client.rep
        data = reply_to(self.client, v, "ok", 1.5)
        due = time.monotonic() + self.delay
        self.pending.append((due, rep.frame_id, data))
        if self.key is not None and int(v["op"]) == self.client._op("set"):
            lay = self.client.layouts["set_reply"]
            self.fv += 1
            self.pending.append((due, lay.auth_id, secure.auth_frame(self.key, lay, rep.frame_id, data, self.fv)))

    def recv(self, timeout=None):
        import can
        if not self.pending:
            time.sleep(timeout or 0)
            return None
        due, can_id, data = self.pending[0]
        wait = due - time.monotonic()
        if wait > (timeout or 0):
            time.sleep(timeout or 0)
            return None
        time.sleep(max(0.0, wait))
        self.pending.pop(0)
        return can.Message(arbitration_id=can_id, is_extended_id=False, data=data)


@pytest.fixture
def key_file(tmp_path):
    k = tmp_path / "vehicle.key"
    secure.generate(k)
    return k


def client(delay, key_file=None, **kw):
    c = paramclient.Client(None, key_file=key_file, **kw)
    c.bus = SlowNode(c, delay, secure.read_key(key_file) if key_file is not None else None)
    return c


def test_a_set_waits_for_a_node_that_stores_it_first(key_file):
    c = client(paramclient.REPLY_TIMEOUT_S * 2, key_file)
    r = c.set("COM_DISARM_LAND", 1.5)
    assert r.ok and len(c.bus.requests) == 1, f"{len(c.bus.requests)} requests for one slow set"


def test_a_read_waits_the_short_time_and_asks_again():
    c = client(paramclient.REPLY_TIMEOUT_S * 1.5)
    r = c.get("COM_DISARM_LAND")
    assert r.ok and len(c.bus.requests) == 2, f"{len(c.bus.requests)} requests: the read should have been sent again"


def test_a_given_timeout_is_the_wait_of_both(key_file):
    # Replies to a request count on a later try too (the same sequence number): later than all.
    c = client(0.2 * paramclient.RETRIES + 0.2, key_file, reply_timeout=0.2)
    with pytest.raises(paramclient.ProtocolError, match="after 3 tries"):
        c.set("COM_DISARM_LAND", 1.5)
    assert len(c.bus.requests) == paramclient.RETRIES


def test_landparam_refuses_a_timeout_of_zero(capsys):
    with pytest.raises(SystemExit) as e:
        param_command.main(["--timeout", "0", "get", "COM_DISARM_LAND"])
    assert e.value.code == 2 and "--timeout 0: must be more than 0 s" in capsys.readouterr().err
