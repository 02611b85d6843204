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
            - name: RELIT_TOKEN
              valueFrom:
                secretKeyRef: {name: relit-auth, key: token, optional: true}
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
