// Unit checks of the strict Kubernetes validator (k8s-schema.mjs), run by ctest
// (system.helm.k8s_validator): known-good objects pass, and each kind of defect is caught with its
// path - a wrong type, a missing required field, a misspelled key at the top of a spec, inside a
// container, deeper inside a probe, in a ServiceMonitor endpoint - while maps, int-or-string and
// free-form objects are accepted. Prints one line per case; exits 1 if any case went wrong.
import { validateObject, KUBERNETES_VERSION } from "./k8s-schema.mjs";

const clone = (o) => JSON.parse(JSON.stringify(o));

const deployment = {
  apiVersion: "apps/v1",
  kind: "Deployment",
  metadata: { name: "edgefly-uav1-mpc-a", labels: { "app.kubernetes.io/name": "edgefly", "edgefly.io/vehicle": "uav1" },
              annotations: { "checksum/config": "abc", "prometheus.io/port": "9103" } },
  spec: {
    replicas: 1,
    strategy: { type: "RollingUpdate", rollingUpdate: { maxSurge: 1, maxUnavailable: "25%" } },
    selector: { matchLabels: { "app.kubernetes.io/name": "edgefly" } },
    template: {
      metadata: { labels: { "app.kubernetes.io/name": "edgefly" } },
      spec: {
        hostNetwork: true,
        nodeSelector: { "kubernetes.io/os": "linux" },
        securityContext: { runAsNonRoot: true, runAsUser: 10001, seccompProfile: { type: "RuntimeDefault" } },
        containers: [{
          name: "mpc",
          image: "edgefly/edgefly:0.1.0",
          command: ["edgefly-mpc", "--metrics-port", "9103"],
          ports: [{ name: "metrics", containerPort: 9103, hostPort: 9103, protocol: "TCP" }],
          livenessProbe: { httpGet: { path: "/healthz", port: 9103 }, periodSeconds: 2 },
          readinessProbe: { httpGet: { path: "/healthz", port: "metrics" }, periodSeconds: 2 },
          resources: { requests: { cpu: "1", memory: "512Mi" }, limits: { cpu: 1, memory: "512Mi" } },
          securityContext: { readOnlyRootFilesystem: true, capabilities: { drop: ["ALL"] } },
          volumeMounts: [{ name: "tmp", mountPath: "/tmp" }],
        }],
        volumes: [{ name: "tmp", emptyDir: { sizeLimit: "64Mi" } }, { name: "cfg", configMap: { name: "c", defaultMode: 288 } }],
      },
    },
  },
};

const serviceMonitor = {
  apiVersion: "monitoring.coreos.com/v1",
  kind: "ServiceMonitor",
  metadata: { name: "edgefly", labels: { release: "kube-prometheus-stack" } },
  spec: {
    selector: { matchLabels: { "edgefly.io/metrics": "true" } },
    namespaceSelector: { matchNames: ["edgefly"] },
    podTargetLabels: ["edgefly.io/replica"],
    endpoints: [{ port: "metrics", path: "/metrics", interval: "10s", scrapeTimeout: "5s" }],
  },
};

const controllerRevision = {  // data is runtime.RawExtension: free-form
  apiVersion: "apps/v1", kind: "ControllerRevision", metadata: { name: "r1" }, revision: 1,
  data: { anything: { goes: [1, 2] } },
};

const priorityClass = {  // "description" has no constraint, so its compiled validator never reads it
  apiVersion: "scheduling.k8s.io/v1", kind: "PriorityClass", metadata: { name: "edgefly-mpc" },
  value: 1000000, globalDefault: false, preemptionPolicy: "PreemptLowerPriority", description: "the MPC",
};

function edit(obj, fn) { const o = clone(obj); fn(o); return o; }
const c0 = (o) => o.spec.template.spec.containers[0];

// [name, object, expected: null (valid) | {kind, path}]
const cases = [
  ["known-good Deployment", deployment, null],
  ["known-good ServiceMonitor", serviceMonitor, null],
  ["free-form RawExtension accepted (reported unchecked)", controllerRevision, null],
  ["labels/annotations/nodeSelector maps take any key", edit(deployment, (o) => { o.spec.template.spec.nodeSelector["x.example/any"] = "y"; }), null],
  ["int-or-string: probe port by name and number", deployment, null],
  ["PriorityClass.description (declared, unconstrained) accepted", priorityClass, null],
  ["misspelled unconstrained key: PriorityClass.descripton", edit(priorityClass, (o) => { o.descripton = o.description; delete o.description; }),
   { kind: "unknown-field", path: "descripton" }],
  ["'description' where no type declares it: a container", edit(deployment, (o) => { c0(o).description = "x"; }),
   { kind: "unknown-field", path: "spec.template.spec.containers[0].description" }],
  ["enum: imagePullPolicy Sometimes", edit(deployment, (o) => { c0(o).imagePullPolicy = "Sometimes"; }),
   { kind: "schema", path: "spec.template.spec.containers[0].imagePullPolicy" }],
  ["wrong type: PriorityClass value 1e+06 read as a string", edit(priorityClass, (o) => { o.value = "1e+06"; }), { kind: "schema", path: "value" }],
  ["wrong type: replicas \"abc\"", edit(deployment, (o) => { o.spec.replicas = "abc"; }), { kind: "schema", path: "spec.replicas" }],
  ["wrong type: int-or-string port given an object", edit(deployment, (o) => { c0(o).livenessProbe.httpGet.port = { n: 1 }; }),
   { kind: "schema", path: "spec.template.spec.containers[0].livenessProbe.httpGet.port" }],
  ["missing required: Deployment without selector", edit(deployment, (o) => { delete o.spec.selector; }), { kind: "schema", path: "spec" }],
  ["misspelled key: spec.replicaz", edit(deployment, (o) => { o.spec.replicaz = 2; }), { kind: "unknown-field", path: "spec.replicaz" }],
  ["misspelled key in a container: livenesProbe",
   edit(deployment, (o) => { c0(o).livenesProbe = c0(o).livenessProbe; delete c0(o).livenessProbe; }),
   { kind: "unknown-field", path: "spec.template.spec.containers[0].livenesProbe" }],
  ["nested misspelling: livenessProbe.httpGet.portt", edit(deployment, (o) => { c0(o).livenessProbe.httpGet.portt = 1; }),
   { kind: "unknown-field", path: "spec.template.spec.containers[0].livenessProbe.httpGet.portt" }],
  ["nested misspelling in a volume: emptyDir.sizeLimitt", edit(deployment, (o) => { o.spec.template.spec.volumes[0].emptyDir.sizeLimitt = "1Mi"; }),
   { kind: "unknown-field", path: "spec.template.spec.volumes[0].emptyDir.sizeLimitt" }],
  ["misspelled key in metadata: metadata.label", edit(deployment, (o) => { o.metadata.label = { a: "b" }; }), { kind: "unknown-field", path: "metadata.label" }],
  ["misspelled key in a ServiceMonitor endpoint: intervall", edit(serviceMonitor, (o) => { o.spec.endpoints[0].intervall = "5s"; }),
   { kind: "unknown-field", path: "spec.endpoints[0].intervall" }],
  ["beta API rejected: policy/v1beta1 PodDisruptionBudget",
   { apiVersion: "policy/v1beta1", kind: "PodDisruptionBudget", metadata: { name: "p" }, spec: {} }, { kind: "model", path: "(root)" }],
  ["unknown kind rejected", { apiVersion: "v1", kind: "Podd", metadata: { name: "p" } }, { kind: "model", path: "(root)" }],
  ["API rule: port name longer than 15 characters", edit(deployment, (o) => { c0(o).ports[0].name = "mpc-metrics-port-a"; }),
   { kind: "api-rule", path: "spec.template.spec.containers[0].ports[0].name" }],
  ["API rule: label value with a space", edit(deployment, (o) => { o.metadata.labels["edgefly.io/vehicle"] = "uav 1"; }),
   { kind: "api-rule", path: "metadata.labels.edgefly.io/vehicle" }],
];

let failed = 0;
console.log(`k8s validator self-test (schemas of Kubernetes ${KUBERNETES_VERSION})`);
for (const [name, obj, want] of cases) {
  const r = await validateObject(obj);
  let ok, detail;
  if (want === null) {
    ok = r.errors.length === 0;
    detail = ok ? (r.unchecked.length ? `valid; unchecked free-form: ${r.unchecked.map((u) => u.path).join(", ")}` : "valid")
                : "unexpected errors: " + r.errors.map((e) => `${e.kind} ${e.path}: ${e.message}`).join("; ");
  } else {
    const hit = r.errors.find((e) => e.kind === want.kind && e.path === want.path);
    ok = Boolean(hit);
    detail = ok ? `rejected: ${hit.kind} ${hit.path}: ${hit.message}`
                : `expected ${want.kind} at ${want.path}, got: ` + (r.errors.map((e) => `${e.kind} ${e.path}: ${e.message}`).join("; ") || "no error");
  }
  if (!ok) failed++;
  console.log(`${ok ? "ok  " : "FAIL"} ${name}: ${detail}`);
}
// The free-form case must really have been seen as free-form (not silently as a checked struct).
const cr = await validateObject(controllerRevision);
const freeForm = cr.unchecked.some((u) => u.path === "data");
if (!freeForm) failed++;
console.log(`${freeForm ? "ok  " : "FAIL"} RawExtension 'data' reported as unchecked free-form`);
console.log(failed ? `k8s validator self-test: ${failed} of ${cases.length + 1} cases FAILED` : `k8s validator self-test: all ${cases.length + 1} cases passed`);
process.exit(failed ? 1 : 0);
