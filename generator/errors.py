"""Spec errors carry file:line:column and the key path, printed one per line."""


class SpecError(Exception):
    def __init__(self, where, key, message):
        super().__init__(message)
        self.where = where          # (file, line, column), 1-based; or None
        self.key = key              # dotted key path, e.g. "parameters.LNDMC_TRIG_TIME.default"
        self.message = message

    def __str__(self):
        f, line, col = self.where if self.where else ("<spec>", 0, 0)
        return f"{f}:{line}:{col}: {_visible(self.key, space=False)}: {_visible(self.message, space=True)}"


def _visible(text, space):
    """One line, and a key without blanks: a name from the spec may hold anything."""
    return "".join(c if c.isprintable() and (space or not c.isspace()) else f"\\x{ord(c):02x}" for c in str(text))


class SpecErrors(Exception):
    """Every error found in one pass, in file order."""

    def __init__(self, errors):
        super().__init__("\n".join(str(e) for e in errors))
        self.errors = errors


class Collector:
    def __init__(self):
        self.errors = []

    def add(self, where, key, message):
        self.errors.append(SpecError(where, key, message))

    def raise_if_any(self):
        if self.errors:
            seen, unique = set(), []
            for e in self.errors:
                if str(e) not in seen:
                    seen.add(str(e))
                    unique.append(e)
            unique.sort(key=lambda e: (e.where or ("", 0, 0)))
            raise SpecErrors(unique)
