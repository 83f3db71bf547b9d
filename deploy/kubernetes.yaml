# corrugation on Kubernetes: one replica (SQLite has one writer), a persistent volume for the
# database, probes on /healthz and /readyz, tokens from a Secret.
#
#   kubectl create secret generic corrugation-tokens \
#     --from-literal=tokens="submit:$SALT:$HASH,read:$SALT2:$HASH2"
#   kubectl apply -f deploy/kubernetes.yaml
#
# Scaling out needs the PostgreSQL store (the lease/attempt fencing already allows several
# workers on one queue); until then keep replicas: 1 and strategy Recreate so two pods never
# open the same SQLite file.
apiVersion: v1
kind: PersistentVolumeClaim
metadata:
  name: corrugation-data
  labels: { app.kubernetes.io/name: corrugation }
spec:
  accessModes: [ReadWriteOnce]
  resources:
    requests:
      storage: 5Gi
---
apiVersion: apps/v1
kind: Deployment
metadata:
  name: corrugation
  labels: { app.kubernetes.io/name: corrugation }
spec:
  replicas: 1
  strategy:
    type: Recreate
  selector:
    matchLabels: { app.kubernetes.io/name: corrugation }
  template:
    metadata:
      labels: { app.kubernetes.io/name: corrugation }
      annotations:
        prometheus.io/scrape: "true"
        prometheus.io/port: "8080"
        prometheus.io/path: /metrics
    spec:
      # Longer than CORRUGATION_SHUTDOWN_GRACE_SECS: SIGTERM drains, then the pod exits.
      terminationGracePeriodSeconds: 40
      securityContext:
        runAsNonRoot: true
        runAsUser: 65532
        fsGroup: 65532
      containers:
        - name: corrugation
          image: corrugation:latest
          imagePullPolicy: IfNotPresent
          ports:
            - { name: http, containerPort: 8080 }
          env:
            - { name: CORRUGATION_BIND, value: "0.0.0.0:8080" }
            - { name: CORRUGATION_DATABASE, value: /data/corrugation.db }
            - { name: CORRUGATION_WORKERS, value: "2" }
            - { name: CORRUGATION_SHUTDOWN_GRACE_SECS, value: "30" }
            - { name: CORRUGATION_LOG_JSON, value: "true" }
            - name: CORRUGATION_TOKENS
              valueFrom:
                secretKeyRef: { name: corrugation-tokens, key: tokens }
          resources:
            requests: { cpu: "2", memory: 512Mi }
            limits: { memory: 2Gi }
          readinessProbe:
            httpGet: { path: /readyz, port: http }
            periodSeconds: 10
          livenessProbe:
            httpGet: { path: /healthz, port: http }
            periodSeconds: 20
            failureThreshold: 3
          volumeMounts:
            - { name: data, mountPath: /data }
          securityContext:
            allowPrivilegeEscalation: false
            readOnlyRootFilesystem: true
      volumes:
        - name: data
          persistentVolumeClaim: { claimName: corrugation-data }
---
apiVersion: v1
kind: Service
metadata:
  name: corrugation
  labels: { app.kubernetes.io/name: corrugation }
spec:
  selector: { app.kubernetes.io/name: corrugation }
  ports:
    - { name: http, port: 80, targetPort: http }
