# A sharded bikestab sweep on Kubernetes (docs/STUDIES.md, "Sharding"): an Indexed Job of N = 4
# pods of the bikestab image (docker/Dockerfile), pod K computing shard K of 4 into its own file
# on a shared volume. Then, once the Job is complete, merge-job.yaml:
#   kubectl apply -f docker/k8s/shards-job.yaml
#   kubectl wait --for=condition=complete job/bikestab-shards --timeout=24h
#   kubectl apply -f docker/k8s/merge-job.yaml
# A pod that fails is retried (backoffLimit, restartPolicy OnFailure)
# and resumes from its shard file. To change N, change completions, parallelism, --shards and the
# merge's file list together. Checked offline against the Kubernetes schema by tests/k8s/.
apiVersion: v1
kind: PersistentVolumeClaim
metadata:
  name: bikestab-shards
  labels: {app.kubernetes.io/name: bikestab}
spec:
  accessModes: [ReadWriteMany]   # every pod of the Job, on any node, writes its own file here
  resources:
    requests:
      storage: 2Gi
---
apiVersion: v1
kind: ConfigMap
metadata:
  name: bikestab-study
  labels: {app.kubernetes.io/name: bikestab}
data:
  spec.json: |
    {"kind": "sweep", "name": "trail, tilt and rear mass centre", "base": {"preset": "benchmark"},
     "sweep": {"axes": [{"parameter": "c", "from": -0.1, "to": 0.3, "steps": 100},
                        {"parameter": "lam", "from": 0.0, "to": 1.5, "steps": 100},
                        {"parameter": "xB", "from": 0.2, "to": 0.5, "steps": 20}]}}
---
apiVersion: batch/v1
kind: Job
metadata:
  name: bikestab-shards
  labels: {app.kubernetes.io/name: bikestab}
spec:
  completionMode: Indexed   # each pod gets JOB_COMPLETION_INDEX = K, 0 <= K < completions
  completions: 4
  parallelism: 4
  backoffLimit: 8
  template:
    metadata:
      labels: {app.kubernetes.io/name: bikestab, app.kubernetes.io/component: shard}
    spec:
      restartPolicy: OnFailure
      securityContext:
        runAsUser: 10001     # the image's bikestab user
        runAsGroup: 10001
        fsGroup: 10001
      containers:
        - name: shard
          image: bikestab:latest
          imagePullPolicy: IfNotPresent
          env:
            - name: JOB_COMPLETION_INDEX   # the Job controller sets it too; explicit for $(...) below
              valueFrom:
                fieldRef:
                  fieldPath: metadata.annotations['batch.kubernetes.io/job-completion-index']
          # --shards 4 takes K from JOB_COMPLETION_INDEX; the file is the pod's own.
          command: [bikestab, study, run, /etc/bikestab/spec.json, --shards, "4",
                    --db, /var/lib/bikestab/shards/shard-$(JOB_COMPLETION_INDEX).db]
          resources:
            requests: {cpu: "1", memory: 512Mi}
            limits: {memory: 1Gi}
          volumeMounts:
            - {name: shards, mountPath: /var/lib/bikestab/shards}
            - {name: study, mountPath: /etc/bikestab, readOnly: true}
      volumes:
        - name: shards
          persistentVolumeClaim: {claimName: bikestab-shards}
        - name: study
          configMap: {name: bikestab-study}
