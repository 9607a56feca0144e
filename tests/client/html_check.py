#!/usr/bin/env python3
"""Checks a page written by shellsmooth (client/html_report.h) with Python's html.parser.

    html_check.py PAGE.html [--expect-svg N]

Fails (exit 1, naming the line) when an end tag does not close the element open at that point,
an element is left open, a self-closing tag appears outside <svg>, the page has a <script>, or
anything is loaded from elsewhere (src / href / xlink:href / url() to another host, <link>,
@import). Prints the counts of elements found.
"""
import re
import sys
from html.parser import HTMLParser

VOID = {"meta", "link", "br", "img", "hr", "input", "wbr", "area", "base", "col", "source"}


class Checker(HTMLParser):
    def __init__(self):
        super().__init__(convert_charrefs=True)
        self.stack = []
        self.errors = []
        self.counts = {}
        self.style = []

    def where(self):
        return "line %d" % self.getpos()[0]

    def external(self, tag, attrs):
        for name, value in attrs:
            if name in ("src", "href", "xlink:href", "srcset", "action") and value is not None:
                if re.match(r"^\s*([a-z][a-z0-9+.-]*:|//)", value, re.I) and not value.startswith(
                        "#"):
                    self.errors.append("%s: <%s %s=%r> points elsewhere" %
                                       (self.where(), tag, name, value))
            if name == "style" and value and "url(" in value:
                self.errors.append("%s: url() in a style attribute" % self.where())

    def handle_starttag(self, tag, attrs):
        self.counts[tag] = self.counts.get(tag, 0) + 1
        if tag == "script":
            self.errors.append("%s: <script>" % self.where())
        if tag in ("link", "iframe", "object", "embed"):
            self.errors.append("%s: <%s>" % (self.where(), tag))
        self.external(tag, attrs)
        if tag not in VOID:
            self.stack.append((tag, self.where()))

    def handle_startendtag(self, tag, attrs):
        self.counts[tag] = self.counts.get(tag, 0) + 1
        self.external(tag, attrs)
        if tag not in VOID and not any(t == "svg" for t, _ in self.stack):
            self.errors.append("%s: self-closing <%s/> outside <svg>" % (self.where(), tag))

    def handle_endtag(self, tag):
        if tag in VOID:
            return
        if not self.stack:
            self.errors.append("%s: </%s> closes nothing" % (self.where(), tag))
            return
        open_tag, opened = self.stack.pop()
        if open_tag != tag:
            self.errors.append("%s: </%s> closes <%s> of %s" % (self.where(), tag, open_tag, opened))

    def handle_data(self, data):
        if self.stack and self.stack[-1][0] == "style":
            self.style.append(data)


def main():
    if len(sys.argv) < 2:
        print(__doc__)
        return 2
    with open(sys.argv[1], encoding="utf-8") as f:
        text = f.read()
    checker = Checker()
    checker.feed(text)
    checker.close()
    for tag, opened in checker.stack:
        checker.errors.append("<%s> of %s never closed" % (tag, opened))
    css = "".join(checker.style)
    if "@import" in css or re.search(r"url\(\s*['\"]?(https?:|//)", css):
        checker.errors.append("the style sheet loads something from elsewhere")
    if not text.startswith("<!DOCTYPE html>"):
        checker.errors.append("no <!DOCTYPE html> first")
    if "--expect-svg" in sys.argv:
        want = int(sys.argv[sys.argv.index("--expect-svg") + 1])
        if checker.counts.get("svg", 0) != want:
            checker.errors.append("%d <svg>, expected %d" % (checker.counts.get("svg", 0), want))
    for e in checker.errors:
        print("%s: %s" % (sys.argv[1], e))
    print("elements: " + ", ".join("%s %d" % kv for kv in sorted(checker.counts.items())))
    return 1 if checker.errors else 0


if __name__ == "__main__":
    sys.exit(main())
