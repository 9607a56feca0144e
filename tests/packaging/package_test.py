#!/usr/bin/python3
"""Packaging tests: what `cmake --install`, `cpack -G DEB` and `pip install ./client/python`
produce, used the way a user would use it (tests/packaging/CMakeLists.txt passes the paths).

usage: package_test.py MODE --build BUILD --source SOURCE [--cmake ...] [...]
  install         cmake --install BUILD into BUILD/packaging/prefix (afresh): the programs and
                  no test binary, every core header at its tree path, the module libraries,
                  the CMake package, relocatable (no build or source path in it)
  cpp_example     examples/cpp configured and built from an empty folder against that prefix,
                  run on the bundled sample: failing counts before / after, the same as the
                  installed CLI's, and its output mesh has the quality it reports
  proto_consumer  tests/packaging/proto_consumer (COMPONENTS proto) likewise: options from
                  JSON reach the smoother, the report comes back as JSON
  deb             cpack -G DEB: control fields, the two programs and nothing else, Depends
                  only installable runtime packages (no -dev) covering every shared library
                  the programs load; extracted with dpkg -x, the programs run (--help, a smooth)
                  with LD_LIBRARY_PATH unset
  python          pip install --no-build-isolation --no-index --target into a scratch folder
                  (stubs generated at install), the real shellsmooth-server on 127.0.0.1:0,
                  client/python/examples/smooth_case.py against it on the bundled sample
Exits 0 when every check passes, 1 otherwise (each check printed as ok / FAIL).
"""

import argparse
import json
import os
import re
import shutil
import signal
import subprocess
import sys

FAILURES = []


def check(cond, what):
    print(("ok   " if cond else "FAIL ") + what, flush=True)
    if not cond:
        FAILURES.append(what)
    return cond


def run(cmd, timeout=600, **kwargs):
    """Runs cmd; returns the CompletedProcess (text). Prints the command and, on failure, its
    output tail."""
    print("$ " + " ".join(cmd), flush=True)
    r = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout, **kwargs)
    if r.returncode != 0:
        print(f"  exit {r.returncode}\n  stdout: {r.stdout[-2000:]}\n  stderr: {r.stderr[-2000:]}")
    return r


def clean_env(**extra):
    """The environment without variables that would let a test see the build or source tree
    (LD_LIBRARY_PATH, PYTHONPATH, CMAKE_PREFIX_PATH)."""
    env = {k: v for k, v in os.environ.items()
           if k not in ("LD_LIBRARY_PATH", "PYTHONPATH", "CMAKE_PREFIX_PATH", "PYTHONHOME")}
    env.update(extra)
    return env


def fresh_dir(path):
    shutil.rmtree(path, ignore_errors=True)
    os.makedirs(path)
    return path


def sample_file(args, stem):
    """tests/data/smoke_bent_strip/<stem>.msh, or .msh.gz where only that is bundled."""
    base = os.path.join(args.source, "tests", "data", "smoke_bent_strip", stem)
    for candidate in (base + ".msh", base + ".msh.gz"):
        if os.path.exists(candidate):
            return candidate
    raise SystemExit(f"no {base}.msh or .msh.gz")


def failing_table(text):
    """{metric: (failing_before, failing_after)} from the examples' table rows
    `<metric> <threshold> <failing_before> <failing_after>`."""
    rows = {}
    for line in text.splitlines():
        m = re.fullmatch(r"([a-z_]+)\s+(\S+)\s+(\d+)\s+(\d+)", line.strip())
        if m:
            rows[m.group(1)] = (int(m.group(3)), int(m.group(4)))
    return rows


def check_smoothing_table(out, who):
    """The invariants of a default (global) smoothing of the sample in an example's output."""
    table = failing_table(out)
    check("distortion" in table and "taper" in table, f"{who}: failing table printed "
          f"({len(table)} metrics)")
    if "distortion" in table:
        before, after = table["distortion"]
        check(after <= before, f"{who}: distortion failing {before} -> {after}")
    check(sum(a for _, a in table.values()) <= sum(b for b, _ in table.values()),
          f"{who}: failing summed over metrics not higher after")
    m = re.search(r"inverted after (\d+)", out)
    check(m is not None and m.group(1) == "0", f"{who}: no element inverted after")
    m = re.search(r"t_total ([0-9.]+) s", out)
    check(m is not None and float(m.group(1)) > 0, f"{who}: t_total printed")
    return table


def cli_failing(args, cli, out_mesh, report_json):
    """Failing counts (before, after) per metric of the CLI smoothing the sample by default."""
    r = run([cli, "smooth", "--geometry", sample_file(args, "geometry"),
             "--mesh", sample_file(args, "mesh"), "-o", out_mesh, "--report", report_json, "-q"],
            env=clean_env())
    if not check(r.returncode == 0, f"{cli} smooth on the sample"):
        return {}
    with open(report_json, encoding="utf-8") as f:
        report = json.load(f)
    return {name: (report["before"]["metrics"][name]["failing"], summary["failing"])
            for name, summary in report["after"]["metrics"].items()}


def check_prefix_free(path, args, what):
    """No file of the CMake package may point into the build or source tree."""
    bad = []
    for dirpath, _, files in os.walk(path):
        for name in files:
            with open(os.path.join(dirpath, name), encoding="utf-8", errors="replace") as f:
                text = f.read()
            for tree in (os.path.realpath(args.build), os.path.realpath(args.source)):
                if tree in text:
                    bad.append(f"{name} names {tree}")
    check(not bad, f"{what}: relocatable" + (": " + "; ".join(bad) if bad else ""))


# ---- install ----

def test_install(args):
    prefix = os.path.join(args.build, "packaging", "prefix")
    shutil.rmtree(prefix, ignore_errors=True)
    r = run([args.cmake, "--install", args.build, "--prefix", prefix])
    if not check(r.returncode == 0, "cmake --install"):
        return
    programs = sorted(os.listdir(os.path.join(prefix, "bin")))
    check(programs == ["shellsmooth", "shellsmooth-server"], f"bin/: {programs}")

    include = os.path.join(prefix, "include", "shellsmooth")
    missing, extra = [], []
    core = os.path.join(args.source, "core")
    for dirpath, _, files in os.walk(core):
        for name in files:
            if name.endswith(".h"):
                rel = os.path.relpath(os.path.join(dirpath, name), args.source)
                if not os.path.isfile(os.path.join(include, rel)):
                    missing.append(rel)
    for dirpath, _, files in os.walk(include):
        extra += [os.path.join(dirpath, n) for n in files if not n.endswith(".h")]
    check(not missing, f"every core/**.h installed under include/shellsmooth "
          f"(missing: {missing[:5]})")
    check(not extra, f"only headers under include/shellsmooth (other: {extra[:5]})")
    for proto in sorted(os.listdir(os.path.join(args.source, "proto", "shellsmooth", "v1"))):
        if proto.endswith(".proto"):
            stem = os.path.join(include, "shellsmooth", "v1", proto[:-len(".proto")])
            check(os.path.isfile(stem + ".pb.h") and os.path.isfile(stem + ".grpc.pb.h"),
                  f"shellsmooth/v1/{proto[:-6]}.pb.h and .grpc.pb.h installed")
    for name in os.listdir(os.path.join(args.source, "proto", "convert")):
        if name.endswith(".h"):
            check(os.path.isfile(os.path.join(include, "proto", "convert", name)),
                  f"proto/convert/{name} installed")

    libdir = os.path.join(prefix, args.libdir)
    for lib in args.libraries.split(","):
        check(os.path.isfile(os.path.join(libdir, lib)), f"{args.libdir}/{lib} installed")
    package = os.path.join(libdir, "cmake", "shellsmooth")
    for name in ("shellsmooth-config.cmake", "shellsmooth-config-version.cmake",
                 "shellsmooth-core-targets.cmake", "shellsmooth-proto-targets.cmake"):
        check(os.path.isfile(os.path.join(package, name)), f"cmake package: {name}")
    check_prefix_free(package, args, "cmake package")

    r = run([os.path.join(prefix, "bin", "shellsmooth"), "--version"], env=clean_env())
    check(r.returncode == 0 and args.version in r.stdout,
          f"installed shellsmooth --version: {r.stdout.strip()}")


# ---- consumers of the installed prefix ----

def build_consumer(args, project_dir, name):
    """Configures and builds project_dir from an empty folder against the installed prefix;
    returns the folder, or None."""
    prefix = os.path.join(args.build, "packaging", "prefix")
    work = fresh_dir(os.path.join(args.build, "packaging", name))
    build = os.path.join(work, "build")
    configure = [args.cmake, "-S", project_dir, "-B", build, "-G", args.generator,
                 f"-DCMAKE_PREFIX_PATH={prefix}", "-DCMAKE_BUILD_TYPE=Release",
                 f"-DCMAKE_CXX_COMPILER={args.cxx}", "-DCMAKE_EXPORT_COMPILE_COMMANDS=ON"]
    if args.cxx_flags:
        configure += [f"-DCMAKE_CXX_FLAGS={args.cxx_flags}",
                      f"-DCMAKE_EXE_LINKER_FLAGS={args.cxx_flags}"]
    if not check(run(configure, env=clean_env()).returncode == 0, f"{name}: configure"):
        return None
    if not check(run([args.cmake, "--build", build], env=clean_env()).returncode == 0,
                 f"{name}: build"):
        return None
    # It compiled against the prefix alone: no include path into this build or source tree.
    with open(os.path.join(build, "compile_commands.json"), encoding="utf-8") as f:
        commands = json.load(f)
    leaks = []
    for c in commands:
        for flag in re.findall(r"(?:-I|-isystem )\s*(\S+)", c["command"]):
            path = os.path.realpath(flag)
            if (path.startswith(os.path.realpath(args.build) + os.sep)
                    and not path.startswith(os.path.realpath(prefix))) or \
                    path.startswith(os.path.realpath(os.path.join(args.source, "core"))):
                leaks.append(flag)
    check(bool(commands) and not leaks, f"{name}: include paths from the prefix only {leaks[:3]}")
    return work


def test_cpp_example(args):
    work = build_consumer(args, os.path.join(args.source, "examples", "cpp"), "cpp_example")
    if work is None:
        return
    out_mesh = os.path.join(work, "smoothed.msh")
    r = run([os.path.join(work, "build", "smooth_example"), sample_file(args, "geometry"),
             sample_file(args, "mesh"), out_mesh], env=clean_env())
    if not check(r.returncode == 0, "smooth_example exits 0"):
        return
    print(r.stdout)
    table = check_smoothing_table(r.stdout, "smooth_example")

    prefix_cli = os.path.join(args.build, "packaging", "prefix", "bin", "shellsmooth")
    cli = cli_failing(args, prefix_cli, os.path.join(work, "cli.msh"),
                      os.path.join(work, "cli.json"))
    check(cli == table, f"failing counts equal to the installed CLI's (cli {cli})")

    r = run([prefix_cli, "quality", "--geometry", sample_file(args, "geometry"), "--json",
             out_mesh], env=clean_env())
    if check(r.returncode == 0, "installed shellsmooth quality reads the example's output"):
        written = {n: s["failing"] for n, s in json.loads(r.stdout)["metrics"].items()}
        check(written == {n: a for n, (_, a) in table.items()},
              f"the written mesh fails as reported ({written})")


def test_proto_consumer(args):
    work = build_consumer(args, os.path.join(args.source, "tests", "packaging", "proto_consumer"),
                          "proto_consumer")
    if work is None:
        return
    options = {"iterations": 2, "stage": "STAGE_GLOBAL"}
    r = run([os.path.join(work, "build", "proto_consumer"), sample_file(args, "geometry"),
             sample_file(args, "mesh"), json.dumps(options)], env=clean_env())
    if not check(r.returncode == 0, "proto_consumer exits 0"):
        return
    report = json.loads(r.stdout)
    check(report["options"]["iterations"] == 2, "options from JSON reach the smoother "
          f"(report options.iterations {report['options']['iterations']})")
    global_rows = [i for i in report["iterations"] if i["stage"] == "global"]
    check(0 < len(global_rows) <= 2, f"at most 2 global iterations ran ({len(global_rows)})")
    check(report["after"]["elements"] == report["before"]["elements"] > 0,
          f"report: {report['after']['elements']} elements before and after")
    check(report["after"].get("inverted", 0) == 0, "report: none inverted after")
    r = run([os.path.join(work, "build", "proto_consumer"), sample_file(args, "geometry"),
             sample_file(args, "mesh"), '{"no_such_field": 1}'], env=clean_env())
    check(r.returncode == 1 and "no_such_field" in r.stderr,
          "an unknown JSON option is an error naming it")


# ---- Debian package ----

def dpkg_owners(paths):
    """{path: Debian package owning it} for shared library paths, in one dpkg -S (merged /usr:
    a library may be registered under /lib or /usr/lib, so both spellings are asked)."""
    spellings = {}
    for path in paths:
        candidates = {path, os.path.realpath(path)}
        for p in list(candidates):
            candidates.add(p[len("/usr"):] if p.startswith("/usr/lib/") else "/usr" + p)
        for c in candidates:
            spellings[c] = path
    r = subprocess.run(["dpkg", "-S", *sorted(spellings)], capture_output=True, text=True)
    owners = {}
    for line in r.stdout.splitlines():
        package, _, owned = line.partition(": ")
        if owned in spellings:
            owners[spellings[owned]] = package.split(":")[0]
    return owners


def package_known(name):
    r = subprocess.run(["dpkg-query", "-W", "-f=${Status}", name], capture_output=True, text=True)
    if r.returncode == 0 and "install ok installed" in r.stdout:
        return True
    r = subprocess.run(["apt-cache", "policy", name], capture_output=True, text=True)
    return r.returncode == 0 and re.search(r"Candidate: (?!\(none\))", r.stdout) is not None


def test_deb(args):
    work = fresh_dir(os.path.join(args.build, "packaging", "deb"))
    r = run([args.cpack, "-G", "DEB", "--config", os.path.join(args.build, "CPackConfig.cmake"),
             "-B", work])
    debs = [f for f in os.listdir(work) if f.endswith(".deb")]
    if not check(r.returncode == 0 and len(debs) == 1, f"cpack -G DEB: {debs}"):
        return
    deb = os.path.join(work, debs[0])
    info = run(["dpkg-deb", "-I", deb]).stdout
    print(info)

    def field(name):
        return run(["dpkg-deb", "-f", deb, name]).stdout.strip()

    check(field("Package") == "shellsmooth", "Package: shellsmooth")
    check(field("Version").startswith(args.version), f"Version: {field('Version')}")
    check(re.fullmatch(r".+ <[^<>@ ]+@[^<> ]+>", field("Maintainer")) is not None,
          f"Maintainer: {field('Maintainer')}")
    check(len(field("Description").splitlines()) > 2, "Description with a long part")
    check(field("Architecture") == run(["dpkg", "--print-architecture"]).stdout.strip(),
          f"Architecture: {field('Architecture')}")

    contents = run(["dpkg-deb", "-c", deb]).stdout
    files = sorted(line.split()[-1] for line in contents.splitlines() if not line.startswith("d"))
    check(files == ["./usr/bin/shellsmooth", "./usr/bin/shellsmooth-server"],
          f"files: the two programs only ({files})")

    depends = [alt.strip().split(" ")[0]
               for entry in field("Depends").split(",") for alt in entry.split("|")]
    check(depends, f"Depends: {depends}")
    check(not [d for d in depends if d.endswith("-dev")], "Depends: no -dev package")
    unknown = [d for d in depends if not package_known(d)]
    check(not unknown, f"Depends: every package installed or installable ({unknown})")

    root = fresh_dir(os.path.join(work, "root"))
    if not check(run(["dpkg", "-x", deb, root]).returncode == 0, "dpkg -x"):
        return
    for program in ("shellsmooth", "shellsmooth-server"):
        path = os.path.join(root, "usr", "bin", program)
        # Every library the program needs directly (NEEDED) belongs to a package in Depends;
        # the libraries those load come with their own packages' Depends.
        ldd = run(["ldd", path], env=clean_env()).stdout
        check("not found" not in ldd, f"{program}: every shared library found")
        resolved = dict(re.findall(r"^\s*(\S+) => (/\S+)", ldd, re.M))
        needed = re.findall(r"\(NEEDED\)\s+Shared library: \[(.+)\]",
                            run(["readelf", "-d", path]).stdout)
        owners = dpkg_owners([resolved[n] for n in needed if n in resolved])
        uncovered = sorted(f"{n} ({owners.get(resolved.get(n))})" for n in needed
                           if owners.get(resolved.get(n)) not in depends)
        check(needed and not uncovered, f"{program}: its {len(needed)} NEEDED libraries each "
              f"from a package in Depends {uncovered}")
        r = run([path, "--help"], env=clean_env())
        check(r.returncode == 0 and program in r.stdout, f"extracted {program} --help")
    out_mesh = os.path.join(work, "smoothed.msh")
    r = run([os.path.join(root, "usr", "bin", "shellsmooth"), "smooth", "--geometry",
             sample_file(args, "geometry"), "--mesh", sample_file(args, "mesh"), "-o", out_mesh,
             "-q"], env=clean_env())
    check(r.returncode == 0 and os.path.getsize(out_mesh) > 0,
          "extracted shellsmooth smooths the sample")


# ---- Python client ----

class Server:
    def __init__(self, binary):
        self.proc = subprocess.Popen([binary, "--listen", "127.0.0.1:0"], stdout=subprocess.PIPE,
                                     stderr=subprocess.PIPE, text=True, env=clean_env())
        line = self.proc.stdout.readline()
        if not line.startswith("listening on"):
            self.proc.kill()
            raise RuntimeError("server did not start: " + line + self.proc.stderr.read())
        self.address = line.split()[-1]

    def stop(self):
        self.proc.send_signal(signal.SIGTERM)
        try:
            return self.proc.wait(timeout=30)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            return -1


def test_python(args):
    work = fresh_dir(os.path.join(args.build, "packaging", "python"))
    target = os.path.join(work, "target")
    package = os.path.join(args.source, "client", "python")
    r = run(["/usr/bin/python3", "-m", "pip", "install", "--no-build-isolation", "--no-index",
             "--no-cache-dir", "--target", target, package], cwd=work, env=clean_env())
    if not check(r.returncode == 0, "pip install --no-build-isolation --no-index --target"):
        return
    protos = [p[:-len(".proto")] for p in
              os.listdir(os.path.join(args.source, "proto", "shellsmooth", "v1"))
              if p.endswith(".proto")]
    stubs = os.path.join(target, "shellsmooth", "v1")
    missing = [p for p in protos for suffix in ("_pb2.py", "_pb2_grpc.py")
               if not os.path.isfile(os.path.join(stubs, p + suffix))]
    check(not missing, f"stubs generated for every proto ({len(protos)}; missing {missing})")
    in_tree = [os.path.join(d, n) for d, dirs, files in os.walk(package)
               for n in files if n.endswith("_pb2.py") and "build" not in d.split(os.sep)]
    check(not in_tree, f"no stubs written into the source tree {in_tree[:3]}")

    env = clean_env(PYTHONPATH=target)
    r = run(["/usr/bin/python3", "-c",
             "import importlib.metadata, shellsmooth_client, shellsmooth.v1.service_pb2_grpc\n"
             "print(shellsmooth_client.__file__)\n"
             "print(importlib.metadata.version('shellsmooth-client'))"], cwd=work, env=env)
    lines = r.stdout.split()
    check(r.returncode == 0 and len(lines) == 2 and lines[0].startswith(target),
          f"shellsmooth_client imported from the target folder ({lines[:1]})")
    check(len(lines) == 2 and lines[1] == args.version,
          f"distribution version {lines[1:]} == CMake project version {args.version}")

    example = os.path.join(package, "examples", "smooth_case.py")
    server = Server(os.path.join(args.build, "bin", "shellsmooth-server"))
    try:
        out_mesh = os.path.join(work, "smoothed.msh")
        r = run(["/usr/bin/python3", example, "--server", server.address,
                 sample_file(args, "geometry"), sample_file(args, "mesh"), "-o", out_mesh],
                cwd=work, env=env, timeout=120)
        if check(r.returncode == 0, "examples/smooth_case.py exits 0"):
            print(r.stdout)
            table = check_smoothing_table(r.stdout, "smooth_case.py")
            check(re.search(r"^global iteration +1 ", r.stdout, re.M) is not None,
                  "progress streamed")
            with open(out_mesh, "rb") as f:
                check(f.read(11) == b"$MeshFormat", "result written as MSH")
            cli = cli_failing(args, os.path.join(args.build, "bin", "shellsmooth"),
                              os.path.join(work, "cli.msh"), os.path.join(work, "cli.json"))
            check(cli == table, f"failing counts equal to the CLI's in-process run ({cli})")

        bad = os.path.join(work, "broken.msh")
        with open(bad, "w", encoding="utf-8") as f:
            f.write("$MeshFormat\n4.1 0 8\n$EndMeshFormat\n$Nodes\n1 2 1 2\n")
        r = run(["/usr/bin/python3", example, "--server", server.address,
                 sample_file(args, "geometry"), bad], cwd=work, env=env, timeout=120)
        check(r.returncode == 3 and "INVALID_ARGUMENT" in r.stderr,
              f"a broken mesh: exit 3, INVALID_ARGUMENT ({r.stderr.strip()[:160]})")
    finally:
        check(server.stop() == 0, "server drains on SIGTERM and exits 0")


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("mode", choices=["install", "cpp_example", "proto_consumer", "deb",
                                         "python"])
    parser.add_argument("--build", required=True)
    parser.add_argument("--source", required=True)
    parser.add_argument("--cmake", default="cmake")
    parser.add_argument("--cpack", default="cpack")
    parser.add_argument("--generator", default="Ninja")
    parser.add_argument("--cxx", default="c++")
    parser.add_argument("--cxx-flags", default="", help="e.g. the sanitizer flags of the build")
    parser.add_argument("--version", default="")
    parser.add_argument("--libdir", default="lib")
    parser.add_argument("--libraries", default="", help="comma-separated library file names")
    args = parser.parse_args()
    {"install": test_install, "cpp_example": test_cpp_example,
     "proto_consumer": test_proto_consumer, "deb": test_deb, "python": test_python}[args.mode](args)
    if FAILURES:
        print(f"{len(FAILURES)} check(s) failed:\n  " + "\n  ".join(FAILURES))
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
