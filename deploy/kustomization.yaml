apiVersion: kustomize.config.k8s.io/v1beta1
kind: Kustomization
namespace: relit
resources:
  - deployment.yaml
  - service.yaml
  - hpa.yaml
  - podmonitor.yaml
  - reference-job.yaml
images:
  - name: relit
    newName: registry.example.invalid/relit
    newTag: "0.1.0"
