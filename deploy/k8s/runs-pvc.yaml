# The volume every shard writes its part to and the merge reads from:
# ReadWriteMany, as the pods may run on different nodes (a campaign's
# parts are a few hundred kB).
apiVersion: v1
kind: PersistentVolumeClaim
metadata:
  name: quadcog-runs
spec:
  accessModes: [ReadWriteMany]
  resources:
    requests:
      storage: 1Gi
