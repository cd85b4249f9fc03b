# Redis 7: the shard stream and the worker heartbeats. One replica with an append-only file on a
# small volume; persistence is not needed for correctness (the API publishes the missing shards
# again to a Redis that came back empty), it only saves that work after a restart.
apiVersion: v1
kind: Service
metadata:
  name: rotordem-redis
  labels: {app.kubernetes.io/name: rotordem-redis, app.kubernetes.io/part-of: rotordem}
spec:
  selector: {app.kubernetes.io/name: rotordem-redis}
  ports:
    - name: redis
      port: 6379
      targetPort: redis
---
apiVersion: apps/v1
kind: StatefulSet
metadata:
  name: rotordem-redis
  labels: {app.kubernetes.io/name: rotordem-redis, app.kubernetes.io/part-of: rotordem}
spec:
  serviceName: rotordem-redis
  replicas: 1
  selector:
    matchLabels: {app.kubernetes.io/name: rotordem-redis}
  template:
    metadata:
      labels: {app.kubernetes.io/name: rotordem-redis, app.kubernetes.io/part-of: rotordem}
    spec:
      automountServiceAccountToken: false
      securityContext:
        runAsNonRoot: true
        runAsUser: 999            # the redis user of the official image
        runAsGroup: 999
        fsGroup: 999
        seccompProfile: {type: RuntimeDefault}
      terminationGracePeriodSeconds: 10
      containers:
        - name: redis
          image: docker.io/library/redis:7.0-bookworm
          # protected-mode off: only the API and worker pods reach it (networkpolicy.yaml).
          # noeviction: a full Redis refuses new shards (the API retries) instead of dropping any.
          args: ["redis-server", "--bind", "0.0.0.0", "--port", "6379", "--protected-mode", "no",
                 "--dir", "/data", "--appendonly", "yes", "--save", "",
                 "--maxmemory", "256mb", "--maxmemory-policy", "noeviction"]
          ports:
            - name: redis
              containerPort: 6379
          livenessProbe:
            exec:
              command: ["redis-cli", "-p", "6379", "ping"]
            periodSeconds: 10
            timeoutSeconds: 3
            failureThreshold: 3
          readinessProbe:
            exec:
              command: ["sh", "-c", "redis-cli -p 6379 ping | grep -qx PONG"]
            periodSeconds: 5
            timeoutSeconds: 3
          resources:
            requests: {cpu: 100m, memory: 64Mi}
            limits: {cpu: 500m, memory: 512Mi}
          securityContext:
            allowPrivilegeEscalation: false
            readOnlyRootFilesystem: true
            capabilities: {drop: [ALL]}
          volumeMounts:
            - {name: data, mountPath: /data}
            - {name: tmp, mountPath: /tmp}
      volumes:
        - name: tmp
          emptyDir: {medium: Memory, sizeLimit: 16Mi}
  volumeClaimTemplates:
    - metadata:
        name: data
      spec:
        accessModes: [ReadWriteOnce]
        resources:
          requests: {storage: 1Gi}
