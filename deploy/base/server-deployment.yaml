apiVersion: apps/v1
kind: Deployment
metadata:
  name: shellsmooth
  labels:
    app.kubernetes.io/name: shellsmooth
    app.kubernetes.io/component: server
spec:
  selector:
    matchLabels:
      app.kubernetes.io/name: shellsmooth
      app.kubernetes.io/component: server
  template:
    metadata:
      labels:
        app.kubernetes.io/name: shellsmooth
        app.kubernetes.io/component: server
    spec:
      # A running smoothing job may take minutes on a large case: let it finish after SIGTERM
      # (the server stops accepting, drains, then exits).
      terminationGracePeriodSeconds: 600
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
          # Native gRPC probes against grpc.health.v1.Health (Kubernetes >= 1.27 GA).
          readinessProbe:
            grpc:
              port: 50051
            periodSeconds: 5
            failureThreshold: 2
          livenessProbe:
            grpc:
              port: 50051
            initialDelaySeconds: 10
            periodSeconds: 15
            failureThreshold: 4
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
      volumes:
        - name: tmp
          emptyDir:
            sizeLimit: 1Gi
