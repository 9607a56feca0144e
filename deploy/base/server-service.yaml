apiVersion: v1
kind: Service
metadata:
  name: shellsmooth
  labels:
    app.kubernetes.io/name: shellsmooth
    app.kubernetes.io/component: server
spec:
  type: ClusterIP
  selector:
    app.kubernetes.io/name: shellsmooth
    app.kubernetes.io/component: server
  ports:
    - name: grpc
      port: 50051
      targetPort: grpc
      protocol: TCP
      appProtocol: grpc
