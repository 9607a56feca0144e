# Adds a headless Service (clusterIP: None): clients resolve every pod address and balance long
# Smooth/WatchJob streams themselves (gRPC "round_robin" over dns:///shellsmooth-headless:50051)
# instead of pinning all streams of one connection to one pod.
apiVersion: kustomize.config.k8s.io/v1alpha1
kind: Component
resources:
  - service-headless.yaml
