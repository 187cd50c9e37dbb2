# The daemons of the pool: a Deployment behind a headless Service (docs/service.md, "A pool of
# daemons"). Headless (clusterIP: None): the Service's DNS name resolves to every ready pod, and
# clients balance over them with gRPC's round_robin policy:
#   metachron submit spec.json --server dns:///metachrond.metachron.svc.cluster.local:50051
# Scale with `kubectl -n metachron scale deployment/metachrond --replicas=N`: a new pod claims
# queued jobs at once; a pod that is deleted releases its running jobs to the others (SIGTERM
# drains), and one that dies outright loses them after its lease (--lease-s, 10 s).
#
# Secure by default (deploy/README.md): every daemon requires the pool's bearer token and serves
# TLS, and reaches PostgreSQL with sslmode=verify-full. Create the Secrets first (not from files
# in git):
#   kubectl -n metachron create secret generic metachron-token --from-literal=token="$(openssl rand -hex 32)"
#   kubectl -n metachron create secret tls metachron-tls --cert=server.pem --key=server.key
#   kubectl -n metachron create secret generic metachron-pg-ca --from-file=ca.crt=pg-ca.pem
# (server.pem for the name clients dial, e.g. metachrond.metachron.svc.cluster.local; pg-ca.pem
# the CA of the database's certificate, k8s/postgres.yaml). A daemon of the pool whose token or
# TLS settings differ from the pool's refuses to start. Clients:
#   metachron list --server dns:///metachrond.metachron.svc.cluster.local:50051 --tls --tls-ca ca.pem --token-file token
# Inside a service mesh that encrypts pod-to-pod traffic (mTLS sidecars), TLS may be left to the
# mesh: drop --tls-cert/--tls-key and the metachron-tls volume on every daemon at once (with
# --adopt-pool-auth on the first), keep the token.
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
            - --tls-cert=/secrets/tls/tls.crt
            - --tls-key=/secrets/tls/tls.key
            - --token-file=/secrets/token/token
            # The probes' port: grpc.health.v1 alone, plaintext, no token (Kubernetes' gRPC
            # probes speak neither TLS nor tokens).
            - --health-listen=0.0.0.0:50052
            # An external server: replace the host (and keep the password in the Secret).
            - --store=postgresql://metachron@metachron-pg.metachron.svc.cluster.local:5432/metachron?sslmode=verify-full&sslrootcert=/secrets/pg-ca/ca.crt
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
            - {name: health, containerPort: 50052}
          # grpc.health.v1: NOT_SERVING while it drains and while the store is unreachable or hangs
          # (readiness), answered at once even then (liveness).
          readinessProbe:
            grpc: {port: 50052}
            periodSeconds: 5
          livenessProbe:
            grpc: {port: 50052}
            periodSeconds: 10
            failureThreshold: 6
          volumeMounts:
            - {name: tls, mountPath: /secrets/tls, readOnly: true}
            - {name: token, mountPath: /secrets/token, readOnly: true}
            - {name: pg-ca, mountPath: /secrets/pg-ca, readOnly: true}
          resources:
            requests: {cpu: "2", memory: 2Gi}
      volumes:
        - name: tls
          secret: {secretName: metachron-tls}
        - name: token
          secret: {secretName: metachron-token}
        - name: pg-ca
          secret: {secretName: metachron-pg-ca}
