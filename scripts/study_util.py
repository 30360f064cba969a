"""What the study scripts (scripts/study_*.py) share: writing a file whole, and a generated block of a doc."""
import os
import sys


def write_whole(path, text):
    """Writes text to path through a temporary in the same folder, then renames it over (a doc or picture of the tree)."""
    tmp = path + ".tmp"
    with open(tmp, "w") as f:
        f.write(text)
    os.replace(tmp, path)


def replace_block(doc, name, lines, append=False):
    """Puts lines (which begin with `<!-- NAME:begin` and end with `<!-- NAME:end -->`) in place of doc's block of
    that name; a doc without the markers is an error, unless append, which adds the block at its end."""
    with open(doc) as f:
        text = f.read()
    begin, end = "<!-- %s:begin" % name, "<!-- %s:end -->" % name
    b, e = text.find(begin), text.find(end)
    if b < 0 or e < 0:
        if not append:
            sys.exit("%s: %s has no %s markers" % (os.path.basename(sys.argv[0]), doc, name))
        text = text.rstrip("\n") + "\n\n" + "\n".join(lines) + "\n"
    else:
        text = text[:b] + "\n".join(lines) + text[e + len(end):]
    write_whole(doc, text)
