# Who may call the server (docs/deployment.md "Network policy"): pods labelled
# shellsmooth.io/client: "true" in this namespace (the batch farm's pods are) or in a namespace
# labelled shellsmooth.io/clients: "true". Nothing else reaches port 50051. The metrics port
# (9464, plain HTTP) admits only pods labelled shellsmooth.io/scraper: "true" in namespaces
# labelled shellsmooth.io/scrapers: "true" (your Prometheus). Egress is not restricted (the
# server opens no connections).
apiVersion: networking.k8s.io/v1
kind: NetworkPolicy
metadata:
  name: shellsmooth-server
  labels:
    app.kubernetes.io/name: shellsmooth
    app.kubernetes.io/component: server
spec:
  podSelector:
    matchLabels:
      app.kubernetes.io/name: shellsmooth
      app.kubernetes.io/component: server
  policyTypes:
    - Ingress
  ingress:
    - from:
        - podSelector:
            matchLabels:
              shellsmooth.io/client: "true"
        - namespaceSelector:
            matchLabels:
              shellsmooth.io/clients: "true"
          podSelector:
            matchLabels:
              shellsmooth.io/client: "true"
      ports:
        - port: grpc
          protocol: TCP
    - from:
        - namespaceSelector:
            matchLabels:
              shellsmooth.io/scrapers: "true"
          podSelector:
            matchLabels:
              shellsmooth.io/scraper: "true"
      ports:
        - port: metrics
          protocol: TCP
