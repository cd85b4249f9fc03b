# Optional: scale the workers on the queue depth with KEDA (https://keda.sh, its CRDs must be
# installed; not part of the kustomization). `kubectl apply -n rotordem -f` this file.
# Two triggers on the consumer group "workers" of the stream "rotordem:shards"; KEDA's HPA takes
# the larger of the two replica counts:
#   lagCount             entries not yet delivered to any worker (XINFO GROUPS lag; Redis 7):
#                        one more worker per waiting shard. The only trigger that can scale to 0.
#   pendingEntriesCount  entries delivered but not acknowledged (XPENDING): the shards being run,
#                        so a busy worker is not scaled away while the queue is empty.
# A worker removed anyway (scale-down picks any pod) leaves its shard pending; another worker
# claims it after the visibility timeout (XAUTOCLAIM), so nothing is lost, only time.
apiVersion: keda.sh/v1alpha1
kind: ScaledObject
metadata:
  name: rotordem-worker
  namespace: rotordem
  labels: {app.kubernetes.io/name: rotordem-worker, app.kubernetes.io/part-of: rotordem}
spec:
  scaleTargetRef:
    name: rotordem-worker
  minReplicaCount: 0
  maxReplicaCount: 32
  pollingInterval: 15
  cooldownPeriod: 300
  advanced:
    horizontalPodAutoscalerConfig:
      behavior:
        scaleDown:
          stabilizationWindowSeconds: 300
  triggers:
    - type: redis-streams
      metadata:
        address: rotordem-redis.rotordem.svc:6379
        stream: "rotordem:shards"
        consumerGroup: workers
        lagCount: "1"
        activationLagCount: "0"
    - type: redis-streams
      metadata:
        address: rotordem-redis.rotordem.svc:6379
        stream: "rotordem:shards"
        consumerGroup: workers
        pendingEntriesCount: "1"
