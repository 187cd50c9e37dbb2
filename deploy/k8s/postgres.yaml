# The pool's job store: PostgreSQL 15 as a one-replica StatefulSet with a persistent volume
# (docs/service.md, "A pool of daemons"). To use an external server instead, skip this file and
# point the daemons' --store at it (k8s/metachrond.yaml).
# The password comes from the Secret metachron-pg (create it first, not from a file in git):
#   kubectl -n metachron create secret generic metachron-pg --from-literal=password="$(openssl rand -hex 16)"
apiVersion: v1
kind: Service
metadata:
  name: metachron-pg
  namespace: metachron
spec:
  selector: {app: metachron-pg}
  ports:
    - {name: postgres, port: 5432, targetPort: 5432}
---
apiVersion: apps/v1
kind: StatefulSet
metadata:
  name: metachron-pg
  namespace: metachron
spec:
  serviceName: metachron-pg
  replicas: 1
  selector:
    matchLabels: {app: metachron-pg}
  template:
    metadata:
      labels: {app: metachron-pg}
    spec:
      containers:
        - name: postgres
          image: postgres:15-bookworm
          env:
            - {name: POSTGRES_USER, value: metachron}
            - {name: POSTGRES_DB, value: metachron}
            - name: POSTGRES_PASSWORD
              valueFrom: {secretKeyRef: {name: metachron-pg, key: password}}
            - {name: PGDATA, value: /var/lib/postgresql/data/pgdata}
          ports:
            - {containerPort: 5432}
          readinessProbe:
            exec: {command: ["pg_isready", "-U", "metachron", "-d", "metachron"]}
            periodSeconds: 5
          volumeMounts:
            - {name: data, mountPath: /var/lib/postgresql/data}
  volumeClaimTemplates:
    - metadata:
        name: data
      spec:
        accessModes: ["ReadWriteOnce"]
        resources:
          requests: {storage: 20Gi}
