# expect: Deployment/edgefly-uav1-mpc-a spec.template.spec.affinity.nodeAffinity.requiredDuringSchedulingIgnoredDuringExecution.nodeSelectorTerms[0].matchExpresions unknown-field
# A typo inside a free-form values block: mpc.affinity is handed to the pod spec as it is, so
# values.schema.json and `helm lint --strict` accept it (api_schemas.py checks that they do); the
# API server's strict field validation rejects it, and so must the schema test.
mpc:
  affinity:
    nodeAffinity:
      requiredDuringSchedulingIgnoredDuringExecution:
        nodeSelectorTerms:
          - matchExpresions:
              - key: node-role.kubernetes.io/control-plane
                operator: DoesNotExist
