# Stateless replicas: each pod loads the embedded subject and serves gRPC on 50051,
# Prometheus text on 9464. Readiness follows the standard gRPC health service, which reports
# NOT_SERVING until the subjects are prepared.
apiVersion: apps/v1
kind: Deployment
metadata:
  name: relit
  labels: {app: relit}
spec:
  replicas: 2
  selector:
    matchLabels: {app: relit}
  template:
    metadata:
      labels: {app: relit}
    spec:
      terminationGracePeriodSeconds: 20
      containers:
        - name: relit
          image: relit
          args: ["serve", "--max-sessions", "8"]
          env:
            - {name: RELIT_LISTEN, value: "0.0.0.0:50051"}
            - {name: RELIT_METRICS_LISTEN, value: "0.0.0.0:9464"}
            # Worker pool: a GPU worker when the node has a GPU, else CPU workers; batches of up to
            # 8 frames that wait at most 2 ms for each other; unary renders past 64 queued
            # frames get RESOURCE_EXHAUSTED.
            - {name: RELIT_WORKERS, value: "1"}
            - {name: RELIT_MAX_BATCH, value: "8"}
            - {name: RELIT_MAX_QUEUE_DELAY_MS, value: "2"}
            - {name: RELIT_MAX_QUEUE, value: "64"}
            # A GPU worker on the node's GPU (Vulkan/Metal/DX12 through wgpu), CPU workers if none.
            - {name: RELIT_DEVICE, value: auto}
            # Teacher jobs persist here; the emptyDir outlives container restarts (kill -9,
            # OOM) but not the pod: bind a PersistentVolumeClaim to keep jobs across pods.
            - {name: RELIT_JOB_DIR, value: /var/lib/relit/jobs}
            # Required: the server refuses to serve 0.0.0.0 without a token (create it with
            # `kubectl create secret generic relit-auth --from-literal=token=...`).
            - name: RELIT_TOKEN
              valueFrom:
                secretKeyRef: {name: relit-auth, key: token}
          volumeMounts:
            - {name: jobs, mountPath: /var/lib/relit/jobs}
          ports:
            - {name: grpc, containerPort: 50051}
            - {name: metrics, containerPort: 9464}
          resources:
            requests: {cpu: "2", memory: 2Gi}
            limits: {cpu: "4", memory: 4Gi, nvidia.com/gpu: 1}
          startupProbe:
            grpc: {port: 50051, service: relit.v1.Relit}
            periodSeconds: 2
            failureThreshold: 60
          readinessProbe:
            grpc: {port: 50051, service: relit.v1.Relit}
            periodSeconds: 5
          livenessProbe:
            grpc: {port: 50051}
            periodSeconds: 10
      volumes:
        - name: jobs
          emptyDir: {}
