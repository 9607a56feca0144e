# Batch farm variant: the Job's pods send every case to the server Service
# (`--server shellsmooth:50051`) instead of smoothing in-process, and need little CPU.
# Use together with the batch-farm component (listed after it).
apiVersion: kustomize.config.k8s.io/v1alpha1
kind: Component
patches:
  - target:
      group: batch
      version: v1
      kind: Job
      name: shellsmooth-batch
    patch: |-
      - op: add
        path: /spec/template/spec/containers/0/args/-
        value: --server
      - op: add
        path: /spec/template/spec/containers/0/args/-
        value: shellsmooth:50051
      - op: replace
        path: /spec/template/spec/containers/0/resources
        value:
          requests:
            cpu: 100m
            memory: 256Mi
          limits:
            cpu: "1"
            memory: 1Gi
