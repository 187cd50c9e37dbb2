"""One fact for the scripts that write generated tables into the docs: a page's text with the
body between a begin and an end marker replaced (design_table.py, timings_table.py,
magnet_drag.py)."""
import sys


def put(text, begin, end, body, page):
    """text with `body` between the markers `begin` and `end`; exits naming `page` without them."""
    if begin not in text or end not in text:
        sys.exit(f"{page} has no '{begin}' ... '{end}' markers")
    head, rest = text.split(begin, 1)
    _, tail = rest.split(end, 1)
    return f"{head}{begin}\n{body}\n{end}{tail}"
