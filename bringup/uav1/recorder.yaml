# Records the run: CSV per stream, cpu.csv and summary.json into output_dir.
namespace: uav1
output_dir: runs/latest
cpu:
  processes: "edgefly-mpc"
metrics:
  port: 9105
