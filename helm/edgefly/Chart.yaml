# edgefly's Kubernetes deployment: the paper's second edge architecture (a master node running the
# ROS-master role, here two redundant Fast DDS discovery servers, and worker nodes running the MPC).
apiVersion: v2
name: edgefly
description: Remote NMPC for a multirotor over Fast DDS - discovery servers, MPC per vehicle, optional simulated robot
type: application
version: 0.1.0
appVersion: "0.1.0"
kubeVersion: ">=1.27.0-0"
keywords: [robotics, mpc, uav, dds, edge]
home: https://example.invalid/edgefly
maintainers:
  - name: edgefly
