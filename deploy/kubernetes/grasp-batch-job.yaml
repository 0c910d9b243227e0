# A dataset on Kubernetes: an Indexed Job, one pod per shard. Kubernetes sets
# JOB_COMPLETION_INDEX (0 .. completions-1) in each pod; FLOATGRASP_SHARD_COUNT must equal
# `completions`. Every pod appends to its own result log on the shared volume, so a pod
# that is killed and restarted (backoffLimitPerIndex) resumes where it stopped.
#
#   kubectl apply -f deploy/kubernetes/grasp-batch-job.yaml
#   kubectl wait --for=condition=complete job/grasp-batch --timeout=24h
#   kubectl apply -f deploy/kubernetes/grasp-batch-merge.yaml
apiVersion: batch/v1
kind: Job
metadata:
  name: grasp-batch
spec:
  completionMode: Indexed
  completions: 8          # the number of shards N
  parallelism: 8          # shards running at once
  backoffLimitPerIndex: 3 # a shard's pod is retried; its rerun skips what is done
  maxFailedIndexes: 8
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: grasp
          image: floatgrasp:latest   # deploy/Dockerfile, pushed to your registry
          args: ["batch", "--manifest", "/data/objects.jsonl", "--out", "/data/out"]
          env:
            - name: FLOATGRASP_SHARD_COUNT
              value: "8"            # = completions
            - name: RUST_LOG
              value: "info"
          resources:
            # One grasp runs reconstruction and planning on two threads.
            requests: { cpu: "2", memory: "1Gi" }
            limits: { cpu: "2", memory: "2Gi" }
          volumeMounts:
            - { name: data, mountPath: /data }
      volumes:
        - name: data
          persistentVolumeClaim:
            claimName: grasp-dataset   # ReadWriteMany: meshes, manifest and results
