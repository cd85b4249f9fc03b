# The API node: `rotordem serve --broker`. Exactly one replica, replaced with Recreate: it keeps
# the job store (SQLite) and the result files on one ReadWriteOnce volume, and a second server
# refuses a data directory that is in use. It splits jobs into shards and merges the workers'
# results; it does not simulate, so it needs little CPU. Expose it through an Ingress or a
# gateway that terminates TLS (bearer tokens must not cross a network in clear).
apiVersion: v1
kind: PersistentVolumeClaim
metadata:
  name: rotordem-data
  labels: {app.kubernetes.io/name: rotordem-api, app.kubernetes.io/part-of: rotordem}
spec:
  accessModes: [ReadWriteOnce]
  resources:
    requests: {storage: 20Gi}   # result files: the bundled sweep is ~25 MB of HDF5 per job
---
apiVersion: v1
kind: Service
metadata:
  name: rotordem-api
  labels: {app.kubernetes.io/name: rotordem-api, app.kubernetes.io/part-of: rotordem}
spec:
  selector: {app.kubernetes.io/name: rotordem-api}
  ports:
    - name: http
      port: 8080
      targetPort: http
---
apiVersion: apps/v1
kind: Deployment
metadata:
  name: rotordem-api
  labels: {app.kubernetes.io/name: rotordem-api, app.kubernetes.io/part-of: rotordem}
spec:
  replicas: 1
  strategy:
    type: Recreate
  selector:
    matchLabels: {app.kubernetes.io/name: rotordem-api}
  template:
    metadata:
      labels: {app.kubernetes.io/name: rotordem-api, app.kubernetes.io/part-of: rotordem}
    spec:
      automountServiceAccountToken: false
      securityContext:
        runAsNonRoot: true
        runAsUser: 10001
        runAsGroup: 10001
        fsGroup: 10001            # the volume is writable by the server's uid
        seccompProfile: {type: RuntimeDefault}
      # SIGTERM drains: running jobs get drain_grace (30 s) and requests 5 s more.
      terminationGracePeriodSeconds: 40
      containers:
        - name: api
          image: rotordem
          args: ["--config", "/etc/rotordem/rotordem.json",
                 "--tokens", "/run/secrets/rotordem/tokens.json"]
          ports:
            - name: http
              containerPort: 8080
          startupProbe:
            httpGet: {path: /livez, port: http}
            periodSeconds: 2
            failureThreshold: 30
          livenessProbe:
            httpGet: {path: /livez, port: http}
            periodSeconds: 10
            timeoutSeconds: 3
            failureThreshold: 3
          # 503 while the queue is full or the server drains: the Service stops sending it
          # requests without restarting it.
          readinessProbe:
            httpGet: {path: /readyz, port: http}
            periodSeconds: 5
            timeoutSeconds: 3
          resources:
            requests: {cpu: 250m, memory: 256Mi}
            limits: {cpu: "1", memory: 1Gi}
          securityContext:
            allowPrivilegeEscalation: false
            readOnlyRootFilesystem: true
            capabilities: {drop: [ALL]}
          volumeMounts:
            - {name: data, mountPath: /data}
            - {name: config, mountPath: /etc/rotordem, readOnly: true}
            - {name: tokens, mountPath: /run/secrets/rotordem, readOnly: true}
            - {name: tmp, mountPath: /tmp}
      volumes:
        - name: data
          persistentVolumeClaim: {claimName: rotordem-data}
        - name: config
          configMap: {name: rotordem-config}
        - name: tokens
          secret:
            secretName: rotordem-tokens
            items: [{key: tokens.json, path: tokens.json}]
        - name: tmp
          emptyDir: {medium: Memory, sizeLimit: 64Mi}
