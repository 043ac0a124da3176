# The merge of the sharded sweep of shards-job.yaml, applied once that Job is complete
# (Kubernetes has no afterok between Jobs; `kubectl wait --for=condition=complete
# job/bikestab-shards` is the dependency). It stores the merged study in bikestab.db on the same
# volume, the database a `bikestab serve` mounting that volume lists and serves; it refuses, by
# file name, a missing, duplicated, incomplete or foreign shard (exit status 4, no retry).
apiVersion: batch/v1
kind: Job
metadata:
  name: bikestab-merge
  labels: {app.kubernetes.io/name: bikestab}
spec:
  completions: 1
  backoffLimit: 0
  template:
    metadata:
      labels: {app.kubernetes.io/name: bikestab, app.kubernetes.io/component: merge}
    spec:
      restartPolicy: Never
      securityContext:
        runAsUser: 10001
        runAsGroup: 10001
        fsGroup: 10001
      containers:
        - name: merge
          image: bikestab:latest
          imagePullPolicy: IfNotPresent
          command: [bikestab, study, merge, /var/lib/bikestab/shards/bikestab.db,
                    /var/lib/bikestab/shards/shard-0.db, /var/lib/bikestab/shards/shard-1.db,
                    /var/lib/bikestab/shards/shard-2.db, /var/lib/bikestab/shards/shard-3.db]
          resources:
            requests: {cpu: "1", memory: 512Mi}
            limits: {memory: 2Gi}
          volumeMounts:
            - {name: shards, mountPath: /var/lib/bikestab/shards}
      volumes:
        - name: shards
          persistentVolumeClaim: {claimName: bikestab-shards}
