#!/usr/bin/python3
"""The deployment's memory budget adds up under its memory limit.

usage: deploy_budget_test.py BUILD_DIR SOURCE_DIR

Reads deploy/base (the StatefulSet's container limit and arguments, the ConfigMap of flags),
expands the $(VAR) arguments as Kubernetes does, asks the real server binary for its effective
limits with those arguments (--print-config), starts it once on loopback to measure its own
resident memory, and checks:
  * the budget plus the idle server's RSS fits the container's memory limit;
  * the reservable part, gRPC's share and the process's headroom make up the budget;
  * retained results + geometry cache + the largest upload fit the reservable part together;
  * the defaults the server derives from a cgroup limit (no --memory-budget) add up too;
  * the drain: the StatefulSet's --grace-period is the server's default, and preStop + grace +
    the 25 s margin of server/drain.h = terminationGracePeriodSeconds.
The StatefulSet's volume mounts (state, Secret) are replaced by scratch folders with throwaway
files (a self-signed certificate, a tokens file), so auth and TLS are on as deployed.
Exits 0 when every check holds, 1 otherwise.
"""

import atexit
import os
import re
import shutil
import subprocess
import sys
import tempfile
import time

import yaml

BUILD, SOURCE = sys.argv[1], sys.argv[2]
SERVER = os.path.join(BUILD, "bin", "shellsmooth-server")
FAILURES = []


def check(cond, what):
    print(("ok   " if cond else "FAIL ") + what, flush=True)
    if not cond:
        FAILURES.append(what)


def quantity(text):
    """A Kubernetes memory quantity in bytes."""
    m = re.fullmatch(r"(\d+(?:\.\d+)?)([KMGT]i?|k)?", str(text))
    if not m:
        raise ValueError(f"not a quantity: {text}")
    scale = {None: 1, "k": 1e3, "K": 1e3, "M": 1e6, "G": 1e9, "T": 1e12,
             "Ki": 1 << 10, "Mi": 1 << 20, "Gi": 1 << 30, "Ti": 1 << 40}[m.group(2)]
    return int(float(m.group(1)) * scale)


def load(path):
    with open(path) as f:
        return [d for d in yaml.safe_load_all(f) if d]


def print_config(args, env=None):
    r = subprocess.run([SERVER, *args, "--print-config"], capture_output=True, text=True,
                       timeout=60, env=env)
    if r.returncode != 0:
        raise RuntimeError(f"--print-config failed: {r.stderr}")
    return dict(line.split(" ", 1) for line in r.stdout.strip().splitlines())


def idle_rss(args):
    """VmRSS of the server started with `args` on loopback, once it is listening."""
    args = [a for a in args if not a.startswith("--listen") and
            not a.startswith("--metrics-listen")] + ["--listen", "127.0.0.1:0",
                                                      "--metrics-listen", "127.0.0.1:0"]
    proc = subprocess.Popen([SERVER, *args], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True)
    try:
        line = proc.stdout.readline()
        if line.startswith("metrics on"):
            line = proc.stdout.readline()
        if not line.startswith("listening on"):
            raise RuntimeError("server did not start: " + line + proc.stderr.read())
        time.sleep(0.5)
        with open(f"/proc/{proc.pid}/status") as f:
            for status_line in f:
                if status_line.startswith("VmRSS:"):
                    return int(status_line.split()[1]) * 1024
    finally:
        proc.terminate()
        proc.wait(timeout=30)
    raise RuntimeError("no VmRSS")


def local_mounts(args, container, pod):
    """`args` with the container's volume mounts (the state volume, the Secret) moved into a
    scratch folder: an empty folder per volume, and for the Secret throwaway files of each key
    it projects (a self-signed certificate for 127.0.0.1, a tokens file)."""
    scratch = tempfile.mkdtemp(prefix="shellsmooth-deploy-")
    atexit.register(shutil.rmtree, scratch, True)
    volumes = {v["name"]: v for v in pod.get("volumes", [])}
    moved = {}
    for mount in container.get("volumeMounts", []):
        local = os.path.join(scratch, mount["name"])
        os.makedirs(local, exist_ok=True)
        moved[mount["mountPath"]] = local
        secret = volumes.get(mount["name"], {}).get("secret")
        if secret is None:
            continue
        keys = [item["path"] for item in secret.get("items", [])]
        if "tls.crt" in keys or "tls.key" in keys:
            subprocess.run(["openssl", "req", "-x509", "-newkey", "rsa:2048", "-nodes", "-days", "1",
                            "-subj", "/CN=127.0.0.1", "-addext", "subjectAltName=IP:127.0.0.1",
                            "-keyout", os.path.join(local, "tls.key"),
                            "-out", os.path.join(local, "tls.crt")],
                           check=True, capture_output=True)
            shutil.copy(os.path.join(local, "tls.crt"), os.path.join(local, "ca.crt"))
        for key in keys:
            if not os.path.exists(os.path.join(local, key)):
                with open(os.path.join(local, key), "w") as f:
                    f.write("batch 0123456789abcdef0123456789abcdef\n" if key == "tokens"
                            else "0123456789abcdef0123456789abcdef\n")
    out = []
    for a in args:
        for path, local in sorted(moved.items(), key=lambda kv: -len(kv[0])):
            if path != "/tmp" and ("=" + path + "/") in a:
                a = a.replace("=" + path + "/", "=" + local + "/")
        out.append(a)
    return out


def main():
    base = os.path.join(SOURCE, "deploy", "base")
    deployment = load(os.path.join(base, "server-statefulset.yaml"))[0]
    configmap = load(os.path.join(base, "server-configmap.yaml"))[0]
    container = next(c for c in deployment["spec"]["template"]["spec"]["containers"]
                     if c["name"] == "server")
    limit = quantity(container["resources"]["limits"]["memory"])
    variables = dict(configmap["data"])
    for e in container.get("env", []):
        variables[e["name"]] = "shellsmooth-0"  # fieldRef metadata.name: a pod name
    args = [re.sub(r"\$\((\w+)\)", lambda m: variables[m.group(1)], a)
            for a in container["args"]]
    args = local_mounts(args, container, deployment["spec"]["template"]["spec"])
    print("container limit", limit, "args", " ".join(args))

    config = {k: v for k, v in print_config(args).items()}
    budget = int(config["memory_budget"])
    reservable = int(config["reservable_bytes"])
    grpc = int(config["grpc_memory_bytes"])
    headroom = int(config["headroom_bytes"])
    retained, cache = int(config["max_retained_bytes"]), int(config["geometry_cache_bytes"])
    upload = int(config["max_upload_bytes"])
    rss = idle_rss(args)
    print(f"budget {budget}, reservable {reservable}, gRPC {grpc}, results {retained}, "
          f"cache {cache}, upload {upload}, idle RSS {rss}")
    check(budget + rss <= limit,
          f"budget {budget} + idle RSS {rss} = {budget + rss} <= container limit {limit}")
    check(reservable + grpc + headroom == budget,
          f"reservable {reservable} + gRPC share {grpc} + headroom {headroom} = budget")
    check(retained + cache + upload <= reservable,
          f"results {retained} + cache {cache} + upload {upload} <= reservable {reservable}")
    check(limit - budget >= 512 << 20,
          f"at least 512 MiB of the limit left to the process ({limit - budget})")

    # Without --memory-budget the server takes 75% of the cgroup limit: a fake cgroup tree is
    # not visible to it, so the rule is checked on its own numbers instead.
    no_budget = [a for a in args if not a.startswith("--memory-budget")]
    detected = print_config(no_budget)
    derived = int(detected["memory_budget"])
    source = detected["memory_limit_source"]
    fraction = 0.75 if source.startswith("cgroup") else 0.5
    check(abs(derived - int(int(detected["memory_limit"]) * fraction)) <= 1,
          f"default budget {derived} = {fraction} x {detected['memory_limit']} ({source})")
    check(int(limit * 0.75) + rss <= limit,
          f"the default for this container ({int(limit * 0.75)}) + idle RSS fits its limit")
    derived_reservable = int(detected["reservable_bytes"])
    check(int(detected["max_retained_bytes"]) + int(detected["geometry_cache_bytes"]) +
          int(detected["max_upload_bytes"]) <= derived_reservable,
          "derived defaults: results + cache + upload <= reservable")
    # The drain: the server's own default --grace-period (its --help), the StatefulSet's
    # --grace-period, its preStop sleep and terminationGracePeriodSeconds leave the drain
    # margin (server/drain.h: 25 s for the checkpoint and the end of open calls).
    help_text = subprocess.run([SERVER, "--help"], capture_output=True, text=True,
                               timeout=60).stdout
    default_grace = float(re.search(r"--grace-period \S*=(\d+(?:\.\d+)?)", help_text).group(1))
    grace = float(next(a.split("=", 1)[1] for a in args if a.startswith("--grace-period=")))
    pod = deployment["spec"]["template"]["spec"]
    total = pod["terminationGracePeriodSeconds"]
    stop = container["lifecycle"]["preStop"]["exec"]["command"]
    pre_stop = float(stop[1]) if stop[0] == "sleep" else float("nan")
    check(grace == default_grace,
          f"the StatefulSet's --grace-period {grace} is the server's default {default_grace}")
    check(pre_stop + grace + 25 == total,
          f"preStop {pre_stop} + grace {grace} + 25 s margin = terminationGracePeriodSeconds {total}")
    print(f"{len(FAILURES) == 0 and 'all' or len(FAILURES)} checks "
          f"{'passed' if not FAILURES else 'failed'}")
    return 1 if FAILURES else 0


if __name__ == "__main__":
    sys.exit(main())
