"""Comments in the text formats the importers read."""


def before_comment(text: str, marker: str) -> str:
    """`text` up to its first `marker` outside a single-quoted string (PSS/E RAW '/', MATPOWER
    '%'), all of it when there is none."""
    quoted = False
    for i, c in enumerate(text):
        if c == "'":
            quoted = not quoted
        elif c == marker and not quoted:
            return text[:i]
    return text
