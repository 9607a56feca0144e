# Shared volume: cases (read) and outputs (written by every shard). ReadWriteMany: many pods.
apiVersion: v1
kind: PersistentVolumeClaim
metadata:
  name: shellsmooth-cases
  labels:
    app.kubernetes.io/name: shellsmooth
    app.kubernetes.io/component: batch
spec:
  accessModes:
    - ReadWriteMany
  resources:
    requests:
      storage: 20Gi
