# shellsmooth server: Deployment + Service + HPA + PDB + ConfigMap of server flags.
# Render: kubectl kustomize deploy/base   Apply: kubectl apply -k deploy/base
apiVersion: kustomize.config.k8s.io/v1beta1
kind: Kustomization
labels:
  - pairs:
      app.kubernetes.io/part-of: shellsmooth
    includeSelectors: false
resources:
  - server-configmap.yaml
  - server-deployment.yaml
  - server-service.yaml
  - server-hpa.yaml
  - server-pdb.yaml
images:
  - name: shellsmooth
    newName: localhost/shellsmooth
    newTag: latest
