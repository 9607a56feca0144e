# Server (base) + batch farm whose shards call the server Service.
apiVersion: kustomize.config.k8s.io/v1beta1
kind: Kustomization
resources:
  - ../../base
components:
  - ../../components/batch-farm
  - ../../components/batch-remote
