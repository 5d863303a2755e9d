#!/usr/bin/env python3
"""system.helm.api_schemas: every object `helm template` renders, for every variant of the chart,
validated strictly against the Kubernetes API's OpenAPI schemas (npm kubernetes-models, Kubernetes
1.36.0; the ServiceMonitor against @kubernetes-models/prometheus-operator) by
test/ecosystem/k8s-validate.mjs: types, required fields, enums, and - as the API server's strict
field validation - every field the schema does not define. Rendered with --kube-version 1.36.0,
the helm test hooks included.

Variants: the chart's values (security on, simple discovery), every helm/edgefly/ci/*-values.yaml
(discovery servers, fleet of three vehicles, hot standby, no host networking, security off,
simulation, ServiceMonitor + Grafana dashboard), the simulation with security off (the smoke
test's set-up), and the ServiceMonitor + dashboard without host networking in another namespace.
Negative cases in the same run, each of which must be rejected with exactly the listed errors:
test-only values files (api-bad-values/*.yaml: typos in free-form values blocks that
values.schema.json and `helm lint --strict` accept - checked here - and the API server rejects) and
rendered objects patched in memory (misspelled keys at the top of a spec, in a container, inside a
probe, in a ServiceMonitor endpoint; a wrong type; an over-long port name).
Exits 1 if any variant has an error or any negative case is not rejected as expected."""
import copy
import glob
import json
import os
import shutil
import subprocess
import sys
import tempfile

import yaml

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.normpath(os.path.join(HERE, "..", "..", ".."))
CHART = os.environ.get("EDGEFLY_CHART") or os.path.join(ROOT, "helm", "edgefly")
ECOSYSTEM = os.path.join(ROOT, "test", "ecosystem")
KUBE_VERSION = "1.36.0"  # the schemas' version (test/ecosystem/k8s-schema.mjs)
RELEASE, NAMESPACE = "edgefly", "edgefly"


def helm(*args):
    return subprocess.run(["helm", *args], capture_output=True, text=True, timeout=120)


def render(*args):
    r = helm("template", RELEASE, CHART, "--namespace", NAMESPACE, "--kube-version", KUBE_VERSION, *args)
    if r.returncode != 0:
        sys.exit("api_schemas: FAIL helm template %s:\n%s" % (" ".join(args), r.stderr))
    # json round trip: YAML timestamps and the like become what the API server would read.
    return json.loads(json.dumps([d for d in yaml.safe_load_all(r.stdout) if d], default=str))


def write(tmp, name, text):
    path = os.path.join(tmp, name)
    with open(path, "w") as fh:
        fh.write(text)
    return path


def find(objs, kind, name):
    return next(o for o in objs if o["kind"] == kind and o["metadata"]["name"] == name)


def main():
    tmp = tempfile.mkdtemp(prefix="edgefly-api-schemas.")
    cases = []
    ci = sorted(glob.glob(os.path.join(CHART, "ci", "*-values.yaml")))
    variants = [("chart-values (security on)", [])]
    variants += [("ci/" + os.path.basename(f), ["-f", f]) for f in ci]
    variants.append(("simulation, security off (the smoke test's)", [
        "-f", os.path.join(CHART, "ci", "simulation-values.yaml"), "--set", "security.enabled=false"]))
    obs2 = write(tmp, "observability-2.yaml", "hostNetwork: false\nsecurity:\n  enabled: false\nsimulation:\n  enabled: true\n"
                 "serviceMonitor:\n  enabled: true\n  interval: 30s\n  scrapeTimeout: 10s\n"
                 "grafana:\n  dashboard:\n    enabled: true\n    namespace: monitoring\n    label: grafana.example/dashboard\n    labelValue: edgefly\n")
    variants.append(("ServiceMonitor + dashboard, no host networking, dashboard in namespace monitoring", ["-f", obs2]))
    rendered = {}
    for name, args in variants:
        rendered[name] = render(*args)
        cases.append({"name": name, "objects": rendered[name], "expect": None})
    kinds = sorted({o["kind"] for objs in rendered.values() for o in objs})
    for must in ("ServiceMonitor", "ConfigMap", "Deployment", "Service", "Pod", "PodDisruptionBudget", "PriorityClass"):
        if must not in kinds:
            sys.exit("api_schemas: FAIL no variant renders a %s (kinds rendered: %s): the variants do not cover the chart" % (must, kinds))

    # --- Negative: test-only values files that helm accepts and the API server rejects.
    bad_files = sorted(glob.glob(os.path.join(HERE, "api-bad-values", "*.yaml")))
    if not bad_files:
        sys.exit("api_schemas: FAIL no api-bad-values/*.yaml")
    for f in bad_files:
        expect = []
        with open(f) as fh:
            for line in fh:
                if line.startswith("# expect: "):
                    obj, path, kind = line[len("# expect: "):].split()
                    expect.append({"object": obj, "path": path, "kind": kind})
        if not expect:
            sys.exit("api_schemas: FAIL %s has no '# expect: KIND/NAME PATH ERROR-KIND' line" % f)
        lint = helm("lint", "--strict", CHART, "-f", f)
        if lint.returncode != 0:
            sys.exit("api_schemas: FAIL %s: helm lint --strict rejects it, so it shows nothing helm misses:\n%s" % (f, lint.stdout + lint.stderr))
        print("ok   %s: helm lint --strict and values.schema.json accept it" % os.path.relpath(f, ROOT))
        cases.append({"name": "values file " + os.path.basename(f), "objects": render("-f", f), "expect": expect})

    # --- Negative: rendered objects patched in memory, one defect each.
    base = rendered["chart-values (security on)"]
    obs = rendered["ci/observability-values.yaml"]
    mpc = ("Deployment", RELEASE + "-uav1-mpc-a")

    def patched(objs, target, fn):
        objs = copy.deepcopy(objs)
        fn(find(objs, *target))
        return objs

    def c0(o):
        return o["spec"]["template"]["spec"]["containers"][0]

    def rename(d, old, new):
        d[new] = d.pop(old)

    cpath = "spec.template.spec.containers[0]"
    patches = [
        ("spec.replicaz", base, mpc, lambda o: rename(o["spec"], "replicas", "replicaz"), "spec.replicaz", "unknown-field"),
        ("livenesProbe in the MPC container", base, mpc, lambda o: rename(c0(o), "livenessProbe", "livenesProbe"),
         cpath + ".livenesProbe", "unknown-field"),
        # A misspelled required key is two errors, as on the API server: the unknown key and the missing one.
        ("livenessProbe.httpGet.portt", base, mpc, lambda o: rename(c0(o)["livenessProbe"]["httpGet"], "port", "portt"),
         [(cpath + ".livenessProbe.httpGet.portt", "unknown-field"), (cpath + ".livenessProbe.httpGet", "schema")]),
        ("volumeMounts[0].mountpath", base, mpc, lambda o: rename(c0(o)["volumeMounts"][0], "mountPath", "mountpath"),
         [(cpath + ".volumeMounts[0].mountpath", "unknown-field"), (cpath + ".volumeMounts[0]", "schema")]),
        ("ServiceMonitor endpoints[0].intervall", obs, ("ServiceMonitor", RELEASE),
         lambda o: rename(o["spec"]["endpoints"][0], "interval", "intervall"), "spec.endpoints[0].intervall", "unknown-field"),
        ("replicas: \"abc\"", base, mpc, lambda o: o["spec"].__setitem__("replicas", "abc"), "spec.replicas", "schema"),
        ("a 16-character container port name", base, mpc, lambda o: c0(o)["ports"][0].__setitem__("name", "metrics-of-mpc-a"),
         cpath + ".ports[0].name", "api-rule"),
    ]
    broken = 0
    for name, objs, target, fn, *want in patches:
        want = want[0] if len(want) == 1 else [tuple(want)]
        try:
            objs = patched(objs, target, fn)
        except (KeyError, IndexError, StopIteration) as e:
            print("FAIL negative patched: %s: cannot be made, the render lacks %s/%s or its field %s" % (name, target[0], target[1], e))
            broken += 1
            continue
        cases.append({"name": "patched: " + name, "objects": objs,
                      "expect": [{"object": "%s/%s" % target, "path": path, "kind": kind} for path, kind in want]})
    batch = write(tmp, "batch.json", json.dumps(cases))
    try:
        rc = subprocess.run(["node", os.path.join(ECOSYSTEM, "k8s-validate.mjs"), batch], cwd=ECOSYSTEM, timeout=600).returncode
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    return 1 if broken else rc


if __name__ == "__main__":
    sys.exit(main())
