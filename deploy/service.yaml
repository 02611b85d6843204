# gRPC rides on long-lived HTTP/2 connections: a plain L4 Service pins every stream of a
# client to one pod. Balance per stream with an L7 proxy (Envoy, an Ingress/Gateway with
# gRPC support, or a service mesh); the headless service lets such proxies and client-side
# balancers see every pod.
apiVersion: v1
kind: Service
metadata:
  name: relit
  labels: {app: relit}
spec:
  selector: {app: relit}
  ports:
    - {name: grpc, port: 50051, targetPort: grpc, appProtocol: kubernetes.io/h2c}
    - {name: metrics, port: 9464, targetPort: metrics}
---
apiVersion: v1
kind: Service
metadata:
  name: relit-headless
  labels: {app: relit}
spec:
  clusterIP: None
  selector: {app: relit}
  ports:
    - {name: grpc, port: 50051, targetPort: grpc, appProtocol: kubernetes.io/h2c}
