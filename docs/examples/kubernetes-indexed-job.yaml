# A study split over a Kubernetes Indexed Job: each pod runs the shard of its completion
# index (JOB_COMPLETION_INDEX, 0-based, set by Kubernetes); a pod is not told the job's
# completions, so --shard-count repeats them. The shards go to a shared volume; merge them
# once the job completes:
#   kubectl wait --for=condition=complete job/shading-study
#   shading-study merge /study/shards/* --out /study/reports   (in any pod mounting the volume)
# Checked only against its variables: a test sets JOB_COMPLETION_INDEX by hand
# (tests/integration/shard.rs); no Kubernetes cluster has run this file.
apiVersion: batch/v1
kind: Job
metadata:
  name: shading-study
spec:
  completionMode: Indexed
  completions: 4
  parallelism: 4
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: shard
          image: registry.example.com/shading-study:0.1.0   # your image with the binary and assets/
          command: ["sh", "-c"]
          args:
            - shading-study run --suite default --shard auto --shard-count 4 --quiet
              --out /study/shards/$JOB_COMPLETION_INDEX
          resources:
            limits:
              nvidia.com/gpu: 1
          volumeMounts:
            - { name: study, mountPath: /study }
      volumes:
        - name: study
          persistentVolumeClaim: { claimName: shading-study }
