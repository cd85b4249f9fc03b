# Redis is reachable only from the API and the workers (it has no password: protected-mode is off),
# and from KEDA's operator (namespace keda) when the workers autoscale on the queue depth.
apiVersion: networking.k8s.io/v1
kind: NetworkPolicy
metadata:
  name: rotordem-redis
  labels: {app.kubernetes.io/name: rotordem-redis, app.kubernetes.io/part-of: rotordem}
spec:
  podSelector:
    matchLabels: {app.kubernetes.io/name: rotordem-redis}
  policyTypes: [Ingress]
  ingress:
    - from:
        - podSelector:
            matchLabels: {app.kubernetes.io/name: rotordem-api}
        - podSelector:
            matchLabels: {app.kubernetes.io/name: rotordem-worker}
        - namespaceSelector:
            matchLabels: {kubernetes.io/metadata.name: keda}
      ports:
        - {protocol: TCP, port: 6379}
