"""The fleet run as one self-contained HTML page: a table per PX4 generation (release and
vehicle), sortable by agreement or by change with a few lines of inline JS, each flight's
timeline PNG inlined as a data: URI, and in a regression run the changed flights first, each
with its side-by-side PNG."""
import base64
import html as H
import os

from .. import outfile
from . import regress, table
from .names import shown


def esc(text):
    """HTML text of a name or reason: escaped as the table shows it (a byte that is not UTF-8
    would stop the page being written at all), then as HTML."""
    return H.escape(shown(text))

SORT_JS = r"""
function sortBy(th, numeric) {
  const tbl = th.closest('table'), body = tbl.tBodies[0], col = th.cellIndex;
  const dir = th.dataset.dir === 'asc' ? 'desc' : 'asc';
  for (const h of tbl.tHead.rows[0].cells) delete h.dataset.dir;
  th.dataset.dir = dir;
  const key = r => { const c = r.cells[col]; const v = c.dataset.v !== undefined ? c.dataset.v : c.textContent;
                     return numeric ? parseFloat(v) : v; };
  const rows = Array.from(body.rows);
  rows.sort((a, b) => { const x = key(a), y = key(b);
    const c = numeric ? ((isNaN(x) ? -1e18 : x) - (isNaN(y) ? -1e18 : y)) : String(x).localeCompare(String(y));
    return dir === 'asc' ? c : -c; });
  for (const r of rows) body.appendChild(r);
}
// page.html#sort=agree (or worst, change, log, status; ascending, or descending with a "-"
// before the name) opens the page sorted, which is also how the browser test checks the sort.
window.addEventListener('DOMContentLoaded', () => {
  const m = location.hash.match(/^#sort=(-?)(\w+)$/);
  if (!m) return;
  for (const th of document.querySelectorAll('th[data-key=' + m[2] + ']')) {
    th.dataset.dir = m[1] ? 'asc' : 'desc';   // the click turns it round
    th.click();
  }
});
"""

CSS = """
body { font-family: sans-serif; margin: 1.5em; color: #222; }
table { border-collapse: collapse; margin-bottom: 2em; }
th, td { border: 1px solid #bbb; padding: 3px 8px; text-align: left; vertical-align: top; }
th { background: #e8eef7; cursor: pointer; user-select: none; }
th[data-dir=asc]::after { content: " \\25B2"; } th[data-dir=desc]::after { content: " \\25BC"; }
td.num { text-align: right; font-variant-numeric: tabular-nums; }
tr.error td { background: #fde8e8; } tr.changed td { background: #fff6d8; } .warn { color: #a04000; }
img.tl { width: 480px; } img.side { width: 1000px; }
"""


def data_uri(path):
    try:
        with open(path, "rb") as f:
            return "data:image/png;base64," + base64.b64encode(f.read()).decode()
    except OSError:
        return None


def _img(path, cls):
    uri = data_uri(path) if path else None
    return f'<img class="{cls}" alt="{esc(os.path.basename(path))}" src="{uri}">' if uri else "-"


def _row(name, r, regression):
    c = table.summary_cells(r)
    ch = r.get("change")
    size = "" if ch is None else ("1e9" if ch["size_ms"] is None else f"{ch['size_ms']:.3f}")
    size_txt = "" if ch is None else ("appeared/vanished" if ch["size_ms"] is None else f"{ch['size_ms']:.1f} ms")
    cls = "error" if "error" in r else ("changed" if ch else "")
    cells = [f'<td>{esc(name)}</td>']
    if c is None:
        cells += ['<td class="num" data-v="NaN">-</td>', '<td>-</td>', '<td class="num" data-v="NaN">-</td>']
    else:
        worst = "NaN" if c["worst_ms"] is None else f"{c['worst_ms']:.3f}"
        worst_txt = "-" if c["worst_ms"] is None else f"{c['worst_ms']:.1f}"
        cells += [f'<td class="num" data-v="{c["agree"]:.6f}">{100 * c["agree"]:.2f}</td>',
                  f'<td>{c["px4"]}/{c["ours"]}/{c["matched"]}</td>',
                  f'<td class="num" data-v="{worst}">{worst_txt}</td>']
    if regression:
        cells.append(f'<td class="num" data-v="{size or "NaN"}">{esc(size_txt)}'
                     f'{"<br>" + esc(regress.describe(ch)) if ch else ""}</td>')
    status = f"error: {r['error']}" if "error" in r else ("reused" if r.get("reused") else "replayed")
    cells.append(f'<td>{esc(status)}' + "".join(f'<br><span class="warn">warning: {esc(w)}</span>'
                                                 for w in table.warnings(r)) + '</td>')
    cells.append(f'<td>{_img(r.get("png"), "tl")}</td>')
    return f'<tr class="{cls}" data-log="{esc(name)}">' + "".join(cells) + "</tr>"


def head(regression):
    return ('<thead><tr><th data-key="log" onclick="sortBy(this,false)">log</th>'
            '<th data-key="agree" onclick="sortBy(this,true)">landed agreement %</th>'
            '<th>PX4/ours/matched landed transitions</th>'
            '<th data-key="worst" onclick="sortBy(this,true)">worst offset ms</th>'
            + ('<th data-key="change" onclick="sortBy(this,true)">change</th>' if regression else '')
            + '<th data-key="status" onclick="sortBy(this,false)">status</th><th>timeline</th></tr></thead>')


def write(path, rows, changes=None, against=None, title="landd fleet replay"):
    parts = [f"<!doctype html><html><head><meta charset='utf-8'><title>{esc(title)}</title>",
             f"<style>{CSS}</style><script>{SORT_JS}</script></head><body>", f"<h1>{esc(title)}</h1>"]
    failed = sum(1 for r in rows.values() if "error" in r)
    parts.append(f"<p>{len(rows)} logs, {len(rows) - failed} replayed, {failed} failed"
                 + (f"; compared against {esc(against)}" if against else "") + ".</p>")
    if changes is not None:
        parts.append(f'<h2 id="changed">Changed flights ({len(changes)})</h2>')
        if changes:
            parts.append('<table class="changes">' + head(True) + "<tbody>")
            parts += [_row(n, rows[n], True) for n, _ in changes]
            parts.append("</tbody></table>")
            for n, ch in changes:
                if ch.get("png"):
                    parts.append(f"<h3>{esc(n)}</h3><p>{esc(regress.describe(ch))}</p>"
                                 + _img(ch["png"], "side"))
        else:
            parts.append("<p>No flight's landed or disarm timeline changed.</p>")
    groups = {}
    for n in sorted(rows):
        groups.setdefault(table.generation(rows[n]) if "error" not in rows[n] else "not replayed", []).append(n)
    changed = {n for n, _ in (changes or [])}
    regression = changes is not None
    for g in sorted(groups, key=lambda g: (g == "not replayed", g)):
        names = sorted(groups[g], key=lambda n: (n not in changed, n))   # changed flights first
        parts.append(f"<h2>{esc(g)} ({len(names)})</h2><table class='generation'>" + head(regression)
                     + "<tbody>")
        parts += [_row(n, rows[n], regression) for n in names]
        parts.append("</tbody></table>")
    parts.append("</body></html>")
    os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
    with outfile.replaced(path) as f:
        f.write("\n".join(parts))
    return path
