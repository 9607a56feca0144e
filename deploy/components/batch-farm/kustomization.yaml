# Batch farm: an Indexed Job; pod i runs `shellsmooth batch --shard i --shards N` over
# /cases/cases.txt on a shared PVC, smoothing in-process. Keep --shards equal to completions.
apiVersion: kustomize.config.k8s.io/v1alpha1
kind: Component
resources:
  - cases-pvc.yaml
  - batch-job.yaml
