#!/usr/bin/env python3
"""system.helm.render: renders the edgefly chart for each scenario and asserts on the objects -
placement, probes, QoS, discovery addresses, one MPC per vehicle, hot standby, security, labels,
checksum annotations, and the discovery mode: with security on and security.discovery=simple (the
default) no discovery server and simple discovery in every participant; with server, or with
security off, the discovery servers. Every security-on scenario is rendered both ways. Also the
metrics Services (each selects exactly its component's pod and names real container ports), the
optional ServiceMonitor and Grafana dashboard ConfigMap, and the helm test Pod (its script is
files/test-loop.sh, its bounds come from tests.*, its scrape targets are the metrics Services).
Prints every check; exits 1 if any failed. Needs helm and PyYAML."""
import json
import os
import shutil
import subprocess
import sys
import tempfile

import yaml

HERE = os.path.dirname(os.path.abspath(__file__))
# EDGEFLY_CHART: render another copy of the chart (used to check that these checks can fail).
CHART = os.environ.get("EDGEFLY_CHART") or os.path.normpath(os.path.join(HERE, "..", "..", "..", "helm", "edgefly"))
RELEASE, NAMESPACE = "edgefly", "edgefly"
CP_LABEL = "node-role.kubernetes.io/control-plane"

passed, failed = 0, []


def check(cond, what):
    global passed
    if cond:
        passed += 1
    else:
        failed.append(what)
        print("FAIL " + what)
    return cond


def helm_template(*args):
    cmd = ["helm", "template", RELEASE, CHART, "--namespace", NAMESPACE] + list(args)
    return subprocess.run(cmd, capture_output=True, text=True, timeout=60)


def render(*args):
    out = helm_template(*args)
    if out.returncode != 0:
        print("FAIL rendering %s:\n%s" % (" ".join(args), out.stderr))
        sys.exit(1)
    return [d for d in yaml.safe_load_all(out.stdout) if d]


def discovery_mode(v):
    """"simple" (security on, no servers), "server" (security on, secure servers) or "off"."""
    sec = v["security"]
    return sec.get("discovery") if sec["enabled"] else "off"


def simple_discovery_arg(c):
    """Whether a container is started with `--set dds.discovery=simple` (command or args; an
    `sh -c` script: in its text)."""
    cmd = c.get("command", []) + c.get("args", [])
    if cmd[:2] == ["sh", "-c"]:
        return "--set dds.discovery=simple" in cmd[2]
    return any(a == "--set" and b == "dds.discovery=simple" for a, b in zip(cmd, cmd[1:]))


def values(*files):
    """The chart's values.yaml overlaid with the scenario files (shallow enough for our checks)."""
    def merge(a, b):
        for k, v in b.items():
            if isinstance(v, dict) and isinstance(a.get(k), dict):
                merge(a[k], v)
            else:
                a[k] = v
        return a
    v = yaml.safe_load(open(os.path.join(CHART, "values.yaml")))
    for f in files:
        merge(v, yaml.safe_load(open(f)) or {})
    return v


def kind(objs, k, component=None):
    return [o for o in objs if o["kind"] == k and
            (component is None or o["metadata"]["labels"].get("app.kubernetes.io/component") == component)]


def pod_spec(o):
    return o["spec"] if o["kind"] == "Pod" else o["spec"]["template"]["spec"]


def env_of(c):
    return {e["name"]: e.get("value") for e in c.get("env", [])}


def node_terms(spec):
    aff = spec.get("affinity", {}).get("nodeAffinity", {})
    req = aff.get("requiredDuringSchedulingIgnoredDuringExecution", {})
    return [e for t in req.get("nodeSelectorTerms", []) for e in t.get("matchExpressions", [])]


def anti_terms(spec):
    anti = spec.get("affinity", {}).get("podAntiAffinity", {})
    terms = list(anti.get("requiredDuringSchedulingIgnoredDuringExecution", []))
    terms += [w["podAffinityTerm"] for w in anti.get("preferredDuringSchedulingIgnoredDuringExecution", [])]
    return terms, bool(anti.get("requiredDuringSchedulingIgnoredDuringExecution"))


def cpu_is_integer(q):
    return str(q).isdigit() and int(q) >= 1


def check_scenario(name, files):
    args = sum((["-f", f] for f in files), [])
    objs = render(*args)
    v = values(*files)
    print("== scenario %s: %d objects" % (name, len(objs)))
    servers = v["discovery"]["servers"]
    host_net = v["hostNetwork"]
    sec = v["security"]
    mode = discovery_mode(v)
    check(sec.get("discovery") in ("simple", "server"), "%s: security.discovery is simple or server (got %s)" % (name, sec.get("discovery")))
    servers_on = mode != "simple"
    modes_seen.setdefault(mode, []).append(name)
    vehicles = v["vehicles"]
    replicas = v["mpc"]["replicas"]
    if v["discovery"]["hostAddresses"]:
        addrs = ["%s:%d" % (a, s["port"]) for a, s in zip(v["discovery"]["hostAddresses"], servers)]
    else:
        addrs = ["%s-discovery-%d.%s.svc.cluster.local:%d" % (RELEASE, i, NAMESPACE, s["port"])
                 for i, s in enumerate(servers)]
    want_ds = ";".join(addrs)

    # --- labels: standard set everywhere; selectors stable (no chart/app version).
    for o in objs:
        labels = o["metadata"].get("labels", {})
        for key in ("app.kubernetes.io/name", "app.kubernetes.io/instance", "app.kubernetes.io/version",
                    "app.kubernetes.io/managed-by", "helm.sh/chart"):
            check(key in labels, "%s %s %s: label %s" % (name, o["kind"], o["metadata"]["name"], key))
        sels = []
        if o["kind"] in ("Deployment", "PodDisruptionBudget"):
            sels.append(o["spec"]["selector"]["matchLabels"])
        if o["kind"] == "Service":
            sels.append(o["spec"]["selector"])
        for s in sels:
            check(not ({"helm.sh/chart", "app.kubernetes.io/version"} & set(s)),
                  "%s %s %s: selector carries no version" % (name, o["kind"], o["metadata"]["name"]))
        if o["kind"] == "Deployment":
            tl = o["spec"]["template"]["metadata"]["labels"]
            check(all(tl.get(k) == val for k, val in sels[0].items()),
                  "%s %s: pod labels match its selector" % (name, o["metadata"]["name"]))

    # --- every pod: non-root, no privilege, read-only root, pinned image, host networking as set.
    pods = kind(objs, "Deployment") + kind(objs, "Pod")
    for o in pods:
        spec, n = pod_spec(o), o["metadata"]["name"]
        check(spec["securityContext"].get("runAsNonRoot") is True and spec["securityContext"].get("runAsUser") == 10001,
              "%s %s: runs as uid 10001, non-root" % (name, n))
        check(spec.get("hostNetwork") == host_net, "%s %s: hostNetwork=%s" % (name, n, host_net))
        check(spec.get("dnsPolicy") == ("ClusterFirstWithHostNet" if host_net else "ClusterFirst"),
              "%s %s: dnsPolicy fits hostNetwork" % (name, n))
        for c in spec["containers"]:
            sc = c["securityContext"]
            check(sc.get("privileged") is False and sc.get("allowPrivilegeEscalation") is False
                  and sc.get("readOnlyRootFilesystem") is True, "%s %s/%s: not privileged, read-only root" % (name, n, c["name"]))
            check(c["image"] == "edgefly/edgefly:0.1.0", "%s %s/%s: image edgefly/edgefly:0.1.0 (got %s)" % (name, n, c["name"], c["image"]))
            check(c["resources"]["requests"] == c["resources"]["limits"], "%s %s/%s: requests == limits" % (name, n, c["name"]))
            for p in c.get("ports", []):
                check(("hostPort" in p) == host_net, "%s %s/%s: hostPort only with hostNetwork" % (name, n, c["name"]))

    # --- discovery servers: ids 0..n-1, ports, control-plane placement, Recreate, spread, Services.
    # None at all with secure simple discovery (Fast DDS 2.9.1's secure server aborts).
    disc = sorted(kind(objs, "Deployment", "discovery"), key=lambda o: o["metadata"]["name"])
    if servers_on:
        check(len(disc) == len(servers) >= 2, "%s (%s): %d discovery Deployments (want %d >= 2)" % (name, mode, len(disc), len(servers)))
    else:
        check(not [o for o in objs if o["metadata"]["labels"].get("app.kubernetes.io/component") == "discovery"],
              "%s (simple): no discovery server objects at all (got %s)" % (
                  name, [o["kind"] + "/" + o["metadata"]["name"] for o in kind(objs, "Deployment", "discovery") + kind(objs, "Service", "discovery")]))
    for i, o in enumerate(disc):
        spec = pod_spec(o)
        cmd = spec["containers"][0]["command"]
        want = ["fastdds", "discovery", "-i", str(i), "-l", "0.0.0.0", "-p", str(servers[i]["port"])]
        check(cmd[:8] == want, "%s discovery-%d: command %s (got %s)" % (name, i, " ".join(want), " ".join(cmd)))
        check(("-x" in cmd) == sec["enabled"], "%s discovery-%d: security profile (-x) iff security.enabled" % (name, i))
        check(o["spec"]["strategy"]["type"] == "Recreate", "%s discovery-%d: strategy Recreate" % (name, i))
        check({"key": CP_LABEL, "operator": "Exists"} in node_terms(spec), "%s discovery-%d: required on control-plane" % (name, i))
        check(any(t.get("key") == CP_LABEL and t.get("effect") == "NoSchedule" for t in spec.get("tolerations", [])),
              "%s discovery-%d: tolerates control-plane NoSchedule" % (name, i))
        terms, _ = anti_terms(spec)
        check(any(t["topologyKey"] == "kubernetes.io/hostname" and
                  t["labelSelector"]["matchLabels"].get("app.kubernetes.io/component") == "discovery" for t in terms),
              "%s discovery-%d: anti-affinity between servers" % (name, i))
        c = spec["containers"][0]
        for probe in ("startupProbe", "readinessProbe", "livenessProbe"):
            check(probe in c, "%s discovery-%d: %s" % (name, i, probe))
        check(spec["terminationGracePeriodSeconds"] <= 10, "%s discovery-%d: short grace period" % (name, i))
    svcs = sorted(kind(objs, "Service", "discovery"), key=lambda o: o["metadata"]["name"])
    check(len(svcs) == (len(servers) if servers_on else 0), "%s (%s): one Service per deployed discovery server" % (name, mode))
    for i, s in enumerate(svcs):
        p = s["spec"]["ports"][0]
        check(p["port"] == servers[i]["port"] and p["targetPort"] == servers[i]["port"] and p["protocol"] == "UDP",
              "%s Service discovery-%d: fixed UDP port %d" % (name, i, servers[i]["port"]))
        check(s["spec"]["selector"].get("edgefly.io/discovery-id") == str(i), "%s Service discovery-%d: selects server %d" % (name, i, i))
        if v["discovery"]["service"].get("nodePorts"):
            check(p.get("nodePort") == v["discovery"]["service"]["nodePorts"][i], "%s Service discovery-%d: fixed nodePort" % (name, i))

    # --- MPC: one Deployment per vehicle and replica, worker placement, probes, Guaranteed QoS.
    mpcs = kind(objs, "Deployment", "mpc")
    check(len(mpcs) == len(vehicles) * replicas,
          "%s: %d MPC Deployments (want %d vehicles x %d)" % (name, len(mpcs), len(vehicles), replicas))
    ports_seen = set()
    for veh, vv in vehicles.items():
        mine = sorted([o for o in mpcs if o["metadata"]["labels"].get("edgefly.io/vehicle") == veh],
                      key=lambda o: o["metadata"]["name"])
        check(len(mine) == replicas, "%s %s: %d MPC Deployment(s)" % (name, veh, replicas))
        strengths, ids = [], []
        for idx, o in enumerate(mine):
            n = o["metadata"]["name"]
            spec = pod_spec(o)
            c = spec["containers"][0]
            cmd = c["command"]
            port = vv["metricsPort"] + idx * v["mpc"]["standbyMetricsPortOffset"]
            ports_seen.add(port)
            base = ["--config", v["mpc"]["baseConfig"]] if v["mpc"].get("baseConfig") else []
            want = ["edgefly-mpc"] + base + ["--config", "/etc/edgefly/mpc.yaml", "--namespace", veh,
                    "--metrics-port", str(port), "--set", "metrics.bind=0.0.0.0"]
            check(cmd[:len(want)] == want, "%s %s: command %s" % (name, n, " ".join(want)))
            cid = next((a.split("=", 1)[1] for a in cmd if a.startswith("controller_id=")), None)
            ids.append(cid)
            st = [a for a in cmd if a.startswith(v["mpc"]["ownershipStrengthKey"] + "=")]
            if st:
                strengths.append(int(st[0].split("=")[1]))
            env = env_of(c)
            check(env.get("FASTRTPS_DEFAULT_PROFILES_FILE") == "/etc/edgefly/dds/profiles.xml", "%s %s: DDS profile env" % (name, n))
            check(CP_LABEL not in (spec.get("nodeSelector") or {}), "%s %s: no control-plane nodeSelector" % (name, n))
            check({"key": CP_LABEL, "operator": "DoesNotExist"} in node_terms(spec), "%s %s: required off the control-plane" % (name, n))
            check(not any(t.get("key") == CP_LABEL for t in spec.get("tolerations", [])), "%s %s: does not tolerate control-plane" % (name, n))
            for probe in ("startupProbe", "readinessProbe", "livenessProbe"):
                hg = c.get(probe, {}).get("httpGet", {})
                check(hg.get("path") == "/healthz" and hg.get("port") == port, "%s %s: %s GET /healthz on %d" % (name, n, probe, port))
            for cc in spec["containers"]:
                r = cc["resources"]
                check(r["requests"] == r["limits"] and set(r["limits"]) >= {"cpu", "memory"},
                      "%s %s/%s: Guaranteed QoS (requests == limits, cpu+memory)" % (name, n, cc["name"]))
            check(cpu_is_integer(c["resources"]["limits"]["cpu"]), "%s %s: integer CPU (got %s)" % (name, n, c["resources"]["limits"]["cpu"]))
            strat = o["spec"]["strategy"]
            check(strat["type"] == "RollingUpdate" and strat["rollingUpdate"] == {"maxSurge": 1, "maxUnavailable": 0},
                  "%s %s: RollingUpdate maxSurge 1 / maxUnavailable 0" % (name, n))
            check(spec["terminationGracePeriodSeconds"] <= 10, "%s %s: short grace period" % (name, n))
            ann = o["spec"]["template"]["metadata"]["annotations"]
            check("checksum/config" in ann and "checksum/dds" in ann, "%s %s: checksum annotations" % (name, n))
            mounts = {m["mountPath"]: m for m in c["volumeMounts"]}
            check("/etc/edgefly/mpc.yaml" in mounts and "/etc/edgefly/dds" in mounts, "%s %s: mounts mpc.yaml and the DDS profile" % (name, n))
            if sec["enabled"]:
                check("dds.security_dir=" + sec["mountPath"] in cmd and sec["mountPath"] in mounts
                      and any(vol.get("secret", {}).get("secretName") == sec["existingSecret"] for vol in spec["volumes"]),
                      "%s %s: security Secret mounted at %s and passed" % (name, n, sec["mountPath"]))
            else:
                check(not any("security" in a for a in cmd) and not any("secret" in vol for vol in spec["volumes"]),
                      "%s %s: no security material when security is off" % (name, n))
            if replicas == 2:
                terms, required = anti_terms(spec)
                other = "mpc-b" if idx == 0 else "mpc-a"
                check(any(t["topologyKey"] == "kubernetes.io/hostname" and
                          t["labelSelector"]["matchLabels"].get("edgefly.io/replica") == other and
                          t["labelSelector"]["matchLabels"].get("edgefly.io/vehicle") == veh for t in terms),
                      "%s %s: anti-affinity to %s of %s across nodes" % (name, n, other, veh))
                check(required == (v["mpc"]["standbyAntiAffinity"] == "required"), "%s %s: anti-affinity strength as set" % (name, n))
        if replicas == 2:
            check(ids == ["mpc-a", "mpc-b"], "%s %s: controller ids mpc-a, mpc-b (got %s)" % (name, veh, ids))
            check(strengths == v["mpc"]["ownershipStrengths"] and len(set(strengths)) == 2,
                  "%s %s: distinct ownership strengths %s" % (name, veh, strengths))
        else:
            check(ids == ["mpc-a"] and not strengths, "%s %s: single controller mpc-a, no strength override" % (name, veh))
    check(len(ports_seen) == len(mpcs), "%s: every MPC has its own metrics port" % name)

    # --- every participant (MPC, simulation, test): both discovery servers in its environment, or,
    # with secure simple discovery, no ROS_DISCOVERY_SERVER and `--set dds.discovery=simple`.
    participants = [(o, c) for o in pods if o["metadata"]["labels"].get("app.kubernetes.io/component") != "discovery"
                    for c in pod_spec(o)["containers"]]
    sims_n = len(kind(objs, "Deployment", "simulation"))
    tests_n = len(kind(objs, "Pod", "test"))
    check(len(participants) == len(mpcs) + 3 * sims_n + tests_n >= 1,
          "%s: %d participant containers (want %d MPC + 3 x %d simulation + %d test)" % (
              name, len(participants), len(mpcs), sims_n, tests_n))
    for o, c in participants:
        who = "%s %s/%s" % (name, o["metadata"]["name"], c["name"])
        env = env_of(c)
        if servers_on:
            check(env.get("ROS_DISCOVERY_SERVER") == want_ds,
                  "%s: ROS_DISCOVERY_SERVER=%s (got %s)" % (who, want_ds, env.get("ROS_DISCOVERY_SERVER")))
            check(not simple_discovery_arg(c), "%s (%s): no dds.discovery=simple while the servers are used" % (who, mode))
        else:
            check("ROS_DISCOVERY_SERVER" not in env, "%s (simple): no ROS_DISCOVERY_SERVER (got %s)" % (who, env.get("ROS_DISCOVERY_SERVER")))
            check(simple_discovery_arg(c), "%s (simple): started with --set dds.discovery=simple" % who)
        if c.get("command", [])[:2] == ["sh", "-c"]:
            check("ROS_DISCOVERY_SERVER" in env or "ROS_DISCOVERY_SERVER" not in c["command"][-1],
                  "%s: script uses $ROS_DISCOVERY_SERVER only when it is set (set -u)" % who)

    # --- PDB per vehicle covering its MPC pods; optional PriorityClass.
    pdbs = kind(objs, "PodDisruptionBudget")
    check(len(pdbs) == len(vehicles), "%s: one PodDisruptionBudget per vehicle" % name)
    for p in pdbs:
        sel = p["spec"]["selector"]["matchLabels"]
        covered = [o for o in mpcs if all(o["spec"]["template"]["metadata"]["labels"].get(k) == x for k, x in sel.items())]
        check(len(covered) == replicas and p["spec"]["minAvailable"] == v["mpc"]["podDisruptionBudget"]["minAvailable"],
              "%s PDB %s: covers the vehicle's %d MPC pod(s)" % (name, p["metadata"]["name"], replicas))
    if v["priorityClass"]["create"]:
        pcs = kind(objs, "PriorityClass")
        check(len(pcs) == 1 and all(pod_spec(o).get("priorityClassName") == pcs[0]["metadata"]["name"] for o in mpcs),
              "%s: PriorityClass created and used by every MPC" % name)

    # --- ConfigMaps: the DDS profile (UDP only) and the MPC YAML.
    cms = {o["metadata"]["name"]: o for o in kind(objs, "ConfigMap")}
    dds = cms.get(RELEASE + "-dds", {}).get("data", {})
    check("UDPv4" in dds.get("profiles.xml", "") and "<useBuiltinTransports>false" in dds.get("profiles.xml", ""),
          "%s: DDS profile is UDPv4-only" % name)
    if mode == "server":
        check("<discoveryProtocol>SERVER</discoveryProtocol>" in dds.get("discovery-security.xml", ""),
              "%s: discovery security profile keeps the SERVER protocol" % name)
        for i, o in enumerate(disc):
            check("checksum/discovery-security" in o["spec"]["template"]["metadata"]["annotations"],
                  "%s discovery-%d: checksum of its security profile" % (name, i))
    else:
        check("discovery-security.xml" not in dds, "%s (%s): no discovery-security.xml" % (name, mode))
    check(yaml.safe_load(cms.get(RELEASE + "-config", {}).get("data", {}).get("mpc.yaml", "x: [")) == v["mpc"]["config"],
          "%s: mpc.yaml holds mpc.config" % name)

    # --- simulation and the helm test hook.
    sims = kind(objs, "Deployment", "simulation")
    if v["simulation"]["enabled"]:
        check(len(sims) == len(vehicles), "%s: one simulation Deployment per vehicle" % name)
        for o in sims:
            exes = [c["command"][0] for c in pod_spec(o)["containers"]]
            check(exes == ["edgefly-state-publisher", "edgefly-reference-generator", "edgefly-command-relay"],
                  "%s %s: state publisher, reference generator, command relay" % (name, o["metadata"]["name"]))
    else:
        check(not sims, "%s: no simulation unless enabled" % name)
    tests = kind(objs, "Pod", "test")
    check(len(tests) == (len(vehicles) if v["tests"]["enabled"] else 0) and
          all(t["metadata"]["annotations"].get("helm.sh/hook") == "test" for t in tests),
          "%s: one helm test hook Pod per vehicle" % name)
    check_test_pods(name, v, objs, tests)
    check_metrics(name, v, objs)
    if not host_net:
        check(all(o["spec"]["type"] == v["discovery"]["service"]["type"] for o in svcs), "%s: Service type as set" % name)


def selects(selector, labels):
    return bool(selector) and all(labels.get(k) == x for k, x in selector.items())


def fqdn(svc):
    return "%s.%s.svc.cluster.local" % (svc, NAMESPACE)


def check_metrics(name, v, objs):
    """Metrics Services: one per MPC replica and per simulation pod, headless, each selecting
    exactly its pod template, with ports that are that pod's named container ports; the optional
    ServiceMonitor over all of them; the optional Grafana dashboard ConfigMap."""
    msvcs = [o for o in kind(objs, "Service") if o["metadata"]["labels"].get("edgefly.io/metrics") == "true"]
    deps = kind(objs, "Deployment", "mpc") + kind(objs, "Deployment", "simulation")
    check(len(msvcs) == len(deps), "%s: one metrics Service per MPC replica and simulation pod (%d Services, %d Deployments)" % (
        name, len(msvcs), len(deps)))
    for svc in msvcs:
        n = svc["metadata"]["name"]
        sel = svc["spec"]["selector"]
        hit = [d for d in deps if selects(sel, d["spec"]["template"]["metadata"]["labels"])]
        others = [o for o in kind(objs, "Deployment") + kind(objs, "Pod")
                  if o not in hit and selects(sel, (o["spec"]["template"]["metadata"] if o["kind"] == "Deployment" else o["metadata"])["labels"])]
        check(len(hit) == 1 and not others and hit[0]["metadata"]["name"] == n,
              "%s Service %s: selects exactly the pods of Deployment %s (got %s, also %s)" % (
                  name, n, n, [d["metadata"]["name"] for d in hit], [o["metadata"]["name"] for o in others]))
        check(svc["spec"].get("clusterIP") == "None", "%s Service %s: headless" % (name, n))
        if len(hit) != 1:
            continue
        ports = {p["name"]: p["containerPort"] for c in pod_spec(hit[0])["containers"] for p in c.get("ports", [])}
        for sp in svc["spec"]["ports"]:
            check(sp["targetPort"] in ports and sp["port"] == ports[sp["targetPort"]] and sp["name"] == sp["targetPort"],
                  "%s Service %s: port %s %s is the pod's container port %s" % (name, n, sp["name"], sp["port"], ports.get(sp["targetPort"])))
        check(set(p["targetPort"] for p in svc["spec"]["ports"]) == set(k for k in ports if k.endswith("metrics")),
              "%s Service %s: names every metrics port of its pod (%s)" % (name, n, sorted(ports)))
    sms = kind(objs, "ServiceMonitor")
    if v["serviceMonitor"]["enabled"]:
        check(len(sms) == 1, "%s: one ServiceMonitor" % name)
        for sm in sms:
            sel = sm["spec"]["selector"]["matchLabels"]
            picked = [o["metadata"]["name"] for o in kind(objs, "Service") if selects(sel, o["metadata"]["labels"])]
            check(sorted(picked) == sorted(o["metadata"]["name"] for o in msvcs),
                  "%s ServiceMonitor: selects exactly the metrics Services (got %s)" % (name, picked))
            want = set(p["name"] for o in msvcs for p in o["spec"]["ports"])
            got = set(e["port"] for e in sm["spec"]["endpoints"])
            check(got == want and all(e.get("path") == "/metrics" for e in sm["spec"]["endpoints"]),
                  "%s ServiceMonitor: scrapes /metrics on every metrics port %s (got %s)" % (name, sorted(want), sorted(got)))
            check(sm["spec"]["namespaceSelector"] == {"matchNames": [NAMESPACE]}, "%s ServiceMonitor: the release's namespace" % name)
            check(all(sm["metadata"]["labels"].get(k) == x for k, x in v["serviceMonitor"].get("labels", {}).items()),
                  "%s ServiceMonitor: carries serviceMonitor.labels" % name)
            check(all(e["interval"] == v["serviceMonitor"]["interval"] and e["scrapeTimeout"] == v["serviceMonitor"]["scrapeTimeout"]
                      for e in sm["spec"]["endpoints"]), "%s ServiceMonitor: interval and timeout as set" % name)
    else:
        check(not sms, "%s: no ServiceMonitor unless enabled" % name)
    g = v["grafana"]["dashboard"]
    dash = [o for o in kind(objs, "ConfigMap") if o["metadata"]["name"] == RELEASE + "-grafana-dashboard"]
    if g["enabled"]:
        check(len(dash) == 1 and dash[0]["metadata"]["labels"].get(g["label"]) == g["labelValue"],
              "%s: Grafana dashboard ConfigMap with label %s=%s" % (name, g["label"], g["labelValue"]))
        with open(os.path.join(CHART, "dashboards", "edgefly.json")) as fh:
            want = json.load(fh)
        for d in dash:
            got = json.loads(d["data"].get("edgefly.json", "null"))
            check(got == want, "%s: the ConfigMap holds dashboards/edgefly.json unchanged" % name)
            check(d["metadata"].get("annotations", {}) == (g.get("annotations") or {}), "%s: dashboard annotations as set" % name)
            check(d["metadata"].get("namespace") == (g.get("namespace") or None), "%s: dashboard namespace as set" % name)
    else:
        check(not dash, "%s: no Grafana dashboard unless enabled" % name)


def check_test_pods(name, v, objs, tests):
    """The helm test Pods run files/test-loop.sh with the recorder's command line as args, the
    bounds from tests.*, and scrape targets that are the vehicle's metrics Services."""
    t = v["tests"]
    script = [o for o in kind(objs, "ConfigMap") if o["metadata"]["name"] == RELEASE + "-test-loop"]
    if not t["enabled"]:
        check(not script, "%s: no test script ConfigMap when tests are off" % name)
        return
    with open(os.path.join(CHART, "files", "test-loop.sh")) as fh:
        want_script = fh.read()
    check(len(script) == 1 and script[0]["data"].get("test-loop.sh", "").strip() == want_script.strip()
          and script[0]["metadata"]["annotations"].get("helm.sh/hook") == "test",
          "%s: test script ConfigMap (a test hook) holds files/test-loop.sh" % name)
    svcs = {o["metadata"]["name"]: o for o in kind(objs, "Service")}
    deps = {o["metadata"]["name"]: o for o in kind(objs, "Deployment")}
    for pod in tests:
        n = pod["metadata"]["name"]
        veh = pod["metadata"]["labels"]["edgefly.io/vehicle"]
        c = pod["spec"]["containers"][0]
        args = c.get("args", [])
        check(c["command"] == ["bash", "/etc/edgefly/test/test-loop.sh"], "%s %s: runs files/test-loop.sh" % (name, n))
        check(args[:7] == ["edgefly-recorder", "--namespace", veh, "--duration", str(t["durationSeconds"]), "--metrics-port", "0"],
              "%s %s: args are the recorder's command line for %s, %d s" % (name, n, veh, t["durationSeconds"]))
        mounts = {m["mountPath"]: m["name"] for m in c["volumeMounts"]}
        vol = {x["name"]: x for x in pod["spec"]["volumes"]}.get(mounts.get("/etc/edgefly/test"), {})
        check(vol.get("configMap", {}).get("name") == RELEASE + "-test-loop", "%s %s: mounts the script ConfigMap" % (name, n))
        env = env_of(c)
        w = t["window"]
        want_env = {"EDGEFLY_TEST_VEHICLE": veh, "EDGEFLY_TEST_DURATION_S": str(t["durationSeconds"]),
                    "EDGEFLY_TEST_WINDOW_S": str(w["seconds"]), "EDGEFLY_TEST_STATE": t["expectFinalState"],
                    "EDGEFLY_TEST_MAX_RMS_M": str(w["maxRmsErrorM"]), "EDGEFLY_TEST_MAX_GAP_MS": str(w["maxCommandGapMs"]),
                    "EDGEFLY_TEST_MIN_STATUS_HZ": str(w["minStatusHz"]), "EDGEFLY_TEST_MIN_COMMAND_HZ": str(w["minCommandHz"]),
                    "EDGEFLY_TEST_MIN_TRACKING_HZ": str(w["minTrackingHz"]), "EDGEFLY_TEST_MIN_SOLVE_HZ": str(w["minSolveHz"]),
                    "EDGEFLY_TEST_OUT": "/work/run"}
        wrong = {k: (env.get(k), x) for k, x in want_env.items() if env.get(k) != x}
        check(not wrong, "%s %s: bounds and window from tests.* (wrong: %s)" % (name, n, wrong))
        # Scrape targets: one per MPC replica, each the FQDN of that replica's metrics Service and its port.
        targets = [e.split("=", 1) for e in env.get("EDGEFLY_TEST_MPC", "").split()]
        ids = ["mpc-a", "mpc-b"][:v["mpc"]["replicas"]]
        check([x[0] for x in targets] == ids, "%s %s: scrapes MPC replicas %s (got %s)" % (name, n, ids, [x[0] for x in targets]))
        for rid, hp in targets:
            sname = "%s-%s-%s" % (RELEASE, veh, rid)
            svc, dep = svcs.get(sname), deps.get(sname)
            port = svc and svc["spec"]["ports"][0]["port"]
            check(svc is not None and dep is not None and hp == "%s:%s" % (fqdn(sname), port)
                  and selects(svc["spec"]["selector"], dep["spec"]["template"]["metadata"]["labels"]),
                  "%s %s: %s scraped at its metrics Service %s (got %s)" % (name, n, rid, "%s:%s" % (fqdn(sname), port), hp))
        relay = env.get("EDGEFLY_TEST_RELAY", "")
        if v["simulation"]["enabled"]:
            sname = "%s-%s-sim" % (RELEASE, veh)
            ports = {p["name"]: p["port"] for p in svcs.get(sname, {"spec": {"ports": []}})["spec"]["ports"]}
            check(relay == "%s:%s" % (fqdn(sname), ports.get("relay-metrics")),
                  "%s %s: relay scraped at %s's relay-metrics port (got %s)" % (name, n, sname, relay))
        else:
            check(relay == "", "%s %s: no relay endpoint without the simulation (the robot is outside; got %s)" % (name, n, relay))


def annotations(objs, component):
    return {o["metadata"]["name"]: o["spec"]["template"]["metadata"].get("annotations", {})
            for o in kind(objs, "Deployment", component)}


def check_checksums():
    print("== checksum annotations")
    sim = os.path.join(CHART, "ci", "simulation-values.yaml")
    # With the discovery servers deployed (security.discovery=server), so that they can be checked too.
    srv = ["--set", "security.discovery=server"]
    base = render("-f", sim, *srv)
    changed_mpc = render("-f", sim, *srv, "--set", "mpc.config.log_level=debug")
    changed_dds = render("-f", sim, *srv, "--set-string", "dds.profilesXml=<profiles xmlns=\"fastRTPS_Profiles\"/>")
    changed_sim = render("-f", sim, *srv, "--set", "simulation.referenceGenerator.config.log_level=debug")
    a0, a1, a2, a3 = (annotations(x, "mpc") for x in (base, changed_mpc, changed_dds, changed_sim))
    for n in a0:
        check(a0[n]["checksum/config"] != a1[n]["checksum/config"], "mpc.config change rolls %s (checksum/config)" % n)
        check(a0[n]["checksum/dds"] != a2[n]["checksum/dds"], "dds.profilesXml change rolls %s (checksum/dds)" % n)
        check(a0[n] == a3[n], "simulation config change leaves %s alone" % n)
    s0, s1, s3 = (annotations(x, "simulation") for x in (base, changed_mpc, changed_sim))
    for n in s0:
        check(s0[n] != s3[n], "simulation config change rolls %s" % n)
        check(s0[n] == s1[n], "mpc.config change leaves %s alone" % n)
    d0, d1, d2 = (annotations(x, "discovery") for x in (base, changed_mpc, changed_dds))
    check(bool(d0) and d0 == d1 == d2, "MPC/DDS-profile changes never restart the discovery servers (Fast DDS 2.9 bug)")
    # The rendered objects are deterministic: two renders give the same checksums.
    check(annotations(render("-f", sim, *srv), "mpc") == a0, "renders are deterministic")


def check_discovery_modes(tmp):
    print("== discovery modes")
    v = values()
    check(v["security"]["enabled"] is True and v["security"]["discovery"] == "simple",
          "values.yaml: security on with security.discovery=simple by default (got %s/%s)" % (
              v["security"]["enabled"], v["security"].get("discovery")))
    check("chart-values" in modes_seen.get("simple", []),
          "the chart's own values render in simple mode (modes: %s)" % modes_seen)
    for mode in ("simple", "server", "off"):
        check(bool(modes_seen.get(mode)), "scenarios rendered with discovery mode %s: %s" % (mode, modes_seen.get(mode)))
    # A discovery port equal to the MPC's metrics port clashes only where the servers are deployed.
    clash_file = os.path.join(tmp, "discovery-port-9103.yaml")
    with open(clash_file, "w") as fh:
        fh.write("discovery:\n  servers:\n    - port: 9103\n    - port: 11812\n")
    clash = ["-f", clash_file]
    out = helm_template(*clash)
    check(out.returncode == 0, "simple: discovery port 9103 = MPC port accepted (servers not deployed)%s" % (
        "" if out.returncode == 0 else ": " + out.stderr.strip()[:200]))
    for extra in (["--set", "security.discovery=server"], ["--set", "security.enabled=false"]):
        out = helm_template(*(clash + extra))
        check(out.returncode != 0 and "port 9103 is used by both discovery.servers[0].port" in out.stderr,
              "%s: discovery port 9103 = MPC port rejected" % " ".join(extra[1:]))
    # With security off the key changes nothing: simple and server render the same objects.
    off = ["--set", "security.enabled=false", "-f", os.path.join(CHART, "ci", "simulation-values.yaml")]
    a, b = (helm_template(*(off + ["--set", "security.discovery=" + m])).stdout for m in ("simple", "server"))
    check(a and a == b, "security off: security.discovery=simple and =server render identically")


modes_seen = {}


def main():
    scenarios = [("chart-values", [])]
    ci = os.path.join(CHART, "ci")
    for f in sorted(os.listdir(ci)):
        if f.endswith("-values.yaml"):
            scenarios.append((f[:-len("-values.yaml")], [os.path.join(ci, f)]))
    tmp = tempfile.mkdtemp(prefix="edgefly-render-checks.")
    try:
        return run(scenarios, tmp)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


def run(scenarios, tmp):
    # Every scenario in secure simple mode also with secure discovery servers, so both paths keep
    # their placement, address, NodePort, hostAddresses and security-profile checks.
    server = os.path.join(tmp, "discovery-server.yaml")
    with open(server, "w") as fh:
        fh.write("security:\n  discovery: server\n")
    for name, files in list(scenarios):
        if discovery_mode(values(*files)) == "simple":
            scenarios.append((name + "+server", files + [server]))
    for name, files in scenarios:
        before = len(failed)
        check_scenario(name, files)
        print("   %s: %s" % (name, "ok" if len(failed) == before else "%d failed" % (len(failed) - before)))
    check_checksums()
    check_discovery_modes(tmp)
    print("render: %d checks passed, %d failed" % (passed, len(failed)))
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
