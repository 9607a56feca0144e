# Batch farm only (in-process smoothing): PVC + Indexed Job.
apiVersion: kustomize.config.k8s.io/v1beta1
kind: Kustomization
labels:
  - pairs:
      app.kubernetes.io/part-of: shellsmooth
    includeSelectors: false
images:
  - name: shellsmooth
    newName: localhost/shellsmooth
    newTag: latest
components:
  - ../../components/batch-farm
