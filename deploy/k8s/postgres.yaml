# The pool's job store: PostgreSQL 15 as a one-replica StatefulSet with a persistent volume
# (docs/service.md, "A pool of daemons"). To use an external server instead, skip this file and
# point the daemons' --store at it (k8s/metachrond.yaml).
# The password comes from the Secret metachron-pg (create it first, not from a file in git):
#   kubectl -n metachron create secret generic metachron-pg --from-literal=password="$(openssl rand -hex 16)"
# The server serves TLS with the certificate of the Secret metachron-pg-tls, made for the name the
# daemons dial (they connect with sslmode=verify-full against the CA in metachron-pg-ca):
#   openssl req -x509 -newkey rsa:2048 -nodes -keyout pg-ca.key -out pg-ca.pem -days 3650 -subj /CN=metachron-pg-ca
#   openssl req -newkey rsa:2048 -nodes -keyout pg.key -out pg.csr -subj /CN=metachron-pg.metachron.svc.cluster.local
#   openssl x509 -req -in pg.csr -CA pg-ca.pem -CAkey pg-ca.key -CAcreateserial -out pg.pem -days 825 \
#     -extfile <(printf 'subjectAltName=DNS:metachron-pg.metachron.svc.cluster.local')
#   kubectl -n metachron create secret tls metachron-pg-tls --cert=pg.pem --key=pg.key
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
          # PostgreSQL reads a key owned by root only with mode 0640 or less and its own group.
          args: ["-c", "ssl=on", "-c", "ssl_cert_file=/secrets/pg-tls/tls.crt", "-c",
                 "ssl_key_file=/secrets/pg-tls/tls.key"]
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
            - {name: tls, mountPath: /secrets/pg-tls, readOnly: true}
      securityContext: {fsGroup: 999}  # the image's postgres group: it may read the key
      volumes:
        - name: tls
          secret: {secretName: metachron-pg-tls, defaultMode: 0640}
  volumeClaimTemplates:
    - metadata:
        name: data
      spec:
        accessModes: ["ReadWriteOnce"]
        resources:
          requests: {storage: 20Gi}
