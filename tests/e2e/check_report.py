#!/usr/bin/env python3
"""Checks a `pipeflow report` HTML file: it parses (html.parser, every opened element closed in
order, except void elements), it loads nothing from outside (no http(s) src or href, no script),
and every embedded image is a data:image/png;base64 URI that decodes to a PNG (signature, IHDR
chunk with a plausible size). Prints what it found; exit 1 on the first problem.
Usage: check_report.py REPORT.html [MIN_IMAGES] [TEXT ...]  (each TEXT must occur in the file)"""
import base64
import struct
import sys
from html.parser import HTMLParser

VOID = {"meta", "img", "br", "hr", "link", "input", "col", "source", "wbr", "area", "base"}


class Checker(HTMLParser):
    def __init__(self):
        super().__init__(convert_charrefs=True)
        self.stack, self.images, self.problems, self.tags = [], [], [], {}

    def handle_starttag(self, tag, attrs):
        self.tags[tag] = self.tags.get(tag, 0) + 1
        a = dict(attrs)
        if tag == "script":
            self.problems.append("a <script> element")
        for key in ("src", "href"):
            v = a.get(key) or ""
            if v.startswith(("http:", "https:", "//")):
                self.problems.append(f"<{tag} {key}={v[:60]}>: loads from the network")
        if tag == "img":
            self.images.append(a.get("src") or "")
        if tag not in VOID:
            self.stack.append((tag, self.getpos()))

    def handle_startendtag(self, tag, attrs):
        self.handle_starttag(tag, attrs)
        if tag not in VOID:
            self.stack.pop()

    def handle_endtag(self, tag):
        if not self.stack or self.stack[-1][0] != tag:
            self.problems.append(f"</{tag}> at line {self.getpos()[0]} closes {self.stack[-1] if self.stack else 'nothing'}")
            return
        self.stack.pop()


def check_png(uri, k):
    prefix = "data:image/png;base64,"
    if not uri.startswith(prefix):
        return f"image {k}: not a PNG data URI: {uri[:40]}"
    try:
        data = base64.b64decode(uri[len(prefix):], validate=True)
    except Exception as e:  # noqa: BLE001 - any decoding error is the finding
        return f"image {k}: base64 does not decode: {e}"
    if data[:8] != b"\x89PNG\r\n\x1a\n":
        return f"image {k}: no PNG signature"
    length, kind = struct.unpack(">I4s", data[8:16])
    if kind != b"IHDR" or length != 13:
        return f"image {k}: first chunk is not IHDR"
    w, h = struct.unpack(">II", data[16:24])
    if not (100 <= w <= 10000 and 100 <= h <= 10000):
        return f"image {k}: implausible size {w} x {h}"
    print(f"image {k}: PNG {w} x {h}, {len(data)} bytes")
    return None


def main():
    path = sys.argv[1]
    min_images = int(sys.argv[2]) if len(sys.argv) > 2 else 1
    text = open(path, encoding="utf-8").read()
    c = Checker()
    c.feed(text)
    c.close()
    if c.stack:
        c.problems.append(f"unclosed elements: {c.stack[:5]}")
    if not text.lstrip().lower().startswith("<!doctype html>"):
        c.problems.append("no <!DOCTYPE html>")
    for k, uri in enumerate(c.images):
        p = check_png(uri, k)
        if p:
            c.problems.append(p)
    if len(c.images) < min_images:
        c.problems.append(f"{len(c.images)} images, expected at least {min_images}")
    for t in sys.argv[3:]:
        if t not in text:
            c.problems.append(f"text not found: {t}")
    for p in c.problems:
        print("FAIL:", p)
    print(f"{len(c.images)} images, {c.tags.get('table', 0)} tables, {len(text)} characters")
    return 1 if c.problems else 0


if __name__ == "__main__":
    sys.exit(main())
