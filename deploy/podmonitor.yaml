apiVersion: monitoring.coreos.com/v1
kind: PodMonitor
metadata:
  name: relit
  labels: {app: relit}
spec:
  selector:
    matchLabels: {app: relit}
  podMetricsEndpoints:
    - {port: metrics, path: /metrics, interval: 15s}
