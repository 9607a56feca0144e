# The server replicas. A StatefulSet, not a Deployment: each replica keeps its name
# (shellsmooth-0, -1, ...) and its own volume (the state directory) across restarts,
# rescheduling and rolling updates, so the jobs it accepted are found again by the pod that
# serves their names (docs/deployment.md "State directory and drain").
apiVersion: apps/v1
kind: StatefulSet
metadata:
  name: shellsmooth
  labels:
    app.kubernetes.io/name: shellsmooth
    app.kubernetes.io/component: server
spec:
  # Pod DNS names under the headless Service of overlays/server-headless (optional).
  serviceName: shellsmooth-headless
  # Replicas start and stop independently (no ordering needed).
  podManagementPolicy: Parallel
  # A removed replica's volume is kept: scaled up again, it runs the jobs it had queued.
  persistentVolumeClaimRetentionPolicy:
    whenScaled: Retain
    whenDeleted: Retain
  selector:
    matchLabels:
      app.kubernetes.io/name: shellsmooth
      app.kubernetes.io/component: server
  template:
    metadata:
      # Prometheus scrapes the metrics port (docs/api.md "Metrics").
      annotations:
        prometheus.io/scrape: "true"
        prometheus.io/port: "9464"
        prometheus.io/path: /metrics
      labels:
        app.kubernetes.io/name: shellsmooth
        app.kubernetes.io/component: server
    spec:
      # The drain (docs/deployment.md "State directory and drain"): preStop 5 s, then SIGTERM; running jobs get
      # --grace-period (GRACE_PERIOD, 570 s), then what is left is checkpointed to the state
      # dir within the remaining 25 s. These three add up (tests/deploy checks it; the server's
      # default --grace-period is the same, server/drain.h).
      terminationGracePeriodSeconds: 600
      # The server calls no Kubernetes API: no service-account token in the pod.
      automountServiceAccountToken: false
      securityContext:
        runAsNonRoot: true
        runAsUser: 10001
        runAsGroup: 10001
        fsGroup: 10001
        seccompProfile:
          type: RuntimeDefault
      containers:
        - name: server
          image: shellsmooth
          imagePullPolicy: IfNotPresent
          args:
            - --listen=$(LISTEN)
            - --threads=$(THREADS)
            - --max-queue=$(MAX_QUEUE)
            - --memory-budget=$(MEMORY_BUDGET)
            # Job names carry the pod name: a name asked of another replica is NOT_FOUND
            # naming the pod that holds it.
            - --instance-id=$(POD_NAME)
            - --grace-period=$(GRACE_PERIOD)
            # Plain HTTP, on the pod network: the NetworkPolicy admits only the scraper.
            - --metrics-listen=0.0.0.0:9464
            # Accepted jobs, their states and results survive a restart, a crash or a
            # rescheduling of the pod (docs/deployment.md "State directory and drain").
            - --state-dir=/state
            # Tenants' tokens and TLS from the Secret (deploy/overlays/secrets-example).
            - --auth-tokens-file=/etc/shellsmooth/secrets/tokens
            - --tls-cert=/etc/shellsmooth/secrets/tls.crt
            - --tls-key=/etc/shellsmooth/secrets/tls.key
          env:
            - name: POD_NAME
              valueFrom:
                fieldRef:
                  fieldPath: metadata.name
          envFrom:
            - configMapRef:
                name: shellsmooth-server-flags
          ports:
            - name: grpc
              containerPort: 50051
              protocol: TCP
            - name: metrics
              containerPort: 9464
              protocol: TCP
          # grpc.health.v1 over TLS (native gRPC probes speak plaintext only): the CLI's health
          # check inside the container, verifying the server against the Secret's CA (the
          # certificate must name 127.0.0.1). Health needs no token.
          readinessProbe:
            exec:
              command: ["shellsmooth", "health", "--server", "127.0.0.1:50051", "--ca-cert",
                        "/etc/shellsmooth/secrets/ca.crt", "--deadline", "4"]
            periodSeconds: 5
            timeoutSeconds: 5
            failureThreshold: 2
          livenessProbe:
            exec:
              command: ["shellsmooth", "health", "--server", "127.0.0.1:50051", "--ca-cert",
                        "/etc/shellsmooth/secrets/ca.crt", "--deadline", "4"]
            initialDelaySeconds: 10
            periodSeconds: 15
            timeoutSeconds: 5
            failureThreshold: 4
          # Leave the Service's endpoints before the drain starts.
          lifecycle:
            preStop:
              exec:
                command: ["sleep", "5"]
          resources:
            requests:
              cpu: "1"
              memory: 1Gi
            limits:
              cpu: "2"
              memory: 4Gi
          securityContext:
            allowPrivilegeEscalation: false
            readOnlyRootFilesystem: true
            capabilities:
              drop:
                - ALL
          volumeMounts:
            - name: tmp
              mountPath: /tmp
            - name: state
              mountPath: /state
            - name: secrets
              mountPath: /etc/shellsmooth/secrets
              readOnly: true
      volumes:
        - name: tmp
          emptyDir:
            sizeLimit: 1Gi
        - name: secrets
          secret:
            secretName: shellsmooth-secrets
            defaultMode: 0440
            items:
              - key: tokens
                path: tokens
              - key: tls.crt
                path: tls.crt
              - key: tls.key
                path: tls.key
              - key: ca.crt
                path: ca.crt
  # One volume per replica (state-shellsmooth-0, ...): its state directory.
  volumeClaimTemplates:
    - metadata:
        name: state
        labels:
          app.kubernetes.io/name: shellsmooth
          app.kubernetes.io/component: server
      spec:
        accessModes: ["ReadWriteOnce"]
        resources:
          requests:
            storage: 20Gi
