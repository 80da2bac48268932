"""The documentation: every relative link and image in README.md and docs/**/*.md points at an
existing file (and an anchor at an existing heading), and the README stays short.

Fast and offline: http(s) and mailto links are skipped.
"""

from __future__ import annotations

import re
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parent.parent
README_MAX_LINES = 250

DOC_FILES = sorted([REPO / "README.md", *(REPO / "docs").rglob("*.md")])

# [text](target) and ![alt](target); the target ends at whitespace or ")" (an optional
# "title" after it is ignored). Reference-style links are not used in these docs.
_LINK = re.compile(r"!?\[[^\]]*\]\(\s*<?([^)\s>]+)>?(?:\s+\"[^\"]*\")?\s*\)")
_FENCE = re.compile(r"^(```|~~~)")
_HEADING = re.compile(r"^(#{1,6})\s+(.*?)\s*#*\s*$")


def _strip_code(text: str, inline: bool = True) -> str:
    """The text without fenced code blocks and (``inline``) inline code spans: links there are
    examples, not links."""
    lines, in_fence = [], False
    for line in text.splitlines():
        if _FENCE.match(line.lstrip()):
            in_fence = not in_fence
            lines.append("")
            continue
        lines.append("" if in_fence else re.sub(r"`[^`]*`", "", line) if inline else line)
    return "\n".join(lines)


def _slug(heading: str) -> str:
    """GitHub's anchor for a heading: lower case, punctuation dropped, spaces to hyphens."""
    heading = re.sub(r"`|\*|_(?=\W)|(?<=\W)_", "", heading.strip().lower())
    heading = re.sub(r"\[([^\]]*)\]\([^)]*\)", r"\1", heading)
    heading = re.sub(r"[^\w\- ]", "", heading)
    return heading.replace(" ", "-")


def _anchors(path: Path) -> set[str]:
    anchors, seen = set(), {}
    for line in _strip_code(path.read_text(encoding="utf-8"), inline=False).splitlines():
        match = _HEADING.match(line)
        if match:
            slug = _slug(match.group(2))
            n = seen.get(slug, 0)
            seen[slug] = n + 1
            anchors.add(slug if n == 0 else f"{slug}-{n}")
    return anchors


def _links(path: Path) -> list[str]:
    return _LINK.findall(_strip_code(path.read_text(encoding="utf-8")))


def test_there_are_docs():
    names = {p.relative_to(REPO).as_posix() for p in DOC_FILES}
    assert {"README.md", "docs/model.md", "docs/experiments/index.md"} <= names


@pytest.mark.parametrize("doc", DOC_FILES, ids=lambda p: p.relative_to(REPO).as_posix())
def test_relative_links_and_images_resolve(doc: Path):
    broken = []
    for target in _links(doc):
        if re.match(r"^[a-z][a-z0-9+.-]*:", target, re.IGNORECASE):  # http:, https:, mailto:
            continue
        file_part, _, anchor = target.partition("#")
        resolved = (doc.parent / file_part).resolve() if file_part else doc
        if not resolved.exists():
            broken.append(f"{target}: no such file")
            continue
        if not resolved.is_relative_to(REPO):
            broken.append(f"{target}: outside the repository")
            continue
        if anchor and resolved.suffix == ".md" and anchor not in _anchors(resolved):
            broken.append(f"{target}: no heading #{anchor} in {resolved.relative_to(REPO)}")
    assert not broken, f"{doc.relative_to(REPO)}: " + "; ".join(broken)


def test_readme_is_at_most_250_lines():
    n = len((REPO / "README.md").read_text(encoding="utf-8").splitlines())
    assert n <= README_MAX_LINES, f"README.md has {n} lines (at most {README_MAX_LINES})"


def test_the_link_checker_sees_links_and_skips_code():
    text = "a [x](docs/a.md#b) ![i](f.png) `[no](c.md)`\n```\n[no](d.md)\n```\n[y](http://e)"
    assert _LINK.findall(_strip_code(text)) == ["docs/a.md#b", "f.png", "http://e"]
    assert _slug("The benchmark: `conditions`, statistics") == "the-benchmark-conditions-statistics"
    assert _slug("`make demo` and `make test`") == "make-demo-and-make-test"
    assert _slug("The paper's five experiments") == "the-papers-five-experiments"
