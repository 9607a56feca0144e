#!/usr/bin/env python3
"""tools/check_include_dag.py on small trees: passes a DAG, fails on a cycle (naming both
includes of it) and on a core file including the wire format.

  include_dag_test.py CHECK_INCLUDE_DAG_PY
"""
import pathlib
import subprocess
import sys
import tempfile


def tree(root, files):
    for name, text in files.items():
        path = root / name
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(text)


def check(script, files):
    with tempfile.TemporaryDirectory() as tmp:
        root = pathlib.Path(tmp)
        tree(root, files)
        done = subprocess.run([sys.executable, script, str(root)], capture_output=True, text=True)
        return done.returncode, done.stdout


def main():
    script = sys.argv[1]
    failures = []
    dag = {"core/a/a.h": '#include "core/b/b.h"\n', "core/b/b.h": '#include "core/c/c.h"\n',
           "core/c/c.h": "#pragma once\n"}
    code, out = check(script, dag)
    if code != 0:
        failures.append(f"a DAG was refused:\n{out}")
    cycle = dict(dag, **{"core/c/c.cc": '#include "core/c/c.h"\n#include "core/a/a.h"\n'})
    code, out = check(script, cycle)
    if code != 1 or "include cycle" not in out or "core/c/c.cc:2" not in out:
        failures.append(f"a cycle a -> b -> c -> a was not reported (exit {code}):\n{out}")
    wire = dict(dag, **{"core/b/b.cc": '#include "shellsmooth/v1/smoothing.pb.h"\n'})
    code, out = check(script, wire)
    if code != 1 or "core/b/b.cc:1" not in out:
        failures.append(f"a core include of the wire format was not reported (exit {code}):\n{out}")
    for f in failures:
        print(f)
    print(f"{3 - len(failures)} of 3 checks passed")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
