# Batch farm variant: the Job's pods send every case to the server Service
# (`--server shellsmooth:50051`) instead of smoothing in-process, and need little CPU. They
# authenticate with the Secret's token, verify the server with its CA, and retry transient
# failures (server restarting, draining, busy) with backoff; a call may take --deadline s.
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
      - op: add
        path: /spec/template/spec/containers/0/args/-
        value: --token-file=/etc/shellsmooth/secrets/token
      - op: add
        path: /spec/template/spec/containers/0/args/-
        value: --ca-cert=/etc/shellsmooth/secrets/ca.crt
      - op: add
        path: /spec/template/spec/containers/0/args/-
        value: --deadline=3600
      - op: add
        path: /spec/template/spec/containers/0/volumeMounts/-
        value:
          name: secrets
          mountPath: /etc/shellsmooth/secrets
          readOnly: true
      - op: add
        path: /spec/template/spec/volumes/-
        value:
          name: secrets
          secret:
            secretName: shellsmooth-secrets
            defaultMode: 0440
            items:
              - key: token
                path: token
              - key: ca.crt
                path: ca.crt
      - op: replace
        path: /spec/template/spec/containers/0/resources
        value:
          requests:
            cpu: 100m
            memory: 256Mi
          limits:
            cpu: "1"
            memory: 1Gi
