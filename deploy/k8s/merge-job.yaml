# The merge step of campaign-job.yaml: once every index has completed,
# joins /runs/c7/shard-* into /runs/c7/merged (campaign.csv, campaign.md),
# the bytes the unsharded command writes; it refuses a missing shard or a
# shard of another run, naming it. Same image (the merge must run the build
# that ran the shards).
apiVersion: batch/v1
kind: Job
metadata:
  name: quadcog-campaign-merge
spec:
  backoffLimit: 0
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: merge
          image: quadcog:0.1.0
          # A shell for the glob; quadcog finds K of N in each part.
          command: ["/bin/sh", "-c"]
          args:
            - exec quadcog merge /runs/c7/shard-* --out /runs/c7/merged
          volumeMounts:
            - name: runs
              mountPath: /runs
      volumes:
        - name: runs
          persistentVolumeClaim:
            claimName: quadcog-runs
