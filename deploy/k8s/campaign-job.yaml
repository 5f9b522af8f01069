# A verdict campaign as a Kubernetes Indexed Job (docs/scale-out.md): 10
# pods, pod K runs shard K/10 of `quadcog campaign --cases 300 --seed 7`
# (quadcog reads K from JOB_COMPLETION_INDEX) into /runs/c7/shard-K on a
# shared volume; merge-job.yaml then joins the shards into /runs/c7/merged.
#
#   kubectl apply -f deploy/k8s/runs-pvc.yaml
#   kubectl apply -f deploy/k8s/campaign-job.yaml
#   kubectl wait --for=condition=complete --timeout=24h job/quadcog-campaign
#   kubectl apply -f deploy/k8s/merge-job.yaml
#
# The image is deploy/k8s/Dockerfile's. Change the cases, the seed or the
# shards in the args and keep `completions`, `parallelism` and the N of
# `--shard auto/N` equal (tests/deploy.rs checks the shipped file).
apiVersion: batch/v1
kind: Job
metadata:
  name: quadcog-campaign
spec:
  completionMode: Indexed
  completions: 10
  parallelism: 10
  # A failed shard is retried per index; the merge refuses a missing one.
  backoffLimitPerIndex: 2
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: campaign
          image: quadcog:0.1.0
          env:
            # Set by the Job controller for Indexed Jobs; named here so that
            # $(JOB_COMPLETION_INDEX) below expands.
            - name: JOB_COMPLETION_INDEX
              valueFrom:
                fieldRef:
                  fieldPath: metadata.annotations['batch.kubernetes.io/job-completion-index']
          args:
            - campaign
            - --cases
            - "300"
            - --seed
            - "7"
            - --shard
            - auto/10
            - --out
            - /runs/c7/shard-$(JOB_COMPLETION_INDEX)
          resources:
            # A case runs the verdict's runs on two threads.
            requests:
              cpu: "2"
              memory: 512Mi
            limits:
              memory: 1Gi
          volumeMounts:
            - name: runs
              mountPath: /runs
      volumes:
        - name: runs
          persistentVolumeClaim:
            claimName: quadcog-runs
