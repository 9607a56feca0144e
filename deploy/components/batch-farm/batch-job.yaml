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
  # The whole farm ends within a day, whatever happens.
  activeDeadlineSeconds: 86400
  # A failed shard is retried; the retry resumes (finished cases are skipped). Transient
  # failures (exit 5: server unreachable after the batch's own retries; a crashed pod) count
  # against backoffLimitPerIndex; bad input fails at once.
  backoffLimitPerIndex: 2
  maxFailedIndexes: 4
  podFailurePolicy:
    rules:
      # Evicted or preempted (node drain, scale-down): not the shard's fault, retried for free.
      - action: Ignore
        onPodConditions:
          - type: DisruptionTarget
            status: "True"
      # Exit 2 (usage) or 3 (unreadable or malformed case list): the whole farm is wrong.
      - action: FailJob
        onExitCodes:
          containerName: batch
          operator: In
          values: [2, 3]
      # Exit 11..60 = some cases failed for good (bad input; transient errors were retried):
      # their error.txt is on the volume, another try would fail the same way.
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
        # Admitted by the server's NetworkPolicy (remote mode).
        shellsmooth.io/client: "true"
    spec:
      restartPolicy: Never
      automountServiceAccountToken: false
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
