"""YAML loading that keeps the position of every key and value and rejects duplicate keys."""
import os
import stat

import yaml

from .errors import SpecError


class Map(dict):
    """A mapping that remembers where each key and each value stood.

    Hashable by identity: a mapping written where a name belongs is then simply not found
    (`x in names`, `names.get(x)`) and reported as such, never a TypeError."""
    __hash__ = object.__hash__
    file = "<spec>"
    where = None            # position of the mapping itself
    key_at = None           # key -> (file, line, col)
    value_at = None         # key -> (file, line, col)


class Seq(list):
    __hash__ = object.__hash__          # as Map
    file = "<spec>"
    where = None
    item_at = None          # index -> (file, line, col)


def _pos(file, mark):
    return (file, mark.line + 1, mark.column + 1)


# libyaml's parser when PyYAML has it: the pure-Python one needs seconds for a large file.
_BASE_LOADER = getattr(yaml, "CSafeLoader", yaml.SafeLoader)


def _make_loader(file):
    class Loader(_BASE_LOADER):
        pass

    def construct_map(loader, node):
        m = Map()
        m.file, m.where, m.key_at, m.value_at = file, _pos(file, node.start_mark), {}, {}
        loader.flatten_mapping(node)
        for key_node, value_node in node.value:
            key = loader.construct_object(key_node, deep=True)
            if isinstance(key, bool) or key is None:
                # YAML 1.1 reads on/off/yes/no/true/false/null/~ as values, even as keys
                text = getattr(key_node, "value", "")
                raise SpecError(_pos(file, key_node.start_mark), str(text),
                                f"YAML reads the key {text!r} as {'null' if key is None else str(key).lower()}, not as a name: "
                                f"quote it ('{text}') or choose another name")
            if not isinstance(key, (str, int, float)):
                raise SpecError(_pos(file, key_node.start_mark), str(key), "keys must be plain names")
            key = str(key)
            if key in m:
                raise SpecError(_pos(file, key_node.start_mark), key,
                                f"duplicate key (first at line {m.key_at[key][1]})")
            m[key] = loader.construct_object(value_node, deep=True)
            m.key_at[key] = _pos(file, key_node.start_mark)
            m.value_at[key] = _pos(file, value_node.start_mark)
        return m

    def construct_seq(loader, node):
        s = Seq()
        s.file, s.where, s.item_at = file, _pos(file, node.start_mark), {}
        for i, item in enumerate(node.value):
            s.append(loader.construct_object(item, deep=True))
            s.item_at[i] = _pos(file, item.start_mark)
        return s

    Loader.add_constructor(yaml.resolver.BaseResolver.DEFAULT_MAPPING_TAG, construct_map)
    Loader.add_constructor(yaml.resolver.BaseResolver.DEFAULT_SEQUENCE_TAG, construct_seq)
    return Loader


# Deeper than any spec needs; PyYAML composes recursively, so deeper input would overflow
# Python's stack before it could be reported.
MAX_YAML_DEPTH = 32


def _check_events(text, display_name):
    """Refuses, before composing, what would make composing or walking the document
    explode: nesting deeper than MAX_YAML_DEPTH and aliases (one alias can stand for
    exponentially many nodes; the spec writes every value where it applies)."""
    depth = 0
    for ev in yaml.parse(text, Loader=_BASE_LOADER):
        if isinstance(ev, yaml.AliasEvent):
            raise SpecError(_pos(display_name, ev.start_mark), "<yaml>",
                            f"YAML alias *{ev.anchor}: aliases are not allowed in the spec; write the value out")
        if getattr(ev, "anchor", None):
            raise SpecError(_pos(display_name, ev.start_mark), "<yaml>",
                            f"YAML anchor &{ev.anchor}: anchors are not allowed in the spec; write the value out")
        if isinstance(ev, (yaml.MappingStartEvent, yaml.SequenceStartEvent)):
            depth += 1
            if depth > MAX_YAML_DEPTH:
                raise SpecError(_pos(display_name, ev.start_mark), "<yaml>",
                                f"nested deeper than {MAX_YAML_DEPTH} levels")
        elif isinstance(ev, (yaml.MappingEndEvent, yaml.SequenceEndEvent)):
            depth -= 1


def read_text(path, display_name):
    """The file's text; a SpecError for what is not a readable UTF-8 file."""
    try:
        mode = os.stat(path).st_mode
        if not (stat.S_ISREG(mode) or stat.S_ISDIR(mode)):  # a folder is reported below, by open
            # a FIFO or a device: reading it would block or never end
            raise SpecError((display_name, 0, 0), "<file>", "expected a file, found a FIFO or a device")
        with open(path, "rb") as f:
            data = f.read()
    except IsADirectoryError:
        raise SpecError((display_name, 0, 0), "<file>", "expected a file, found a directory") from None
    except OSError as e:
        raise SpecError((display_name, 0, 0), "<file>", f"cannot read: {e.strerror}") from None
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as e:
        line = data[:e.start].count(b"\n") + 1
        col = e.start - (data.rfind(b"\n", 0, e.start) + 1) + 1
        raise SpecError((display_name, line, col), "<file>",
                        f"not UTF-8: byte 0x{data[e.start]:02x} cannot start a character here") from None


def load(path, display_name, text=None):
    """Parse one YAML file; raises SpecError with the position of a syntax error."""
    if text is None:
        text = read_text(path, display_name)
    try:
        _check_events(text, display_name)
        data = yaml.load(text, Loader=_make_loader(display_name))  # noqa: S506 (SafeLoader subclass)
    except yaml.MarkedYAMLError as e:
        mark = e.problem_mark or e.context_mark
        where = _pos(display_name, mark) if mark else (display_name, 0, 0)
        raise SpecError(where, "<yaml>", f"YAML syntax: {e.problem or e.context}") from None
    except yaml.reader.ReaderError as e:  # a character YAML does not allow: no mark, a position
        line = text.count("\n", 0, e.position) + 1
        col = e.position - (text.rfind("\n", 0, e.position) + 1) + 1
        raise SpecError((display_name, line, col), "<yaml>",
                        f"YAML: character #x{e.character:04x}: {e.reason}") from None
    except yaml.YAMLError as e:
        raise SpecError((display_name, 0, 0), "<yaml>", f"YAML: {e}") from None
    return data
