#!/usr/bin/env python3
"""system.helm.dashboard: the Grafana dashboard (helm/edgefly/dashboards/edgefly.json) cannot drift
from the metrics the components serve. Every metric name a query or variable names must be
registered in the C++ sources (components/**: metrics().counter/gauge/histogram("name", ...)),
histograms only through their _bucket/_sum/_count series, rate()/increase() only over counters
and histogram series, delta() only over gauges, histogram_quantile() only over _bucket; every label
a query groups, filters or names in its legend must be one the metric can carry (its own labels in
the C++ call, the registry's constant labels, le for buckets, or a scrape target label). Also the
dashboard's shape: unique panel ids, panels inside the 24-column grid, every panel querying the
${datasource} variable and filtering on $vehicle and $namespace. Then the same checks must reject
mutated copies (a renamed metric, a misspelled label, rate() of a gauge, a bare histogram name, a
panel without the vehicle filter): the checker itself is shown to fail. Exits 1 on any failure."""
import copy
import glob
import json
import os
import re
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.normpath(os.path.join(HERE, "..", "..", ".."))
DASHBOARD = os.path.join(ROOT, "helm", "edgefly", "dashboards", "edgefly.json")
# Labels a Prometheus scrape adds to every series (prometheus-operator's ServiceMonitor targets).
TARGET_LABELS = {"namespace", "pod", "instance", "job", "service", "endpoint", "container"}
CALL = re.compile(r'\.(counter|gauge|histogram)\(\s*"(edgefly_[a-z0-9_]+)"')
LABEL_IN_CALL = re.compile(r'([a-z_][a-z0-9_]*)=\\"')
HIST_SUFFIX = ("_bucket", "_sum", "_count")


def call_args(src, open_paren):
    """The text of a call's arguments: from its '(' to the matching ')', skipping string literals."""
    depth, i, in_str = 0, open_paren, False
    while i < len(src):
        ch = src[i]
        if in_str:
            if ch == "\\":
                i += 1
            elif ch == '"':
                in_str = False
        elif ch == '"':
            in_str = True
        elif ch == "(":
            depth += 1
        elif ch == ")":
            depth -= 1
            if depth == 0:
                return src[open_paren + 1:i]
        i += 1
    return src[open_paren + 1:]


def cpp_metrics():
    """{name: {"types": set, "labels": set}} from every metric registration in components/, and
    the registries' constant labels."""
    metrics, const = {}, set()
    for path in glob.glob(os.path.join(ROOT, "components", "**", "*.[ch]pp"), recursive=True):
        with open(path, encoding="utf-8", errors="replace") as fh:
            src = fh.read()
        for m in CALL.finditer(src):
            stmt = call_args(src, src.index("(", m.start()))  # name, help text, buckets, labels
            e = metrics.setdefault(m.group(2), {"types": set(), "labels": set()})
            e["types"].add(m.group(1))
            e["labels"] |= set(LABEL_IN_CALL.findall(stmt))
            # Labels built elsewhere in the file: `label()` (the link emulator) or a `label` variable
            # (the fleet MPC) passed as the labels argument.
            for ident in set(re.findall(r"\b([a-z_][a-z0-9_]*)\b", re.sub(r'"(\\.|[^"\\])*"', "", stmt))):
                for d in re.finditer(r"\b%s\s*(?:\(\)\s*const\s*\{\s*return\b|=)([^;]*);" % re.escape(ident), src):
                    e["labels"] |= set(LABEL_IN_CALL.findall(d.group(1)))
        # Constant labels: Registry{{{"component", ...}}} and make_unique<metrics::Registry>({{"vehicle", ...}, ...}).
        # Or a variable passed in (app.cpp: labels{{"vehicle", ...}, {"component", ...}}; Registry(std::move(labels))).
        for m in re.finditer(r"metrics::Registry(?:>\(|\s+\w+\s*\{)", src):
            chunk = src[m.end():src.find(";", m.end())]
            const |= set(re.findall(r'\{\s*"([a-z_]+)"\s*,', chunk))
            for ident in set(re.findall(r"\b([a-z_][a-z0-9_]*)\b", re.sub(r'"(\\.|[^"\\])*"', "", chunk))):
                for d in re.finditer(r"\b%s\s*(?:\{|=)([^;]*);" % re.escape(ident), src):
                    const |= set(re.findall(r'\{\s*"([a-z_]+)"\s*,', d.group(1)))
    return metrics, const


def exprs_of(dash):
    """(where, expr, legend) of every query and variable query in the dashboard."""
    out = []
    for p in dash.get("panels", []):
        for t in p.get("targets", []):
            out.append(("panel %d '%s' %s" % (p["id"], p.get("title"), t.get("refId")), t.get("expr", ""), t.get("legendFormat", "")))
    for v in dash.get("templating", {}).get("list", []):
        if v.get("type") == "query":
            q = v.get("query")
            out.append(("variable $%s" % v["name"], q.get("query", "") if isinstance(q, dict) else q or "", ""))
    return out


def check(dash, metrics, const):
    """Every problem found, as strings."""
    errs = []
    names = set(metrics)
    # --- shape
    ids = [p.get("id") for p in dash.get("panels", [])]
    if len(ids) != len(set(ids)):
        errs.append("panel ids are not unique: %s" % ids)
    if not dash.get("uid") or not dash.get("title"):
        errs.append("dashboard has no uid or title")
    var_names = {v.get("name") for v in dash.get("templating", {}).get("list", [])}
    for need in ("datasource", "vehicle", "namespace"):
        if need not in var_names:
            errs.append("no template variable $%s" % need)
    for p in dash.get("panels", []):
        g = p.get("gridPos", {})
        if not (0 <= g.get("x", -1) and g.get("w", 0) > 0 and g.get("x", 0) + g.get("w", 0) <= 24 and g.get("h", 0) > 0):
            errs.append("panel %s '%s': gridPos %s outside the 24-column grid" % (p.get("id"), p.get("title"), g))
        if p.get("type") == "row":
            continue
        if not p.get("targets"):
            errs.append("panel %s '%s' has no query" % (p.get("id"), p.get("title")))
        for t in p.get("targets", []):
            if (t.get("datasource") or {}).get("uid") != "${datasource}" or (p.get("datasource") or {}).get("uid") != "${datasource}":
                errs.append("panel %s '%s' %s does not use the ${datasource} variable" % (p.get("id"), p.get("title"), t.get("refId")))
    # --- metrics and labels
    used = set()
    for where, expr, legend in exprs_of(dash):
        found = re.findall(r"\b(edgefly_[a-z0-9_]+)\b", expr)
        if where.startswith("panel") and not found:
            errs.append("%s: queries no edgefly metric: %s" % (where, expr))
        allowed = set(TARGET_LABELS) | const
        for n in found:
            base = next((n[:-len(s)] for s in HIST_SUFFIX if n.endswith(s) and n[:-len(s)] in names), None)
            if n in names:
                used.add(n)
                if "histogram" in metrics[n]["types"]:
                    errs.append("%s: %s is a histogram; query its _bucket, _sum or _count series" % (where, n))
                allowed |= metrics[n]["labels"]
            elif base and "histogram" in metrics[base]["types"]:
                used.add(base)
                allowed |= metrics[base]["labels"] | ({"le"} if n.endswith("_bucket") else set())
            else:
                errs.append("%s: metric %s is not registered anywhere in components/ (metrics().counter/gauge/histogram)" % (where, n))
        for fn, n in re.findall(r"\b(rate|increase|delta|deriv|histogram_quantile)\(\s*(?:[0-9.]+\s*,\s*sum by \([^)]*\)\s*\(\s*rate\(\s*)?(edgefly_[a-z0-9_]+)", expr):
            typ = metrics.get(n, {}).get("types", set())
            is_hist_series = any(n.endswith(s) and "histogram" in metrics.get(n[:-len(s)], {}).get("types", set()) for s in HIST_SUFFIX)
            if fn in ("rate", "increase") and not ("counter" in typ or is_hist_series):
                errs.append("%s: %s() over %s, which is not a counter" % (where, fn, n))
            if fn in ("delta", "deriv") and "gauge" not in typ:
                errs.append("%s: %s() over %s, which is not a gauge" % (where, fn, n))
            if fn == "histogram_quantile" and not n.endswith("_bucket"):
                errs.append("%s: histogram_quantile() over %s, not a _bucket series" % (where, n))
        labels = set(re.findall(r"\bby \(([^)]*)\)", expr))
        labels = {x.strip() for group in labels for x in group.split(",") if x.strip()}
        labels |= set(re.findall(r"([a-z_][a-z0-9_]*)\s*=~?\s*\"", expr)) - {"__name__"}
        labels |= set(re.findall(r"\{\{\s*([a-z_][a-z0-9_]*)\s*\}\}", legend))
        m = re.match(r"label_values\((?:.*,\s*)?([a-z_][a-z0-9_]*)\)\s*$", expr)
        if m:
            labels.add(m.group(1))
        for lab in sorted(labels - allowed):
            errs.append("%s: label '%s' is not carried by %s (labels there: %s)" % (where, lab, found or "any metric", sorted(allowed)))
        if where.startswith("panel"):
            for sel in re.findall(r"edgefly_[a-z0-9_]+\{([^}]*)\}", expr):
                if 'vehicle=~"$vehicle"' not in sel or 'namespace=~"$namespace"' not in sel:
                    errs.append("%s: selector {%s} does not filter on $vehicle and $namespace" % (where, sel))
            if re.search(r"edgefly_[a-z0-9_]+(?![a-z0-9_{])", expr):
                errs.append("%s: a metric without a selector (no $vehicle filter): %s" % (where, expr))
    return errs, used


def main():
    metrics, const = cpp_metrics()
    with open(DASHBOARD) as fh:
        dash = json.load(fh)
    fails = 0
    print("C++ sources register %d metrics (%d histograms); constant labels %s" % (
        len(metrics), sum("histogram" in m["types"] for m in metrics.values()), sorted(const)))
    if len(metrics) < 10 or not {"vehicle", "component"} <= const:
        print("FAIL the C++ scan found too little (%d metrics, constant labels %s): the checker would check nothing" % (len(metrics), sorted(const)))
        return 1
    errs, used = check(dash, metrics, const)
    for e in errs:
        print("FAIL " + e)
    fails += len(errs)
    panels = [p for p in dash["panels"] if p.get("type") != "row"]
    print("%s dashboard %s: %d panels, %d queries, %d of %d registered metrics used" % (
        "ok  " if not errs else "FAIL", os.path.relpath(DASHBOARD, ROOT), len(panels),
        sum(len(p.get("targets", [])) for p in panels), len(used), len(metrics)))
    print("     registered but not on the dashboard: %s" % (", ".join(sorted(set(metrics) - used)) or "none"))

    # The checker must reject broken dashboards (positive control above: the real one passes).
    def mutate(fn):
        d = copy.deepcopy(dash)
        fn(d)
        return d

    def first_target(d, metric):
        return next(t for p in d["panels"] for t in p.get("targets", []) if metric in t.get("expr", ""))

    def set_expr(metric, old, new):
        def f(d):
            t = first_target(d, metric)
            t["expr"] = t["expr"].replace(old, new)
        return f

    def drop_vehicle(d):
        t = first_target(d, "edgefly_relay_state")
        t["expr"] = t["expr"].replace('vehicle=~"$vehicle", ', "")

    def drop_datasource(d):
        next(p for p in d["panels"] if p.get("type") != "row")["datasource"] = {"type": "prometheus", "uid": "prom-1"}

    negatives = [
        ("a renamed metric", set_expr("edgefly_relay_rtt_ms_bucket", "edgefly_relay_rtt_ms_bucket", "edgefly_relay_rtt_msec_bucket"), "is not registered"),
        ("a misspelled label", set_expr("edgefly_relay_commands_rejected_total", "by (vehicle, reason)", "by (vehicle, reasn)"), "label 'reasn'"),
        ("rate() of a gauge", set_expr("edgefly_relay_state", "max by (vehicle) (edgefly_relay_state{", "max by (vehicle) (rate(edgefly_relay_state{"), "which is not a counter"),
        ("a bare histogram name", set_expr("edgefly_mpc_solve_time_us_sum", "edgefly_mpc_solve_time_us_sum", "edgefly_mpc_solve_time_us"), "is a histogram"),
        ("a label from another metric", set_expr("edgefly_mpc_solves_total", "by (vehicle, pod)", "by (vehicle, reason)"), "label 'reason'"),
        ("a panel without the vehicle filter", drop_vehicle, "does not filter on $vehicle"),
        ("a fixed datasource", drop_datasource, "does not use the ${datasource} variable"),
    ]
    for name, fn, want in negatives:
        errs, _ = check(mutate(fn), metrics, const)
        hit = [e for e in errs if want in e]
        ok = bool(hit)
        fails += not ok
        print("%s rejects %s: %s" % ("ok  " if ok else "FAIL", name, hit[0] if hit else "not rejected (errors: %s)" % errs))
    print("dashboard: %s" % ("all checks passed" if not fails else "%d check(s) failed" % fails))
    return 1 if fails else 0


if __name__ == "__main__":
    sys.exit(main())
