# Workers: `rotordem worker`, as many as you like (kubectl scale deployment/rotordem-worker
# --replicas=N, or an autoscaler on the queue depth: deploy/README.md). Stateless: no volume, no
# Service; they read shards from Redis and send the results to the API over HTTP. Each runs one
# shard at a time on --threads threads, so one CPU per worker pod (limits below) is the match.
apiVersion: apps/v1
kind: Deployment
metadata:
  name: rotordem-worker
  labels: {app.kubernetes.io/name: rotordem-worker, app.kubernetes.io/part-of: rotordem}
spec:
  replicas: 2
  selector:
    matchLabels: {app.kubernetes.io/name: rotordem-worker}
  template:
    metadata:
      labels: {app.kubernetes.io/name: rotordem-worker, app.kubernetes.io/part-of: rotordem}
    spec:
      automountServiceAccountToken: false
      securityContext:
        runAsNonRoot: true
        runAsUser: 10001
        runAsGroup: 10001
        seccompProfile: {type: RuntimeDefault}
      # SIGTERM: no new shard; the running one finishes or is left to another worker after the
      # visibility timeout (60 s), so nothing is lost when the grace period runs out.
      terminationGracePeriodSeconds: 30
      containers:
        - name: worker
          image: rotordem
          command: ["/usr/local/bin/rotordem", "worker"]
          args: ["--threads", "1"]
          env:
            - name: ROTORDEM_BROKER
              value: redis://rotordem-redis:6379/0
            - name: ROTORDEM_API
              value: http://rotordem-api:8080
            - name: ROTORDEM_TOKEN_FILE
              value: /run/secrets/rotordem/worker_token
            - name: ROTORDEM_WORKER_NAME   # the consumer name in the Redis group: the pod's name
              valueFrom:
                fieldRef: {fieldPath: metadata.name}
          # Healthy while Redis answers and this worker's own heartbeat is fresh (--check reads
          # ROTORDEM_BROKER and ROTORDEM_WORKER_NAME from the container's environment).
          livenessProbe:
            exec:
              command: ["/usr/local/bin/rotordem", "worker", "--check"]
            initialDelaySeconds: 10
            periodSeconds: 15
            timeoutSeconds: 5
            failureThreshold: 3
          readinessProbe:
            exec:
              command: ["/usr/local/bin/rotordem", "worker", "--check"]
            periodSeconds: 15
            timeoutSeconds: 5
          resources:
            requests: {cpu: "1", memory: 256Mi}
            limits: {cpu: "1", memory: 1Gi}
          securityContext:
            allowPrivilegeEscalation: false
            readOnlyRootFilesystem: true
            capabilities: {drop: [ALL]}
          volumeMounts:
            - {name: token, mountPath: /run/secrets/rotordem, readOnly: true}
            - {name: tmp, mountPath: /tmp}
      volumes:
        - name: token
          secret:
            secretName: rotordem-tokens
            items: [{key: worker_token, path: worker_token}]
        - name: tmp
          emptyDir: {medium: Memory, sizeLimit: 16Mi}
