# The tiles of a map as a Kubernetes Indexed Job: completion index k runs tile k + 1 of N
# through deploy/tile.sh; then the mosaic Job joins them (apply it after the first completed:
#   kubectl apply -f deploy/k8s-job.yaml   # both Jobs; the mosaic waits for the tiles itself
# or run deploy/mosaic.sh by hand). The image holds locomap and this repository's deploy/;
# rasters come from the volume or from object storage (/vsis3/... in the site config).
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
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: mosaic
          image: locomap:latest
          command: ["bash", "-c"]
          args:
            - until [ "$(ls /data/tiles/tile_*.tif 2>/dev/null | wc -l)" -ge 8 ]; do sleep 10; done; deploy/mosaic.sh 8 /data/tiles /data/map.cog
          volumeMounts:
            - {name: data, mountPath: /data}
      volumes:
        - name: data
          persistentVolumeClaim: {claimName: locomap-data}
