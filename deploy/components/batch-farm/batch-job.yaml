apiVersion: batch/v1
kind: Job
metadata:
  name: shellsmooth-batch
  labels:
    app.kubernetes.io/name: shellsmooth
    app.kubernetes.io/component: batch
spec:
  completionMode: Indexed
  completions: 4
  parallelism: 4
  # A failed shard is retried; the retry resumes (finished cases are skipped).
  backoffLimitPerIndex: 2
  maxFailedIndexes: 4
  podFailurePolicy:
    rules:
      # Exit 11..60 = some cases failed (their error.txt is on the volume): retrying will not help.
      - action: FailIndex
        onExitCodes:
          containerName: batch
          operator: In
          values: [11, 12, 13, 14, 15, 16, 17, 18, 19, 20, 21, 22, 23, 24, 25, 26, 27, 28, 29, 30, 31, 32, 33, 34, 35, 36, 37, 38, 39, 40, 41, 42, 43, 44, 45, 46, 47, 48, 49, 50, 51, 52, 53, 54, 55, 56, 57, 58, 59, 60]
  ttlSecondsAfterFinished: 86400
  template:
    metadata:
      labels:
        app.kubernetes.io/name: shellsmooth
        app.kubernetes.io/component: batch
    spec:
      restartPolicy: Never
      securityContext:
        runAsNonRoot: true
        runAsUser: 10001
        runAsGroup: 10001
        fsGroup: 10001
        seccompProfile:
          type: RuntimeDefault
      containers:
        - name: batch
          image: shellsmooth
          imagePullPolicy: IfNotPresent
          command: ["shellsmooth"]
          args:
            - batch
            - --list
            - /cases/cases.txt
            - --output-dir
            - /out
            - --shard
            - $(JOB_COMPLETION_INDEX)
            - --shards
            - "4"
            - --jobs
            - "2"
          env:
            - name: JOB_COMPLETION_INDEX
              valueFrom:
                fieldRef:
                  fieldPath: metadata.annotations['batch.kubernetes.io/job-completion-index']
          resources:
            requests:
              cpu: "2"
              memory: 2Gi
            limits:
              cpu: "2"
              memory: 6Gi
          securityContext:
            allowPrivilegeEscalation: false
            readOnlyRootFilesystem: true
            capabilities:
              drop:
                - ALL
          volumeMounts:
            - name: cases
              mountPath: /cases
              subPath: cases
              readOnly: true
            - name: cases
              mountPath: /out
              subPath: out
            - name: tmp
              mountPath: /tmp
      volumes:
        - name: cases
          persistentVolumeClaim:
            claimName: shellsmooth-cases
        - name: tmp
          emptyDir: {}
