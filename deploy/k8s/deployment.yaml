# circumplex-server replicas. Readiness asks grpc.health.v1 about the
# circumplex.v1.StylizerService service (NOT_SERVING while the bundle loads and
# while shutting down, so no calls are routed to a pod that cannot serve
# them); liveness asks about the whole server (""), which stays SERVING
# while it is up. Native gRPC probes need Kubernetes >= 1.24 (GA in 1.27).
apiVersion: apps/v1
kind: Deployment
metadata:
  name: circumplex
  labels:
    app.kubernetes.io/name: circumplex
    app.kubernetes.io/component: server
spec:
  replicas: 2
  selector:
    matchLabels:
      app.kubernetes.io/name: circumplex
      app.kubernetes.io/component: server
  template:
    metadata:
      labels:
        app.kubernetes.io/name: circumplex
        app.kubernetes.io/component: server
    spec:
      # More than the server's --shutdown-grace-ms, so calls in flight end.
      terminationGracePeriodSeconds: 30
      securityContext:
        runAsNonRoot: true
        runAsUser: 10001
        runAsGroup: 10001
        seccompProfile:
          type: RuntimeDefault
      containers:
        - name: circumplex-server
          image: circumplex:latest  # built from deploy/Dockerfile; pin a digest in production
          ports:
            - name: grpc
              containerPort: 50051
              protocol: TCP
          env:
            - name: CIRCUMPLEX_LISTEN
              value: "0.0.0.0:50051"
            - name: CIRCUMPLEX_BUNDLE
              value: /usr/share/circumplex/default.bundle
            # One engine thread per requested CPU (the HPA scales on CPU).
            - name: CIRCUMPLEX_WORKERS
              value: "2"
            - name: CIRCUMPLEX_QUEUE_LENGTH
              value: "16"
            - name: CIRCUMPLEX_SHUTDOWN_GRACE_MS
              value: "20000"
            - name: CIRCUMPLEX_LOG_FORMAT
              value: json
          resources:
            requests:
              cpu: "2"
              memory: 512Mi
            limits:
              memory: 2Gi
          readinessProbe:
            grpc:
              port: 50051
              service: circumplex.v1.StylizerService
            initialDelaySeconds: 2
            periodSeconds: 5
            timeoutSeconds: 3
            failureThreshold: 2
          livenessProbe:
            grpc:
              port: 50051
              service: ""
            initialDelaySeconds: 10
            periodSeconds: 10
            timeoutSeconds: 5
            failureThreshold: 3
          startupProbe:
            grpc:
              port: 50051
              service: ""
            periodSeconds: 2
            failureThreshold: 30
          securityContext:
            allowPrivilegeEscalation: false
            readOnlyRootFilesystem: true
            capabilities:
              drop: ["ALL"]
          volumeMounts:
            - name: bundles
              mountPath: /etc/circumplex/bundles
              readOnly: true
            - name: tls
              mountPath: /etc/circumplex/tls
              readOnly: true
      volumes:
        # Other bundles: a ConfigMap (bundles are ~150 KB, under its 1 MiB
        # limit) with CIRCUMPLEX_BUNDLE=/etc/circumplex/bundles/NAME.bundle.
        - name: bundles
          configMap:
            name: circumplex-bundles
            optional: true
        # TLS material (server.crt, server.key, client-ca.crt, token).
        - name: tls
          secret:
            secretName: circumplex-tls
            optional: true
