# The API node's options (deploy/rotordem.json with the broker); the workers take theirs from
# environment variables (worker.yaml).
apiVersion: v1
kind: ConfigMap
metadata:
  name: rotordem-config
  labels:
    app.kubernetes.io/part-of: rotordem
data:
  rotordem.json: |
    {
      "broker": "redis://rotordem-redis:6379/0",
      "workers": 0,
      "threads_per_job": 1,
      "io_threads": 1,
      "handler_threads": 2,
      "queue_size": 64,
      "drain_grace": 30,
      "retry_after": 5,
      "max_attempts": 3,
      "insecure_no_auth": false,
      "cors_origins": []
    }
