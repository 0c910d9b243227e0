# After the Indexed Job completed: one result per object in manifest order,
# /data/out/results.jsonl and /data/out/results.parquet; its log lists the objects no
# shard planned (`missing`), if any — rerun the Job to plan them.
apiVersion: batch/v1
kind: Job
metadata:
  name: grasp-batch-merge
spec:
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: merge
          image: floatgrasp:latest
          args: ["batch", "merge", "--out", "/data/out", "--manifest", "/data/objects.jsonl"]
          resources:
            requests: { cpu: "1", memory: "1Gi" }
          volumeMounts:
            - { name: data, mountPath: /data }
      volumes:
        - name: data
          persistentVolumeClaim:
            claimName: grasp-dataset
