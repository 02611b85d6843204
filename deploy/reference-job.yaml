# Bulk offline renders as an Indexed Job: pod i of n renders the frames f with f % n == i
# into one capture directory on a shared volume (the manifest is identical for every shard).
apiVersion: batch/v1
kind: Job
metadata:
  name: relit-envgt
spec:
  completionMode: Indexed
  completions: 8
  parallelism: 8
  backoffLimit: 16
  template:
    spec:
      restartPolicy: OnFailure
      containers:
        - name: render
          image: relit
          command: ["sh", "-c"]
          args: ["relit capture envgt --out /data/envgt --poses 24 --envmaps 16 --quiet --shard $JOB_COMPLETION_INDEX/8"]
          resources:
            requests: {cpu: "4", memory: 4Gi}
          volumeMounts:
            - {name: data, mountPath: /data}
      volumes:
        - name: data
          persistentVolumeClaim: {claimName: relit-data}
