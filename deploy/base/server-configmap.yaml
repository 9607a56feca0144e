# Server flags (shellsmooth-server --help). The StatefulSet passes them as $(VAR) arguments.
apiVersion: v1
kind: ConfigMap
metadata:
  name: shellsmooth-server-flags
  labels:
    app.kubernetes.io/name: shellsmooth
    app.kubernetes.io/component: server
data:
  LISTEN: "0.0.0.0:50051"
  THREADS: "2"
  MAX_QUEUE: "16"
  # One budget for uploads, decoding, jobs, results and the geometry cache; the StatefulSet's
  # memory limit (4Gi) keeps 1 GiB for the process itself (code, threads, allocator slack).
  # Results and the cache default to a quarter of it each, an upload to a quarter
  # (tests/deploy/check_budgets.py checks that these add up under the limit).
  MEMORY_BUDGET: "3Gi"
  # Seconds running jobs get after SIGTERM: terminationGracePeriodSeconds (600) - preStop (5)
  # - 25 s for the checkpoint (tests/deploy checks the sum).
  GRACE_PERIOD: "570"
