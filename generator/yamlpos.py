"""YAML loading that keeps the position of every key and value and rejects duplicate keys."""
import yaml

from .errors import SpecError


class Map(dict):
    """A mapping that remembers where each key and each value stood."""
    file = "<spec>"
    where = None            # position of the mapping itself
    key_at = None           # key -> (file, line, col)
    value_at = None         # key -> (file, line, col)


class Seq(list):
    file = "<spec>"
    where = None
    item_at = None          # index -> (file, line, col)


def _pos(file, mark):
    return (file, mark.line + 1, mark.column + 1)


def _make_loader(file):
    class Loader(yaml.SafeLoader):
        pass

    def construct_map(loader, node):
        m = Map()
        m.file, m.where, m.key_at, m.value_at = file, _pos(file, node.start_mark), {}, {}
        loader.flatten_mapping(node)
        for key_node, value_node in node.value:
            key = loader.construct_object(key_node, deep=True)
            if not isinstance(key, (str, int, float, bool)) or isinstance(key, bool):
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


def load(path, display_name):
    """Parse one YAML file; raises SpecError with the position of a syntax error."""
    with open(path, encoding="utf-8") as f:
        text = f.read()
    try:
        data = yaml.load(text, Loader=_make_loader(display_name))  # noqa: S506 (SafeLoader subclass)
    except yaml.MarkedYAMLError as e:
        mark = e.problem_mark or e.context_mark
        where = _pos(display_name, mark) if mark else (display_name, 0, 0)
        raise SpecError(where, "<yaml>", f"YAML syntax: {e.problem or e.context}") from None
    except yaml.YAMLError as e:
        raise SpecError((display_name, 0, 0), "<yaml>", f"YAML: {e}") from None
    return data
