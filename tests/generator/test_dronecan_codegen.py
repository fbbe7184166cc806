"""The DroneCAN codec generator's choices for the node's flash (issue 22 §7), each checked
apart: tests/dronecan runs the shipped spec's codecs byte for byte against the dronecan
package, and these are the cases that spec does not reach."""
import os
from types import SimpleNamespace as NS

from conftest import GEN
from generator.dronecan import OutField, Read, Skip, _fixed_prefix, _place, _widths
from generator.render import version_parts


def test_version_parts_are_the_leading_numbers_of_the_first_two_parts():
    assert version_parts("0.1.0") == (0, 1)
    assert version_parts("1.2rc3") == (1, 2)
    assert version_parts("1rc.5") == (1, 0)      # a part that goes on past its digits ends it
    assert version_parts(".5") == (0, 5)
    assert version_parts("12") == (12, 0)
    assert version_parts("300.7") == (255, 7)    # GetNodeInfo's fields are uint8


def test_one_length_check_covers_the_reads_before_the_first_variable_array():
    steps = [Skip(264), Read("v1", "a", "float", 32), Read("v2", "b", "float", 32), Skip(6),
             Read("v3", "s", "uint", 2), Read("v4", "n", "int", 14, "prefix", 5, 20), Read("v5", "t", "uint", 8)]
    assert _fixed_prefix(steps) == 264 + 32 + 32 + 6 + 2
    assert [s.fixed for s in steps if isinstance(s, Read)] == [True, True, True, False, False]
    assert _fixed_prefix([Read("v1", "cmd", "int", 14, "tail", 5, 20)]) == 0


def _dc(inputs=(), outputs=()):
    return NS(inputs=[NS(steps=list(s)) for s in inputs], outputs=[NS(fields=list(f)) for f in outputs])


def test_codec_arithmetic_is_32_bit_unless_a_bound_field_needs_64():
    assert _widths(_dc([[Read("v", "x", "float", 32), Read("w", "c", "int", 14, "tail", 5, 20)]])) == (32, 32)
    assert _widths(_dc([[Read("v", "lat", "int", 37)]])) == (64, 64)
    assert _widths(_dc([[Read("v", "n", "uint", 32)]])) == (32, 64)   # its values above 2^31 as integers
    assert _widths(_dc([], [[OutField("t", "uint", 56, "uint64_t", False, "node.x")]])) == (64, 64)
    # a skipped array's element size is no read
    assert _widths(_dc([[Read("v", "a", "skip", 100, "prefix", 4, 10)]])) == (32, 32)


def test_output_fields_within_a_byte_or_of_whole_bytes_are_stored_directly():
    fields = [OutField("a", "bool", 1, "bool", False, "s"), OutField("", "void", 2, "", False, "", True),
              OutField("b", "uint", 5, "uint8_t", False, "s"), OutField("c", "uint", 16, "uint16_t", False, "s"),
              OutField("d", "uint", 3, "uint8_t", False, "s"), OutField("e", "uint", 12, "uint16_t", False, "s")]
    _place(fields)
    assert [(f.at, f.fast) for f in fields] == [(0, "byte"), (1, ""), (3, "byte"), (8, "bytes"), (24, "byte"),
                                                 (27, "")]


def test_the_shipped_codecs_need_no_64_bit_arithmetic_nor_the_bit_loop_encoder():
    with open(os.path.join(GEN, "landd_dronecan.c")) as f:
        text = f.read()
    assert "typedef uint32_t landd_dc_raw_t;" in text and "typedef int32_t landd_dc_int_t;" in text
    assert "landd_dc_put(" not in text
