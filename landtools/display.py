"""Text from outside (a file name, a log's own strings) as a terminal, a table, an HTML page or
a plot title may show it."""


def shown(text):
    """text as a terminal, a table, a page or a plot title may show it: a byte that was not
    UTF-8 (decoded as a lone surrogate) as \\xNN, a newline, an escape or any other character
    that is not printable as its escape, so a name cannot move the cursor or break a row."""
    out = []
    for ch in str(text):
        o = ord(ch)
        if 0xDC80 <= o <= 0xDCFF:
            out.append(f"\\x{o - 0xDC00:02x}")
        elif ch.isprintable():
            out.append(ch)
        elif ch in "\n\r\t":
            out.append({"\n": "\\n", "\r": "\\r", "\t": "\\t"}[ch])
        elif o < 0x100:
            out.append(f"\\x{o:02x}")
        else:
            out.append(f"\\u{o:04x}" if o < 0x10000 else f"\\U{o:08x}")
    return "".join(out)
