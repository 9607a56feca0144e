"""What the server test scripts share: named checks that are counted rather than aborting, and
reading a file's bytes. A script exits 1 when FAILURES is not empty."""

FAILURES = []


def check(cond, what):
    print(("ok   " if cond else "FAIL ") + what, flush=True)
    if not cond:
        FAILURES.append(what)


def read(path):
    with open(path, "rb") as f:
        return f.read()
