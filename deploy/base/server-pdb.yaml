apiVersion: policy/v1
kind: PodDisruptionBudget
metadata:
  name: shellsmooth
  labels:
    app.kubernetes.io/name: shellsmooth
    app.kubernetes.io/component: server
spec:
  maxUnavailable: 1
  selector:
    matchLabels:
      app.kubernetes.io/name: shellsmooth
      app.kubernetes.io/component: server
