# Kubernetes Indexed Job: 4 shards of one sweep (JOB_COMPLETION_INDEX 0..3 = shards 1/4..4/4),
# then a merge Job. Every pod writes into the same ReadWriteMany volume, each its own files.
#
#   kubectl apply -f deploy/k8s_sweep.yaml -l step=shards
#   kubectl wait --for=condition=complete job/sandbox-sweep --timeout=2h
#   kubectl apply -f deploy/k8s_sweep.yaml -l step=merge
#
# The image needs the `sandbox` binary (cargo install --path crates/sandbox) and the repository's
# assets/ (the shipped config and URDF) at /work.
apiVersion: v1
kind: PersistentVolumeClaim
metadata:
  name: sandbox-sweep-out
  labels: {step: shards}
spec:
  accessModes: [ReadWriteMany]
  resources:
    requests:
      storage: 1Gi
---
apiVersion: batch/v1
kind: Job
metadata:
  name: sandbox-sweep
  labels: {step: shards}
spec:
  completions: 4
  parallelism: 4
  completionMode: Indexed
  backoffLimitPerIndex: 3        # a failed or evicted shard restarts and resumes its rows
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: shard
          image: sandbox:latest
          workingDir: /work
          command: [sandbox, sweep,
                    --vary, "perturbation.latency.sensor_steps=0,5,10,20", --seeds, "25",
                    --set, "perturbation.sensing.joint_angle_noise=5e-4",
                    --jobs, "2", --quiet, --out, /out/sweep_delay,
                    --shard-from-env, --shard-count, "4"]   # n = completions
          resources:
            requests: {cpu: "2"}
          volumeMounts:
            - {name: out, mountPath: /out}
      volumes:
        - name: out
          persistentVolumeClaim: {claimName: sandbox-sweep-out}
---
# Apply after the shards completed (it fails loudly, naming what is missing, if one is not).
apiVersion: batch/v1
kind: Job
metadata:
  name: sandbox-sweep-merge
  labels: {step: merge}
spec:
  backoffLimit: 0
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: merge
          image: sandbox:latest
          workingDir: /work
          command: [sandbox, sweep, merge, /out/sweep_delay]
          volumeMounts:
            - {name: out, mountPath: /out}
      volumes:
        - name: out
          persistentVolumeClaim: {claimName: sandbox-sweep-out}
