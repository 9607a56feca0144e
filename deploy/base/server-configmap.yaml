# Server flags (shellsmooth-server --help). The Deployment passes them as $(VAR) arguments.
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
