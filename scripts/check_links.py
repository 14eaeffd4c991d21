#!/usr/bin/env python3
# Usage: python3 scripts/check_links.py [--quoted] [FILE.md ...]   (default: README.md, CHANGELOG.md, docs/*.md; exit 1 on a broken link)
"""Check that every relative Markdown link resolves: the file exists, and a
#fragment names a heading of it (GitHub's anchors). With --quoted, prose
references of the form `docs/X.md, "Heading"` are checked too: the quoted
text must begin a heading of X.md, or a paragraph's bold label there
(case-insensitive)."""

import argparse
import re
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
LINK = re.compile(r"!?\[(?:[^\]\\]|\\.)*\]\(\s*<?([^)\s>]+)>?(?:\s+\"[^\"]*\")?\s*\)")
QUOTED = re.compile(r"((?:docs/)?[\w./-]+\.md),? \"([^\"]+)\"")
HEADING = re.compile(r"^(#{1,6})\s+(.*?)\s*#*\s*$")
FENCE = re.compile(r"^\s*(```|~~~)")


def prose_lines(text):
    """(line number, line) outside fenced code blocks, inline code removed."""
    fenced = False
    for n, line in enumerate(text.splitlines(), 1):
        if FENCE.match(line):
            fenced = not fenced
            continue
        if not fenced:
            yield n, re.sub(r"`[^`]*`", "", line)


def heading_texts(path, labels=False):
    """Each heading's text, inline markup as GitHub renders it (no backticks);
    with labels, also each paragraph's leading bold label (**Label**)."""
    fenced = False
    out = []
    for line in path.read_text(encoding="utf-8").splitlines():
        if FENCE.match(line):
            fenced = not fenced
            continue
        m = None if fenced else HEADING.match(line)
        if not m and labels and not fenced:
            m = re.match(r"^(\*\*)(.+?)\*\*", line)
        if m:
            text = m.group(2).replace("`", "")
            text = re.sub(r"\[([^\]]*)\]\([^)]*\)", r"\1", text)  # [t](u) -> t
            out.append(text)
    return out


def slug(text):
    """GitHub's anchor: lower case, punctuation but '-' and '_' dropped, spaces to '-'."""
    s = text.strip().lower()
    s = re.sub(r"[^\w\- ]", "", s)
    return s.replace(" ", "-")


def anchors(path, cache={}):
    if path not in cache:
        seen = {}
        found = set()
        for h in heading_texts(path):
            base = slug(h)
            k = seen.get(base, 0)
            found.add(base if k == 0 else f"{base}-{k}")
            seen[base] = k + 1
        cache[path] = found
    return cache[path]


def check_file(md, quoted):
    errors = []
    text = md.read_text(encoding="utf-8")
    rel = md.relative_to(ROOT)
    for n, line in prose_lines(text):
        for target in LINK.findall(line):
            if re.match(r"^[a-z][a-z0-9+.-]*:", target, re.I):  # http:, mailto:, ...
                continue
            path_part, _, frag = target.partition("#")
            dest = (md.parent / path_part).resolve() if path_part else md
            if not dest.exists():
                errors.append(f"{rel}:{n}: {target}: no such file")
                continue
            if frag and dest.suffix == ".md" and frag.lower() not in anchors(dest):
                errors.append(f"{rel}:{n}: {target}: no heading with anchor #{frag} in {dest.relative_to(ROOT)}")
        if not quoted:
            continue
        for name, title in QUOTED.findall(line):
            candidates = [ROOT / name, md.parent / name, ROOT / "docs" / name]
            dest = next((c for c in candidates if c.is_file()), None)
            if dest is None:
                continue  # a name in prose, not a path we can check
            want = title.strip().lower()
            if not any(h.lower().startswith(want) for h in heading_texts(dest, labels=True)):
                errors.append(f"{rel}:{n}: {name}, \"{title}\": no heading or bold label of {dest.relative_to(ROOT)} begins so")
    return errors


def main():
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--quoted", action="store_true", help='also check `X.md, "Heading"` references in prose')
    ap.add_argument("files", nargs="*", type=Path)
    args = ap.parse_args()
    files = [f.resolve() for f in args.files] or [ROOT / "README.md", ROOT / "CHANGELOG.md", *sorted((ROOT / "docs").glob("*.md"))]
    errors = []
    for f in files:
        if f.exists():
            errors += check_file(f, args.quoted)
    for e in errors:
        print(e)
    print(f"check_links: {len(files)} files, {len(errors)} broken", file=sys.stderr)
    return 1 if errors else 0


if __name__ == "__main__":
    sys.exit(main())
