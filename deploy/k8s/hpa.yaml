# Scales the replicas on CPU: the engine work is CPU-bound (one worker per
# requested core), so CPU utilisation is the load signal. Scale-down is slow
# so a burst of long Stylize calls is not cut short by pods leaving.
apiVersion: autoscaling/v2
kind: HorizontalPodAutoscaler
metadata:
  name: circumplex
  labels:
    app.kubernetes.io/name: circumplex
spec:
  scaleTargetRef:
    apiVersion: apps/v1
    kind: Deployment
    name: circumplex
  minReplicas: 2
  maxReplicas: 10
  metrics:
    - type: Resource
      resource:
        name: cpu
        target:
          type: Utilization
          averageUtilization: 70
  behavior:
    scaleDown:
      stabilizationWindowSeconds: 300
      policies:
        - type: Pods
          value: 1
          periodSeconds: 60
