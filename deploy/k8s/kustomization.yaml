# rotordem on Kubernetes: `kubectl apply -k deploy/k8s` (deploy/README.md, "Kubernetes").
# The tokens Secret is generated from two files you create first (never commit them):
#   deploy/k8s/tokens.json    the hashes of the API tokens, one with scope "worker"
#   deploy/k8s/worker_token   the workers' plain token (scope "worker")
# (deploy/compose.yaml's header has the commands that make both.)
apiVersion: kustomize.config.k8s.io/v1beta1
kind: Kustomization
namespace: rotordem
resources:
  - namespace.yaml
  - config.yaml
  - redis.yaml
  - api.yaml
  - worker.yaml
  - networkpolicy.yaml
secretGenerator:
  - name: rotordem-tokens
    files:
      - tokens.json
      - worker_token
generatorOptions:
  disableNameSuffixHash: true
images:
  - name: rotordem
    newName: localhost/rotordem   # your registry's name for the image built from the Dockerfile
    newTag: latest
