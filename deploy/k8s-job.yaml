# The tiles of a map as a Kubernetes Indexed Job: completion index k runs tile k + 1 of N
# through deploy/tile.sh; then the mosaic Job joins them:
#   kubectl apply -f deploy/k8s-job.yaml   # both Jobs
# Kubernetes has no dependency between Jobs: the mosaic Job runs deploy/mosaic.sh, which exits 4
# while a tile file is missing (a tile appears under its name only when complete), and retries
# every 30 s until it succeeds, fails otherwise (a mixed or broken tile set: exit 1), or its
# activeDeadlineSeconds pass. The image (deploy/Containerfile, docs/scale.md) holds locomap and
# this repository's deploy/; rasters come from the volume or from object storage (/vsis3/...).
apiVersion: batch/v1
kind: Job
metadata:
  name: locomap-tiles
spec:
  completionMode: Indexed
  completions: 8
  parallelism: 4
  backoffLimit: 2
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: tile
          image: locomap:latest
          command: ["bash", "-c"]
          args:
            - deploy/tile.sh $((JOB_COMPLETION_INDEX + 1)) 8 /data/site.toml /data/table.json /data/tiles --threads 2
          resources:
            requests: {cpu: "2", memory: 2Gi}
          volumeMounts:
            - {name: data, mountPath: /data}
      volumes:
        - name: data
          persistentVolumeClaim: {claimName: locomap-data}
---
apiVersion: batch/v1
kind: Job
metadata:
  name: locomap-mosaic
spec:
  backoffLimit: 2
  activeDeadlineSeconds: 21600
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: mosaic
          image: locomap:latest
          command: ["bash", "-c"]
          args:
            - while true; do deploy/mosaic.sh 8 /data/tiles /data/map.cog && exit 0; rc=$?; [ "$rc" -eq 4 ] || exit "$rc"; sleep 30; done
          volumeMounts:
            - {name: data, mountPath: /data}
      volumes:
        - name: data
          persistentVolumeClaim: {claimName: locomap-data}
