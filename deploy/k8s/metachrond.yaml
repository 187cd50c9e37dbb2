# The daemons of the pool: a Deployment behind a headless Service (docs/service.md, "A pool of
# daemons"). Headless (clusterIP: None): the Service's DNS name resolves to every ready pod, and
# clients balance over them with gRPC's round_robin policy:
#   metachron submit spec.json --server dns:///metachrond.metachron.svc.cluster.local:50051
# Scale with `kubectl -n metachron scale deployment/metachrond --replicas=N`: a new pod claims
# queued jobs at once; a pod that is deleted releases its running jobs to the others (SIGTERM
# drains), and one that dies outright loses them after its lease (--lease-s, 10 s).
apiVersion: v1
kind: Service
metadata:
  name: metachrond
  namespace: metachron
spec:
  clusterIP: None
  selector: {app: metachrond}
  ports:
    - {name: grpc, port: 50051, targetPort: 50051}
---
apiVersion: apps/v1
kind: Deployment
metadata:
  name: metachrond
  namespace: metachron
spec:
  replicas: 3
  selector:
    matchLabels: {app: metachrond}
  template:
    metadata:
      labels: {app: metachrond}
    spec:
      terminationGracePeriodSeconds: 30
      containers:
        - name: metachrond
          image: metachron:latest  # built from the repository's Dockerfile and pushed to your registry
          args:
            - --listen=0.0.0.0:50051
            # An external server: replace the host (and keep the password in the Secret).
            - --store=postgresql://metachron@metachron-pg.metachron.svc.cluster.local:5432/metachron
            - --daemon-name=$(POD_NAME)
            - --workers=1
            - --threads-per-job=2
          env:
            - name: POD_NAME
              valueFrom: {fieldRef: {fieldPath: metadata.name}}
            - name: PGPASSWORD  # libpq reads it: the password is never on the command line
              valueFrom: {secretKeyRef: {name: metachron-pg, key: password}}
          ports:
            - {name: grpc, containerPort: 50051}
          # metachrond serves grpc.health.v1; NOT_SERVING while it drains.
          readinessProbe:
            grpc: {port: 50051}
            periodSeconds: 5
          livenessProbe:
            grpc: {port: 50051}
            periodSeconds: 10
            failureThreshold: 6
          resources:
            requests: {cpu: "2", memory: 2Gi}
