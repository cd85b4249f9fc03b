apiVersion: v1
kind: Namespace
metadata:
  name: rotordem
  labels:
    app.kubernetes.io/part-of: rotordem
    # The pods need nothing beyond the "restricted" Pod Security Standard.
    pod-security.kubernetes.io/enforce: restricted
