"""Fake parameter nodes for landparam's client tests: the request a frame carries and the
reply a node would give, both in the spec's own layout (the client's req/rep messages)."""


def request_of(client, m):
    """The decoded parameter request in frame m, or None for any other frame."""
    if m.arbitration_id != client.req.frame_id:
        return None
    return client.req.decode(bytes(m.data), decode_choices=False)


def reply_to(client, v, status, value):
    """The reply payload to request v: its op, seq and index, `status` by name, `value`."""
    rep = client.rep
    code = next(k for k, n in rep.get_signal_by_name("status").choices.items() if str(n) == status)
    fields = {s.name: 0 for s in rep.signals}
    fields.update(op=int(v["op"]), seq=int(v["seq"]), index=int(v["index"]), status=int(code), value=value)
    return rep.encode(fields, strict=False)
