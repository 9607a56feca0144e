# The servers' state directories (--state-dir /state/<pod name>): accepted jobs, their states and
# results. ReadWriteMany: every replica writes its own directory.
apiVersion: v1
kind: PersistentVolumeClaim
metadata:
  name: shellsmooth-state
  labels:
    app.kubernetes.io/name: shellsmooth
    app.kubernetes.io/component: server
spec:
  accessModes:
    - ReadWriteMany
  resources:
    requests:
      storage: 50Gi
