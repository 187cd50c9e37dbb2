# The namespace of the pool (applied first: kubectl apply -f deploy/k8s/ goes in name order).
apiVersion: v1
kind: Namespace
metadata:
  name: metachron
