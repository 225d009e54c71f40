# The in-cluster address of the replicas, port 50051 (gRPC over HTTP/2
# cleartext; appProtocol tells ingress controllers and meshes so).
#
# A ClusterIP Service balances connections, not calls, and gRPC keeps one
# connection open: for call-level balancing put nginx in front (the
# deploy/nginx template with `server circumplex:50051` resolved per pod, an
# ingress-nginx `backend-protocol: GRPC` ingress, or a mesh).
apiVersion: v1
kind: Service
metadata:
  name: circumplex
  labels:
    app.kubernetes.io/name: circumplex
spec:
  type: ClusterIP
  selector:
    app.kubernetes.io/name: circumplex
    app.kubernetes.io/component: server
  ports:
    - name: grpc
      port: 50051
      targetPort: grpc
      protocol: TCP
      appProtocol: kubernetes.io/h2c
