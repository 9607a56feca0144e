# shellsmooth server: StatefulSet (a state volume per replica) + Service + HPA + PDB +
# NetworkPolicy + ConfigMap of server flags. Tokens and TLS come from the Secret shellsmooth-secrets (keys tokens, token,
# tls.crt, tls.key, ca.crt), which is not part of the base: deploy/overlays/secrets-example shows
# a secretGenerator for it.
# Render: kubectl kustomize deploy/base   Apply: kubectl apply -k deploy/base
apiVersion: kustomize.config.k8s.io/v1beta1
kind: Kustomization
labels:
  - pairs:
      app.kubernetes.io/part-of: shellsmooth
    includeSelectors: false
resources:
  - server-configmap.yaml
  - server-statefulset.yaml
  - server-service.yaml
  - server-hpa.yaml
  - server-pdb.yaml
  - server-networkpolicy.yaml
images:
  - name: shellsmooth
    newName: localhost/shellsmooth
    newTag: latest
