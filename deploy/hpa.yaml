# Scale on open sessions per pod (relit_sessions_active via a custom-metrics adapter such as
# prometheus-adapter), keeping headroom below --max-sessions.
apiVersion: autoscaling/v2
kind: HorizontalPodAutoscaler
metadata:
  name: relit
spec:
  scaleTargetRef: {apiVersion: apps/v1, kind: Deployment, name: relit}
  minReplicas: 2
  maxReplicas: 32
  metrics:
    - type: Pods
      pods:
        metric: {name: relit_sessions_active}
        target: {type: AverageValue, averageValue: "6"}
