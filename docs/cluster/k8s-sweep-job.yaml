# A speed × damping sweep as a Kubernetes indexed Job: pod K (JOB_COMPLETION_INDEX = K − 1) runs
# shard K/N of the grid and writes its shard file to a shared volume; once the Job is complete,
# `hddas merge` combines the shards into the sweep's tables and figure (the same bytes an
# unsharded `hddas sweep` writes):
#
#   kubectl apply -f docs/cluster/k8s-sweep-job.yaml
#   kubectl wait --for=condition=complete job/hddas-sweep --timeout=1h
#   # then, in any pod that mounts the volume:
#   hddas merge /shards/sweep-*-of-8.json --csv /shards/sweep.csv --svg /shards/sweep.svg
#
# The image is one you build with the `hddas` binary in it (e.g. FROM debian:stable-slim, COPY
# target/release/hddas /usr/local/bin/); the claim `hddas-shards` is a ReadWriteMany volume.
apiVersion: batch/v1
kind: Job
metadata:
  name: hddas-sweep
spec:
  completions: 8
  parallelism: 8
  completionMode: Indexed
  backoffLimit: 2
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: shard
          image: registry.example.org/hddas:latest
          command: ["/bin/sh", "-c"]
          args:
            - >-
              K=$((JOB_COMPLETION_INDEX + 1));
              exec hddas sweep
              --speeds-rpm 100,150,200,250,300,350,400,450,500,550,600,650,700
              --dampings-ns-per-m 1200,1600,2000,2300,2600,3000,3600
              --road-class B
              --shard "$K/8" --shard-out "/shards/sweep-$K-of-8.json"
          resources:
            requests:
              cpu: "2"
          volumeMounts:
            - name: shards
              mountPath: /shards
      volumes:
        - name: shards
          persistentVolumeClaim:
            claimName: hddas-shards
